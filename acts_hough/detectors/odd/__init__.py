"""The Open Data Detector tracker without DD4hep: built in Python on pyacts.

``build_odd()`` is the one call a chain needs::

    from acts_hough.detectors.odd import build_odd
    odd = build_odd(bfield_tesla=2.0)
    odd.trackingGeometry, odd.field   # keep ``odd`` alive while in use

:mod:`.layout` is the description (numbers of the ODD, pure data), :mod:`.builder`
the ACTS geometry, :mod:`.digitization` the smearing configuration, :mod:`.setup` what the
ACTS chains build of it, :mod:`.profile` what the seeder needs, :mod:`.checks`
numpy helpers of the validation (hits on surfaces, material along rays).
"""

from __future__ import annotations

from collections import namedtuple

from acts_hough.detectors.odd.layout import BFIELD_COLLIDERML_T, BFIELD_DEFAULT_T, VOLUMES  # noqa: F401
from acts_hough.detectors.odd.profile import ODD, ODD_BARRELS, ODD_DISKS  # noqa: F401

OddSetup = namedtuple("OddSetup", ["detector", "trackingGeometry", "field"])


def build_odd(bfield_tesla: float = BFIELD_DEFAULT_T, logLevel=None, layers=None) -> OddSetup:
    """The ODD replica: (detector handle, tracking geometry, constant field).

    ``detector`` owns the detector elements the sensitive surfaces point at: keep the
    returned tuple (or ``detector``) alive as long as the geometry is used.
    ``bfield_tesla``: 2 T (ODD up to v5, the paper) by default, 3 T for ColliderML;
    ``layers``: other sensitive layers in the ODD's volumes (None: the ODD's).
    The chains' whole ACTS setup (digitization, selections) is :mod:`.setup`'s.
    """
    import acts

    from acts_hough.detectors.odd import builder

    geo = builder.build_odd_geometry(logLevel=logLevel, layers=layers)
    field = acts.ConstantBField(acts.Vector3(0.0, 0.0, bfield_tesla * acts.UnitConstants.T))
    return OddSetup(geo, geo.trackingGeometry, field)
