"""Smearing digitization of the ODD replica, and the strip space-point selection.

Resolutions from :mod:`acts_hough.detectors.odd.layout` (the ODD's ``odd-digi-smearing-config``):
pixels 15 x 15 um (and 25 mm/c in time), short strips 43 um x 1.2 mm (2D "macro
pixels"), long strips 72 um across the strip, 1D. The long-strip modules are
double-sided (one axial and one stereo sensor: 0.04 rad in the barrel, +-0.02 rad in
the end-caps), so their space points are made by ACTS's ``SpacePointMaker`` from
stereo pairs: :func:`strip_geometry_selection` is the ``stripGeometrySelection`` it
needs (every long-strip layer; it pairs each sensor with the sensor whose centre is
nearest, which in this layout is always the other side of the same module).
"""

from __future__ import annotations

import json
from pathlib import Path

from acts_hough.atomic import write_text
from acts_hough.detectors.odd import layout as L

_TIME_INDEX = 5  # ACTS bound parameter index of time


def _gauss(index, sigma):
    return {"index": index, "mean": 0.0, "stddev": float(sigma), "type": "Gauss"}


def smearers(volume_id: int, pixel_time: bool = True) -> list:
    lay = L.layers(volume_id)[0]
    s0, s1 = lay.resolution
    out = [_gauss(0, s0)]
    if s1 is not None:
        out.append(_gauss(1, s1))
    if pixel_time and volume_id in L.PIXEL_VOLUMES:
        out.append(_gauss(_TIME_INDEX, PIXEL_TIME_SIGMA))
    return out


#: pixel time resolution, mm/c (the ODD's "time" variant of the smearing config)
PIXEL_TIME_SIGMA = 25.0


def smearing_config(pixel_time: bool = True) -> dict:
    """The configuration in ACTS's JSON geometry-hierarchy-map format (per volume)."""
    vols = L.PIXEL_VOLUMES + L.SHORT_STRIP_VOLUMES + L.LONG_STRIP_VOLUMES
    return {
        "acts-geometry-hierarchy-map": {
            "format-version": 0,
            "value-identifier": "digitization-configuration",
        },
        "entries": [{"volume": v, "value": {"smearing": smearers(v, pixel_time)}} for v in vols],
    }


def write_smearing_config(path, pixel_time: bool = True) -> Path:
    """Write the configuration (atomically) and return its path."""
    return write_text(path, json.dumps(smearing_config(pixel_time), indent=1))


def strip_layers():
    """(volume, layer) of every long-strip layer (double-sided: stereo space points)."""
    return tuple(
        (l_.volume_id, l_.layer_id) for l_ in L.LAYERS if l_.volume_id in L.LONG_STRIP_VOLUMES
    )


def pixel_like_layers():
    """(volume, layer) of every layer with 2D measurements (pixels and short strips)."""
    return tuple(
        (l_.volume_id, l_.layer_id) for l_ in L.LAYERS if l_.volume_id not in L.LONG_STRIP_VOLUMES
    )


def strip_geometry_selection():
    """``SpacePointMaker.Config.stripGeometrySelection`` for the long strips."""
    import acts

    return [acts.GeometryIdentifier(volume=v, layer=l_) for v, l_ in strip_layers()]


def describe() -> dict:
    return {
        "type": "gaussian smearing (ODD resolutions)",
        "pixel_um": [15, 15],
        "pixel_time_mm_over_c": PIXEL_TIME_SIGMA,
        "short_strip_mm": [0.043, 1.2],
        "long_strip_mm": [0.072],
        "long_strip_space_points": "stereo pairs (SpacePointMaker stripGeometrySelection)",
    }
