"""Detector profiles: which (volume, layer) keys exist and what each one is.

The engine counts *distinct detector layers* per Hough bin and selects layers per
slice by their role (pixel barrel, pixel end-cap, strips). Both need a table of
the detector's sensitive layers, keyed by the ACTS geometry ids (volume, layer).
A profile is that table; it is pure data, so the engine never imports acts.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from acts_hough.edm import layer_key


class SubDetector(IntEnum):
    PIXEL = 0
    SHORT_STRIP = 1
    LONG_STRIP = 2


@dataclass(frozen=True)
class LayerSpec:
    volume_id: int
    layer_id: int
    subdetector: SubDetector
    barrel: bool


@dataclass(frozen=True)
class DetectorProfile:
    """Sensitive layers of a detector, in the ACTS (volume, layer) numbering.

    Barrel layers of one volume must be listed with increasing radius; this is the
    ACTS convention (even layer ids 2, 4, ... outwards) and what "the three innermost
    pixel barrel layers" refers to.
    """

    name: str
    layers: tuple[LayerSpec, ...]
    #: Peak threshold per eta slice of the paper's 13, from the Hough layers a track
    #: crosses there (None: the peak finder's single threshold).
    slice_thresholds: tuple[int, ...] | None = None

    def __post_init__(self):
        keys = [layer_key(s.volume_id, s.layer_id) for s in self.layers]
        if len(set(keys)) != len(keys):
            raise ValueError(f"profile {self.name!r}: duplicate (volume, layer) entries")
        if len(keys) > 255:
            raise ValueError(f"profile {self.name!r}: at most 255 layers are supported")

    @property
    def n_layers(self) -> int:
        return len(self.layers)

    def layer_index(self, volume_id, layer_id) -> np.ndarray:
        """Dense index 0..n_layers-1 of each (volume, layer); ValueError on unknown keys."""
        keys = layer_key(np.asarray(volume_id), np.asarray(layer_id))
        table = np.array([layer_key(s.volume_id, s.layer_id) for s in self.layers], dtype=np.int64)
        order = np.argsort(table)
        sorted_table = table[order]
        pos = np.searchsorted(sorted_table, keys)
        pos = np.clip(pos, 0, len(sorted_table) - 1)
        known = sorted_table[pos] == keys
        if not np.all(known):
            bad = np.unique(keys[~known])
            shown = ", ".join(f"(volume {k >> 16}, layer {k & 0xFFFF})" for k in bad[:8])
            more = f" and {len(bad) - 8} more" if len(bad) > 8 else ""
            raise ValueError(
                f"unknown layer keys for detector profile {self.name!r}: {shown}{more}"
            )
        return order[pos].astype(np.int16)

    def subdetector_codes(self) -> np.ndarray:
        return np.array([int(s.subdetector) for s in self.layers], dtype=np.int8)

    def barrel_flags(self) -> np.ndarray:
        return np.array([s.barrel for s in self.layers], dtype=bool)

    def pixel_barrel_rank(self) -> np.ndarray:
        """Rank of each layer among the pixel barrel layers (0 = innermost), -1 elsewhere."""
        rank = np.full(self.n_layers, -1, dtype=np.int16)
        pix = [
            i
            for i, s in enumerate(self.layers)
            if s.subdetector == SubDetector.PIXEL and s.barrel
        ]
        # ACTS numbers barrel layers outwards, so (volume, layer) order is radial order
        pix.sort(key=lambda i: (self.layers[i].volume_id, self.layers[i].layer_id))
        for r, i in enumerate(pix):
            rank[i] = r
        return rank


#: volume and layer ids share one int64 key, 16 bits each (ACTS uses 8 and 12)
def _volume_layers(volume_id, layer_ids, subdetector, barrel):
    return tuple(LayerSpec(volume_id, lid, subdetector, barrel) for lid in layer_ids)


def _profile(name, volumes, slice_thresholds=None):
    layers = ()
    for volume_id, layer_ids, subdetector, barrel in volumes:
        layers += _volume_layers(volume_id, layer_ids, subdetector, barrel)
    return DetectorProfile(name, layers, slice_thresholds)


#: Thresholds of the paper's 13 slices for the ODD's layout (the Generic detector has
#: the same): a track crosses 7 Hough layers in the barrel (|eta| < 0.7: the fourth
#: pixel layer, four short-strip and two long-strip layers) and 7-10 in the end-caps
#: (|eta| > 1.6), but only 5-6 where barrel and end-caps meet (the slices centred at
#: |eta| = 0.92 and 1.38). A muon scan (300 events x 10 muons, pT 1-100 GeV, PU0)
#: gives the best peak heights per slice: 7 in 83% of the barrel muons, 5-7 at
#: |eta| ~ 1.4, 8-10 at |eta| ~ 2.8. 6 is asked where tracks cross 7 or more,
#: 5 in the transition (NOTES.md: peaks per event and efficiency with and without).
ODD_SLICE_THRESHOLDS = (6, 6, 6, 5, 5, 6, 6, 6, 5, 5, 6, 6, 6)


_P, _S, _L = SubDetector.PIXEL, SubDetector.SHORT_STRIP, SubDetector.LONG_STRIP

#: The Open Data Detector tracker with the ids of ACTS's Gen1 DD4hep build (the ids of
#: ColliderML and of ``../shared/data/odd_tracker_geometry.json``). Layer 2 of volume 16
#: and layer 16 of volume 18 are the passive pixel end-plates, not listed.
ODD = _profile(
    "odd",
    [
        (16, range(4, 17, 2), _P, False),
        (17, range(2, 9, 2), _P, True),
        (18, range(2, 15, 2), _P, False),
        (23, range(2, 13, 2), _S, False),
        (24, range(2, 9, 2), _S, True),
        (25, range(2, 13, 2), _S, False),
        (28, range(2, 13, 2), _L, False),
        (29, range(2, 5, 2), _L, True),
        (30, range(2, 13, 2), _L, False),
    ],
    ODD_SLICE_THRESHOLDS,
)

#: The ACTS Generic detector (same layer layout as the ODD, other volume ids).
GENERIC = _profile(
    "generic",
    [
        (7, range(2, 15, 2), _P, False),
        (8, range(2, 9, 2), _P, True),
        (9, range(2, 15, 2), _P, False),
        (12, range(2, 13, 2), _S, False),
        (13, range(2, 9, 2), _S, True),
        (14, range(2, 13, 2), _S, False),
        (16, range(2, 13, 2), _L, False),
        (17, range(2, 5, 2), _L, True),
        (18, range(2, 13, 2), _L, False),
    ],
    ODD_SLICE_THRESHOLDS,
)

PROFILES = {"odd": ODD, "generic": GENERIC}


def get_profile(profile: str | DetectorProfile) -> DetectorProfile:
    if isinstance(profile, DetectorProfile):
        return profile
    try:
        return PROFILES[profile]
    except KeyError:
        raise ValueError(
            f"unknown detector profile {profile!r}; known: {', '.join(sorted(PROFILES))}"
        ) from None
