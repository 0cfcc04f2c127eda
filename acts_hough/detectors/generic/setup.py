"""ACTS's Generic detector in the ACTS chains (:func:`acts_hough.acts.detector.getDetector`).

The ODD's layer layout with other volume ids (7-9 pixel, 12-14 short strips, 16-18
long strips) and single-sided strip modules: the long strips are digitized 2D and
there are no stereo pairs.
"""

from __future__ import annotations

import numpy as np

from acts_hough.detectors.odd import digitization

NAMES = ("generic",)

#: the field of the chains on the Generic detector
BFIELD_T = 2.0

VOLUMES = {"pixel": (7, 8, 9), "short_strip": (12, 13, 14), "long_strip": (16, 17, 18)}

#: the usual pixel selection of the triplet seeder (ACTS's generic seeding config): the
#: barrel and the four innermost disks of each pixel end-cap
TRIPLET_SELECTION = (
    tuple((8, l_) for l_ in (2, 4, 6, 8))
    + tuple((9, l_) for l_ in (2, 4, 6, 8))
    + tuple((7, l_) for l_ in (8, 10, 12, 14))
)

#: ODD volume -> Generic detector volume of the same layers
ODD_TO_GENERIC_VOLUME = {16: 7, 17: 8, 18: 9, 23: 12, 24: 13, 25: 14, 28: 16, 29: 17, 30: 18}


def from_odd_ids(volume_id: np.ndarray, layer_id: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(volume, layer) ids of the Generic detector for ODD ids of the same layers (the
    ODD's negative pixel end-cap counts its end-plate as layer 2)."""
    layer_id = np.where(volume_id == 16, layer_id - 2, layer_id)
    volume_id = np.vectorize(ODD_TO_GENERIC_VOLUME.get, otypes=[np.int32])(volume_id)
    return volume_id, layer_id


def getDetector(name: str = "generic"):
    """The Generic detector as an ``acts_hough.acts.detector.DetectorSetup``."""
    import acts
    import acts.examples

    from acts_hough.acts.detector import DetectorSetup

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
