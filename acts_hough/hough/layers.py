"""The layers the engine counts: a detector profile, as the engine sees it.

The engine counts *distinct detector layers* per Hough bin and selects layers per
slice by their role (pixel barrel, pixel end-cap, strips). Both need a table of
the detector's sensitive layers, keyed by opaque (volume, layer) ids. A profile is
that table, pure data; the profiles of real detectors live in ``acts_hough.detectors``,
which registers them by name (``HoughConfig(detector="odd")``).
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from enum import IntEnum
from functools import cached_property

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
        keys = self.layer_keys.tolist()
        if len(set(keys)) != len(keys):
            raise ValueError(f"profile {self.name!r}: duplicate (volume, layer) entries")
        if len(keys) > 255:
            raise ValueError(f"profile {self.name!r}: at most 255 layers are supported")

    @property
    def n_layers(self) -> int:
        return len(self.layers)

    @cached_property
    def layer_keys(self) -> np.ndarray:
        """The (volume, layer) key of each layer, in the profile's order."""
        return np.array([layer_key(s.volume_id, s.layer_id) for s in self.layers], dtype=np.int64)

    @cached_property
    def fingerprint(self) -> str:
        """A digest of the layer table (ids, sub-detector, barrel or end-cap): equal for
        two profiles of the same layers, whatever their names; a model card records the
        one it was trained on."""
        rows = sorted((s.volume_id, s.layer_id, int(s.subdetector), int(s.barrel)) for s in self.layers)
        return hashlib.sha256(";".join(",".join(map(str, r)) for r in rows).encode()).hexdigest()[:16]

    def has_layer(self, volume_id, layer_id) -> np.ndarray:
        """Per (volume, layer): is it one of the profile's layers?"""
        return np.isin(layer_key(np.asarray(volume_id), np.asarray(layer_id)), self.layer_keys)

    def layer_index(self, volume_id, layer_id) -> np.ndarray:
        """Dense index 0..n_layers-1 of each (volume, layer); ValueError on unknown keys."""
        keys = layer_key(np.asarray(volume_id), np.asarray(layer_id))
        table = self.layer_keys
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


def hough_layer_selection(profile: DetectorProfile, excluded_pixel_barrel_layers: int) -> np.ndarray:
    """Per layer of the profile: is it used by the Hough transform?

    Every strip layer, every pixel end-cap disk and the pixel barrel layers beyond
    the ``excluded_pixel_barrel_layers`` innermost ones.
    """
    sub = profile.subdetector_codes()
    rank = profile.pixel_barrel_rank()
    pixel_barrel = (sub == SubDetector.PIXEL) & profile.barrel_flags()
    return ~pixel_barrel | (rank >= excluded_pixel_barrel_layers)


#: the profiles known by name (acts_hough.detectors registers the real detectors)
PROFILES: dict[str, DetectorProfile] = {}


def register_profile(profile: DetectorProfile) -> DetectorProfile:
    PROFILES[profile.name] = profile
    return profile


def preset_named_for(profile: DetectorProfile) -> DetectorProfile | None:
    """The registered profile with the same layer table, if any."""
    for known in PROFILES.values():
        if known.fingerprint == profile.fingerprint:
            return known
    return None


def get_profile(profile: str | DetectorProfile) -> DetectorProfile:
    if isinstance(profile, DetectorProfile):
        return profile
    try:
        return PROFILES[profile]
    except KeyError:
        raise ValueError(
            f"unknown detector profile {profile!r}; known: {', '.join(sorted(PROFILES))}"
        ) from None
