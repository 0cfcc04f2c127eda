"""The detector of a chain, asked for by name.

Every package of :mod:`acts_hough.detectors` with a ``setup`` module is a detector of
the chains: the module names what it provides (``NAMES``) and builds it
(``getDetector(name)`` -> :class:`DetectorSetup`), with everything the chain needs to
know of it: tracking geometry, field, volumes, digitization, space-point selections.
Adding a detector touches its own package only.
"""

from __future__ import annotations

import importlib
from collections import namedtuple
from pathlib import Path

DetectorSetup = namedtuple(
    "DetectorSetup",
    [
        "name",  # what runs: "odd", "odd-dd4hep", "generic"
        "requested",  # what the user asked for
        "detector",  # the handle that owns the detector elements: keep it alive
        "trackingGeometry",
        "decorators",
        "field",
        "bfieldT",  # the constant field in T (the Hough seeder's and the triplet seeder's too)
        "profile",  # acts_hough detector profile name; None: derived from the tracking geometry
        "volumes",  # dict: pixel / short_strip / long_strip -> volume ids
        "tripletSelection",  # (volume, layer) of the triplet seeder's space points
        "stereoLayers",  # (volume, layer) of the double-sided strips (stereo pairs); () none
        "digiConfig",  # the smearing digitization, ACTS's JSON format (a dict)
        "digitization",  # its description for the summary
        "note",
    ],
)


class OptionError(ValueError):
    """A bad option (the CLI turns it into an argparse error)."""


def _setupModules():
    """The ``setup`` module of every detector package, in the order of their names."""
    import acts_hough.detectors as package

    for folder in sorted({d for p in package.__path__ for d in Path(p).iterdir() if (d / "setup.py").is_file()}):
        yield importlib.import_module(f"{package.__name__}.{folder.name}.setup")


def detectorNames() -> tuple[str, ...]:
    """The detectors of the chains (the default, "odd", first)."""
    names = [n for m in _setupModules() for n in m.NAMES]
    return tuple(sorted(names, key=lambda n: (n != "odd", n)))


def getDetector(name: str = "odd") -> DetectorSetup:
    """The detector ``name`` (see :func:`detectorNames`), built."""
    for module in _setupModules():
        if name in module.NAMES:
            return module.getDetector(name)
    raise OptionError(f"unknown detector {name!r}; use {', '.join(detectorNames())}")


def houghVolumes(setup: DetectorSetup, stereo: bool = False):
    """(volumes with one point per measurement, layers with stereo strip pairs) of the
    Hough seeder, which uses every tracker layer.

    By default the long strips are digitized 2D (see
    :mod:`acts_hough.detectors.odd.digitization`) and give one point per measurement;
    with ``stereo=True``, on a detector with double-sided strips, their space points
    are the stereo pairs, as in the paper.
    """
    v = setup.volumes
    if stereo and setup.stereoLayers:
        return tuple(v["pixel"]) + tuple(v["short_strip"]), tuple(setup.stereoLayers)
    return tuple(v["pixel"]) + tuple(v["short_strip"]) + tuple(v["long_strip"]), ()
