"""What the seeder needs of any ACTS tracking geometry: its sensitive layers, read from
the geometry itself, and the detector profile derived from them
(acts_hough.detectors.derive has the rules)."""

from __future__ import annotations

import math
from collections import defaultdict

import acts
import numpy as np

from acts_hough.detectors.derive import LayerGeometry, derive_profile
from acts_hough.hough.layers import DetectorProfile, get_profile, preset_named_for
from acts_hough.hough.slicing import EtaSliceConfig


def _corners(bounds) -> list[tuple[float, float]]:
    """The local corners of a module's bounds (its centre alone for other shapes)."""
    kind = type(bounds).__name__
    v = list(bounds.values())
    if kind == "RectangleBounds":
        return [(v[0], v[1]), (v[2], v[1]), (v[2], v[3]), (v[0], v[3])]
    if kind == "TrapezoidBounds":
        return [(-v[0], -v[2]), (v[0], -v[2]), (v[1], v[2]), (-v[1], v[2])]
    return [(0.0, 0.0)]


def layer_geometry(trackingGeometry) -> list[LayerGeometry]:
    """The sensitive layers of ``trackingGeometry``: ids and the r, z extent of their
    modules (every corner of each module's bounds), in (volume, layer) order."""
    visited = []
    trackingGeometry.visitSurfaces(visited.append, True)
    # a Gen3 geometry numbers its passive layers (beam pipe, end-plates) as sensitive
    # too: only the surfaces of detector elements measure
    surfaces = [s for s in visited if s.isSensitive]
    gctx = acts.GeometryContext.dangerouslyDefaultConstruct()
    normal = acts.Vector3(0.0, 0.0, 1.0)
    points = defaultdict(list)
    count = defaultdict(int)
    for s in surfaces:
        key = (s.geometryId.volume, s.geometryId.layer)
        count[key] += 1
        for x, y in _corners(s.bounds):
            p = s.localToGlobal(gctx, acts.Vector2(x, y), normal)
            points[key].append((math.hypot(p[0], p[1]), p[2]))
    out = []
    for (v, ly), rz in sorted(points.items()):
        a = np.asarray(rz)
        out.append(LayerGeometry(int(v), int(ly), float(a[:, 0].min()), float(a[:, 0].max()),
                                 float(a[:, 1].min()), float(a[:, 1].max()), count[(v, ly)]))
    return out


def profile_from_tracking_geometry(trackingGeometry, name: str = "derived",
                                   slices: EtaSliceConfig = EtaSliceConfig()) -> DetectorProfile:
    """The detector profile of any ACTS tracking geometry (acts_hough.detectors.derive)."""
    return derive_profile(layer_geometry(trackingGeometry), name, slices)


def compare_profiles(derived: DetectorProfile, preset: str | DetectorProfile) -> list[str]:
    """How ``derived`` differs from a hand-written profile, layer by layer (empty: not at all)."""
    preset = get_profile(preset)
    a = {(s.volume_id, s.layer_id): s for s in preset.layers}
    b = {(s.volume_id, s.layer_id): s for s in derived.layers}
    diff = [f"(volume {v}, layer {ly}) only in {preset.name!r}" for v, ly in sorted(set(a) - set(b))]
    diff += [f"(volume {v}, layer {ly}) only in the geometry" for v, ly in sorted(set(b) - set(a))]
    diff += [f"(volume {k[0]}, layer {k[1]}): {a[k]} in {preset.name!r}, {b[k]} from the geometry"
             for k in sorted(set(a) & set(b)) if a[k] != b[k]]
    if preset.slice_thresholds is not None and preset.slice_thresholds != derived.slice_thresholds:
        diff.append(f"slice thresholds {preset.slice_thresholds} in {preset.name!r}, "
                    f"{derived.slice_thresholds} from the geometry")
    return diff


def field_tesla(field) -> float:
    """The z component at the origin, in T, of an ``acts.MagneticFieldProvider`` (a
    number is taken as tesla)."""
    if isinstance(field, (int, float)):
        return float(field)
    if not hasattr(field, "getField"):
        raise TypeError(f"field must be an acts.MagneticFieldProvider or a number of tesla, got {field!r}")
    cache = field.makeCache(acts.MagneticFieldContext())
    return float(field.getField(acts.Vector3(0.0, 0.0, 0.0), cache)[2] / acts.UnitConstants.T)


def profile_for_geometry(named: DetectorProfile, trackingGeometry, logger=None) -> DetectorProfile:
    """The profile the seeder runs with on ``trackingGeometry``: the named one when the
    geometry has exactly its layers, else a preset with the geometry's layers, else the
    one derived from the geometry (``logger``: told which, when it is not the named one)."""
    derived = profile_from_tracking_geometry(trackingGeometry)
    if derived.fingerprint == named.fingerprint:
        return named
    chosen = preset_named_for(derived) or derived
    if logger is not None:
        logger.info(f"the tracking geometry's layers are not those of detector profile {named.name!r} "
                    f"({len(compare_profiles(derived, named))} differences): the seeder uses "
                    f"{'preset ' + repr(chosen.name) if chosen is not derived else 'the profile derived from it'}")
    return chosen
