"""ACTS's Generic detector in the ACTS chains (:func:`acts_hough.acts.detector.getDetector`).

The ODD's layer layout with other volume ids (7-9 pixel, 12-14 short strips, 16-18
long strips) and single-sided strip modules: the long strips are digitized 2D and
there are no stereo pairs.
"""

from __future__ import annotations

from acts_hough.acts import odd_setup
from acts_hough.acts.detector_setup import DetectorSetup
from acts_hough.detectors.generic import VOLUME_OF_ODD, from_odd_ids
from acts_hough.detectors.odd import digitization
from acts_hough.detectors.odd import layout as odd_layout

NAMES = ("generic",)

#: the field of the chains on the Generic detector
BFIELD_T = 2.0

#: the ODD's sub-detector volumes, renumbered
VOLUMES = {kind: tuple(VOLUME_OF_ODD[v] for v in vols) for kind, vols in odd_layout.VOLUMES.items()}

#: the usual pixel selection of the triplet seeder (ACTS's generic seeding config, the
#: ODD's renumbered): the barrel and the four innermost disks of each pixel end-cap
TRIPLET_SELECTION = tuple((int(v), int(ly)) for v, ly in (from_odd_ids(*s) for s in odd_setup.TRIPLET_SELECTION))


def getDetector(name: str = "generic"):
    """The Generic detector as an ``acts_hough.acts.detector.DetectorSetup``."""
    import acts
    import acts.examples

    if name not in NAMES:
        raise ValueError(f"not the Generic detector: {name!r}")
    det = acts.examples.GenericDetector()
    return DetectorSetup(
        name=name, requested=name, detector=det, trackingGeometry=det.trackingGeometry(),
        decorators=det.contextDecorators(),
        field=acts.ConstantBField(acts.Vector3(0.0, 0.0, BFIELD_T * acts.UnitConstants.T)),
        bfieldT=BFIELD_T, profile="generic", volumes=VOLUMES, tripletSelection=TRIPLET_SELECTION,
        stereoLayers=(), digiConfig=digitization.smearing_config(VOLUMES),
        digitization=digitization.describe(), note="ACTS Generic detector (ODD-like layer layout)",
    )
