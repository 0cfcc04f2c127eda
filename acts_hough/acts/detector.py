"""The detector of a chain, asked for by name.

Every module of ``SETUPS`` is a detector of the chains: it names what it provides
(``NAMES``) and builds it (``getDetector(name)`` -> :class:`DetectorSetup`), with
everything the chain needs to know of it: tracking geometry, field, volumes,
digitization, space-point selections. Its data (layout, layer table, digitization)
lie in its package of :mod:`acts_hough.detectors`, which knows no acts.
"""

from __future__ import annotations

from acts_hough.acts import generic_setup, odd_setup
from acts_hough.acts.detector_setup import DetectorSetup, OptionError

__all__ = ["SETUPS", "DetectorSetup", "OptionError", "detector_names", "getDetector", "hough_volumes"]

#: the detectors of the chains: each module names what it provides (``NAMES``) and
#: builds it (``getDetector(name)``)
SETUPS = (odd_setup, generic_setup)


def detector_names() -> tuple[str, ...]:
    """The detectors of the chains (the default, "odd", first)."""
    names = [n for m in SETUPS for n in m.NAMES]
    return tuple(sorted(names, key=lambda n: (n != "odd", n)))


def getDetector(name: str = "odd") -> DetectorSetup:
    """The detector ``name`` (see :func:`detector_names`), built."""
    for module in SETUPS:
        if name in module.NAMES:
            return module.getDetector(name)
    raise OptionError(f"unknown detector {name!r}; use {', '.join(detector_names())}")


def hough_volumes(setup: DetectorSetup, stereo: bool = False):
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
