"""Smearing digitization configuration written by the project from the ODD resolutions.

The numbers are the Gaussian smearing resolutions of the Open Data Detector
(``odd-digi-smearing-config.json`` of ACTS, as collected in the project's ODD geometry
notes): pixels 15 x 15 um with a time resolution of 25 mm/c, short strips 43 um x
1.2 mm, long strips 72 um (1D in the ODD, read by stereo pairs).

The Generic detector has the ODD's layer layout but single-sided strip modules, so
long strips cannot form stereo space points. There the long-strip measurement is a
2D "macro pixel": 72 um across the strip and, along it, the resolution an ODD stereo
pair gives, sigma_0 * sqrt(2) / sin(stereo angle) with the barrel's 0.04 rad stereo
angle (2.5 mm). This is documented in the log and the summary's ``digitization`` entry.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from acts_hough.atomic import write_text

UM = 1e-3  # mm

#: ODD Gaussian smearing resolutions (mm; time in mm/c)
ODD_PIXEL = {"local0": 15 * UM, "local1": 15 * UM, "time": 25.0}
ODD_SHORT_STRIP = {"local0": 43 * UM, "local1": 1.2}
ODD_LONG_STRIP = {"local0": 72 * UM}
ODD_LONG_STRIP_STEREO_RAD = 0.04

#: along-strip resolution of a long-strip stereo pair, used on single-sided detectors
LONG_STRIP_LOCAL1 = ODD_LONG_STRIP["local0"] * math.sqrt(2.0) / math.sin(ODD_LONG_STRIP_STEREO_RAD)

#: volumes of each subdetector, per detector profile name
VOLUMES = {
    "generic": {"pixel": (7, 8, 9), "short_strip": (12, 13, 14), "long_strip": (16, 17, 18)},
    "odd": {"pixel": (16, 17, 18), "short_strip": (23, 24, 25), "long_strip": (28, 29, 30)},
}

#: ACTS bound parameter index of time
_TIME_INDEX = 5


def _gauss(index: int, sigma: float) -> dict:
    return {"index": index, "mean": 0.0, "stddev": float(sigma), "type": "Gauss"}


def smearing_entries(detector: str, pixel_time: bool = True, long_strips_2d: bool = True):
    """(volume, list of smearers) for every tracker volume of ``detector``.

    Long strips are 2D "macro pixels" with the stereo-pair resolution along the
    strip by default, on the ODD too: pyacts' SpacePointMaker pairs few of the
    replica's tilted barrel long-strip modules (709 stereo points in volume 29
    of a ttbar PU200 event, Hough track efficiency 0.83 instead of 0.96), so
    1D strips with stereo pairing (``long_strips_2d=False`` and
    ``houghVolumes(setup, stereo=True)``) are an option, not the default.
    """
    vols = VOLUMES[detector]
    pixel = [_gauss(0, ODD_PIXEL["local0"]), _gauss(1, ODD_PIXEL["local1"])]
    if pixel_time:
        pixel.append(_gauss(_TIME_INDEX, ODD_PIXEL["time"]))
    short = [_gauss(0, ODD_SHORT_STRIP["local0"]), _gauss(1, ODD_SHORT_STRIP["local1"])]
    long_ = [_gauss(0, ODD_LONG_STRIP["local0"])]
    if long_strips_2d:
        long_.append(_gauss(1, LONG_STRIP_LOCAL1))
    out = []
    for v in vols["pixel"]:
        out.append((v, pixel))
    for v in vols["short_strip"]:
        out.append((v, short))
    for v in vols["long_strip"]:
        out.append((v, long_))
    return out


def smearing_config(detector: str, **kwargs) -> dict:
    """The digitization configuration in ACTS's JSON geometry-hierarchy-map format."""
    return {
        "acts-geometry-hierarchy-map": {
            "format-version": 0,
            "value-identifier": "digitization-configuration",
        },
        "entries": [
            {"volume": v, "value": {"smearing": smearers}}
            for v, smearers in smearing_entries(detector, **kwargs)
        ],
    }


def write_smearing_config(path, detector: str, **kwargs) -> Path:
    """Write the configuration (atomically) and return its path."""
    return write_text(path, json.dumps(smearing_config(detector, **kwargs), indent=1))


def describe(detector: str) -> dict:
    """A short description for the summary."""
    return {
        "type": "gaussian smearing (ODD resolutions)",
        "pixel_um": [15, 15],
        "pixel_time_mm_over_c": ODD_PIXEL["time"],
        "short_strip_mm": [ODD_SHORT_STRIP["local0"], ODD_SHORT_STRIP["local1"]],
        "long_strip_mm": [ODD_LONG_STRIP["local0"], round(LONG_STRIP_LOCAL1, 3)],
    }
