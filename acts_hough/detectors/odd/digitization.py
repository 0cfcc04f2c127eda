"""The smearing digitization of the chains: the ODD's Gaussian resolutions, on any
detector with the ODD's sub-detectors (the ODD, its Python replica, ACTS's Generic
detector), and the long-strip layers with stereo pairs.

Resolutions of the ODD's ``odd-digi-smearing-config.json``: pixels 15 x 15 um (and
25 mm/c in time), short strips 43 um x 1.2 mm (2D "macro pixels"), long strips 72 um
across the strip.

Long strips are 1D in the ODD: double-sided modules (an axial and a stereo sensor,
0.04 rad in the barrel, +-0.02 rad in the end-caps) whose space points ACTS's
``SpacePointMaker`` makes from stereo pairs (``stripGeometrySelection``:
:func:`strip_layers`). By default they are digitized 2D instead, a "macro pixel"
with, along the strip, the resolution a stereo pair gives,
sigma_0 * sqrt(2) / sin(0.04) (2.5 mm): pyacts' SpacePointMaker pairs few of the
replica's tilted barrel long-strip modules, and the Generic detector's strip
modules are single-sided. ``long_strips_2d=False`` is the stereo route (with
``hough_volumes(setup, stereo=True)``).
"""

from __future__ import annotations

import math

from acts_hough.detectors.odd import layout as L

UM = 1e-3  # mm

#: ODD Gaussian smearing resolutions (mm; time in mm/c)
PIXEL = {"local0": 15 * UM, "local1": 15 * UM, "time": 25.0}
SHORT_STRIP = {"local0": 43 * UM, "local1": 1.2}
LONG_STRIP = {"local0": 72 * UM}
LONG_STRIP_STEREO_RAD = 0.04

#: along-strip resolution of a long-strip stereo pair (the 2D long strips)
LONG_STRIP_LOCAL1 = LONG_STRIP["local0"] * math.sqrt(2.0) / math.sin(LONG_STRIP_STEREO_RAD)

#: ACTS bound parameter index of time
_TIME_INDEX = 5


def _gauss(index: int, sigma: float) -> dict:
    return {"index": index, "mean": 0.0, "stddev": float(sigma), "type": "Gauss"}


def smearing_entries(volumes=L.VOLUMES, pixel_time: bool = True, long_strips_2d: bool = True):
    """(volume, list of smearers) for every tracker volume; ``volumes`` maps pixel,
    short_strip and long_strip to volume ids (default: the ODD's)."""
    pixel = [_gauss(0, PIXEL["local0"]), _gauss(1, PIXEL["local1"])]
    if pixel_time:
        pixel.append(_gauss(_TIME_INDEX, PIXEL["time"]))
    short = [_gauss(0, SHORT_STRIP["local0"]), _gauss(1, SHORT_STRIP["local1"])]
    long_ = [_gauss(0, LONG_STRIP["local0"])]
    if long_strips_2d:
        long_.append(_gauss(1, LONG_STRIP_LOCAL1))
    return ([(v, pixel) for v in volumes["pixel"]] + [(v, short) for v in volumes["short_strip"]]
            + [(v, long_) for v in volumes["long_strip"]])


def smearing_config(volumes=L.VOLUMES, **kwargs) -> dict:
    """The configuration in ACTS's JSON geometry-hierarchy-map format (per volume)."""
    return {
        "acts-geometry-hierarchy-map": {
            "format-version": 0,
            "value-identifier": "digitization-configuration",
        },
        "entries": [
            {"volume": v, "value": {"smearing": smearers}}
            for v, smearers in smearing_entries(volumes, **kwargs)
        ],
    }


def describe(long_strips_2d: bool = True) -> dict:
    """A short description for the summary."""
    return {
        "type": "gaussian smearing (ODD resolutions)",
        "pixel_um": [15, 15],
        "pixel_time_mm_over_c": PIXEL["time"],
        "short_strip_mm": [SHORT_STRIP["local0"], SHORT_STRIP["local1"]],
        "long_strip_mm": [LONG_STRIP["local0"], round(LONG_STRIP_LOCAL1, 3)] if long_strips_2d
        else [LONG_STRIP["local0"]],
    }


def strip_layers():
    """(volume, layer) of every ODD long-strip layer (double-sided: stereo space points)."""
    return tuple(
        (l_.volume_id, l_.layer_id) for l_ in L.LAYERS if l_.volume_id in L.LONG_STRIP_VOLUMES
    )
