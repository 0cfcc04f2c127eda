"""The ODD in the ACTS chains (:func:`acts_hough.acts.detector.getDetector`).

``odd``: the ODD tracker built in Python without DD4hep (:func:`build_odd`,
:mod:`acts_hough.acts.odd_geometry`), with the
ODD's volume and layer ids. ``odd-dd4hep``: the real ODD through DD4hep, where the
installed acts has it (the pyacts wheel has not). Both in the constant field of
``layout.BFIELD_DEFAULT_T``.
"""

from __future__ import annotations

from collections import namedtuple

from acts_hough.acts.detector_setup import DetectorSetup, OptionError
from acts_hough.detectors.odd import digitization
from acts_hough.detectors.odd import layout as L
from acts_hough.detectors.odd.layout import BFIELD_DEFAULT_T

NAMES = ("odd", "odd-dd4hep", "odd-moved")

#: the usual pixel selection of the triplet seeder (ACTS's ODD seeding config): the
#: barrel and the four innermost disks of each pixel end-cap
TRIPLET_SELECTION = (
    tuple((17, l_) for l_ in (2, 4, 6, 8))
    + tuple((18, l_) for l_ in (2, 4, 6, 8))
    + tuple((16, l_) for l_ in (10, 12, 14, 16))
)

NOTES = {
    "odd": "Open Data Detector tracker built in Python without DD4hep (acts_hough.detectors.odd)",
    "odd-dd4hep": "Open Data Detector (DD4hep)",
    "odd-moved": "the ODD built in Python with its strip layers moved and renumbered (no preset: the seeder "
                 "derives its profile from the geometry; acts_hough.detectors.odd.moved)",
}


OddSetup = namedtuple("OddSetup", ["detector", "trackingGeometry", "field"])


def build_odd(bfield_tesla: float = BFIELD_DEFAULT_T, logLevel=None, layers=None) -> OddSetup:
    """The ODD replica: (detector handle, tracking geometry, constant field).

    ``detector`` owns the detector elements the sensitive surfaces point at: keep the
    returned tuple (or ``detector``) alive as long as the geometry is used.
    ``bfield_tesla``: 2 T (ODD up to v5, the paper) by default, 3 T for ColliderML;
    ``layers``: other sensitive layers in the ODD's volumes (None: the ODD's).
    The chains' whole ACTS setup (digitization, selections) is :func:`getDetector`'s.
    """
    import acts

    from acts_hough.acts.odd_geometry import build_odd_geometry

    geo = build_odd_geometry(logLevel=logLevel, layers=layers)
    field = acts.ConstantBField(acts.Vector3(0.0, 0.0, bfield_tesla * acts.UnitConstants.T))
    return OddSetup(geo, geo.trackingGeometry, field)


def getDetector(name: str = "odd"):
    """The ODD (``name``: one of :data:`NAMES`) as an ``acts_hough.acts.detector.DetectorSetup``."""
    import acts

    profile, stereo = "odd", digitization.strip_layers()
    if name in ("odd", "odd-moved"):
        from acts_hough.detectors.odd.moved import moved_layers

        odd = build_odd(bfield_tesla=L.BFIELD_DEFAULT_T, layers=moved_layers() if name == "odd-moved" else None)
        detector, geometry, decorators, field = odd.detector, odd.trackingGeometry, [], odd.field
        if name == "odd-moved":  # no preset, and no stereo pairs under the new ids
            profile, stereo = None, ()
    elif name == "odd-dd4hep":
        detector = _dd4hep_odd()
        geometry, decorators = detector.trackingGeometry(), detector.contextDecorators()
        field = acts.ConstantBField(acts.Vector3(0.0, 0.0, L.BFIELD_DEFAULT_T * acts.UnitConstants.T))
    else:
        raise ValueError(f"not an ODD: {name!r}; use one of {NAMES}")
    return DetectorSetup(
        name=name, requested=name, detector=detector, trackingGeometry=geometry,
        decorators=decorators, field=field, bfieldT=L.BFIELD_DEFAULT_T, profile=profile, volumes=L.VOLUMES,
        tripletSelection=TRIPLET_SELECTION, stereoLayers=stereo,
        digiConfig=digitization.smearing_config(L.VOLUMES), digitization=digitization.describe(),
        note=NOTES[name],
    )


def _dd4hep_odd():
    try:
        import importlib

        importlib.import_module("acts.examples.dd4hep")
        return importlib.import_module("acts.examples.odd").getOpenDataDetector()
    except Exception as exc:  # stubs in the pyacts wheel raise on use
        raise OptionError(
            "--detector odd-dd4hep needs an acts build with DD4hep and the ODD "
            f"(the installed acts has none: {type(exc).__name__}: {exc}); "
            "use --detector odd or generic"
        ) from exc
