"""A detector profile derived from the layers of any tracking geometry.

The hand-written profiles (:mod:`acts_hough.detectors.odd.profile`, ``generic``) are
presets. Any other detector gets its profile from the geometry's sensitive layers by
rules that need no table per detector:

- **barrel or end-cap**: a layer whose modules spread further in z than in r is a
  barrel layer (a cylinder); the others are disks.
- **sub-detector**: the sensitive volumes form sub-detectors, each a barrel volume and
  the end-cap volumes whose radial range overlaps it most; outwards from the beam, the
  first sub-detector is the pixels, the second the short strips, every further one the
  long strips (the ODD's and the Generic detector's order, and the usual one of a
  silicon tracker). A volume with no barrel of its own takes the nearest one in radius.
- **Hough layers**: every layer but the ``excluded_pixel_barrel_layers`` innermost pixel
  barrel layers (the engine's own rule, acts_hough.hough.layers.hough_layer_selection).
- **coarse z** (data that keep a strip hit at its strip's centre): the barrel layers of
  the long strips (acts_hough.io.colliderml.coarse_z_layers reads them off the profile).
- **peak threshold per slice**: 6 where the straight tracks of the slice (its eta
  interval, vertices over the luminous region) cross 7 Hough layers or more on average,
  5 elsewhere: where barrel and end-caps meet. On the ODD's layout this is its
  hand-written table, which a muon scan chose (NOTES.md).

The geometry comes in as :class:`LayerGeometry` records; acts_hough.acts.geometry reads
them from an ``acts.TrackingGeometry``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from acts_hough.hough.layers import DetectorProfile, LayerSpec, SubDetector, hough_layer_selection
from acts_hough.hough.slicing import EtaSliceConfig

#: peak thresholds where tracks cross at least / fewer than CROSSED_FOR_HIGH Hough layers
HIGH_THRESHOLD, LOW_THRESHOLD, CROSSED_FOR_HIGH = 6, 5, 7


@dataclass(frozen=True)
class LayerGeometry:
    """One sensitive layer as the geometry has it: ids and the extent of its modules
    (mm; r and z of the module surfaces, their bounds included)."""

    volume_id: int
    layer_id: int
    r_min: float
    r_max: float
    z_min: float
    z_max: float
    n_surfaces: int = 0

    @property
    def barrel(self) -> bool:
        return (self.z_max - self.z_min) > (self.r_max - self.r_min)

    @property
    def r(self) -> float:
        return 0.5 * (self.r_min + self.r_max)

    @property
    def z(self) -> float:
        return 0.5 * (self.z_min + self.z_max)


def _overlap(a, b) -> float:
    return min(a[1], b[1]) - max(a[0], b[0])


def subdetectors(layers: list[LayerGeometry]) -> dict[int, SubDetector]:
    """The sub-detector of every volume (see the module's rules)."""
    volumes = sorted({g.volume_id for g in layers})
    extent = {v: (min(g.r_min for g in layers if g.volume_id == v), max(g.r_max for g in layers if g.volume_id == v))
              for v in volumes}
    barrels = sorted((v for v in volumes if all(g.barrel for g in layers if g.volume_id == v)),
                     key=lambda v: extent[v][0])
    if not barrels:
        raise ValueError("the geometry has no barrel volume of sensitive layers: no profile can be derived")
    rank = {}
    for v in volumes:
        if v in barrels:
            rank[v] = barrels.index(v)
            continue
        overlaps = [_overlap(extent[v], extent[b]) for b in barrels]
        best = int(np.argmax(overlaps))
        if overlaps[best] <= 0:  # no barrel at its radii: the nearest one
            best = int(np.argmin([abs(sum(extent[v]) - sum(extent[b])) for b in barrels]))
        rank[v] = best
    kinds = (SubDetector.PIXEL, SubDetector.SHORT_STRIP)
    return {v: kinds[rank[v]] if rank[v] < len(kinds) else SubDetector.LONG_STRIP for v in volumes}


def _crossed(layers: list[LayerGeometry], hough: np.ndarray, eta: float, z0: float) -> int:
    """Hough layers a straight track from (0, 0, ``z0``) at ``eta`` crosses."""
    t = math.sinh(eta)
    n = 0
    for g, used in zip(layers, hough, strict=True):
        if not used:
            continue
        if g.barrel:
            n += g.z_min <= z0 + g.r * t <= g.z_max
        elif t != 0.0 and (g.z - z0) / t > 0.0:
            n += g.r_min <= (g.z - z0) / t <= g.r_max
    return n


def slice_thresholds(layers: list[LayerGeometry], hough: np.ndarray,
                     slices: EtaSliceConfig = EtaSliceConfig()) -> tuple[int, ...]:
    """The peak threshold of each slice (the module's rule), from the layers crossed by
    tracks on a grid of the slice's eta interval and of the vertex range."""
    z0s = np.linspace(-slices.z0_max_mm, slices.z0_max_mm, 7)
    out = []
    for c in slices.centres:
        etas = np.linspace(c - slices.half_width, c + slices.half_width, 41)
        mean = np.mean([_crossed(layers, hough, eta, z0) for eta in etas for z0 in z0s])
        # a tolerance for the sums of exact integers: the barrel's slices sit at 7.0
        out.append(HIGH_THRESHOLD if mean >= CROSSED_FOR_HIGH - 1e-9 else LOW_THRESHOLD)
    return tuple(out)


def derive_profile(layers: list[LayerGeometry], name: str = "derived",
                   slices: EtaSliceConfig = EtaSliceConfig()) -> DetectorProfile:
    """The profile of a detector with these sensitive layers, in (volume, layer) order."""
    if not layers:
        raise ValueError("the geometry has no sensitive layers: no profile can be derived")
    layers = sorted(layers, key=lambda g: (g.volume_id, g.layer_id))
    kind = subdetectors(layers)
    specs = tuple(LayerSpec(g.volume_id, g.layer_id, kind[g.volume_id], g.barrel) for g in layers)
    profile = DetectorProfile(name, specs)
    hough = hough_layer_selection(profile, slices.excluded_pixel_barrel_layers)
    return DetectorProfile(name, specs, slice_thresholds(layers, hough, slices))


def layers_of_layout(barrels, disks) -> list[LayerGeometry]:
    """LayerGeometry records of a layout given as ideal cylinders (volume, layer, r, half z,
    ...) and disks (volume, layer, z, r min, r max, ...), as the ODD's profile module lists
    them (for comparisons without ACTS)."""
    out = [LayerGeometry(int(v), int(ly), r - 1.0, r + 1.0, -hz, hz) for v, ly, r, hz, *_ in barrels]
    out += [LayerGeometry(int(v), int(ly), r0, r1, z - 1.0, z + 1.0) for v, ly, z, r0, r1, *_ in disks]
    return out
