"""What a chain knows of its detector (:class:`DetectorSetup`), made by the detectors'
setup modules (:data:`acts_hough.acts.detector.SETUPS`), and the error of a bad
detector option."""

from __future__ import annotations

from collections import namedtuple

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
