"""The Open Data Detector tracker, as data: no acts here.

:mod:`.layout` is the description (numbers of the ODD), :mod:`.builder` its modules'
placement, :mod:`.digitization` the smearing configuration, :mod:`.profile` what the
seeder needs, :mod:`.checks` numpy helpers of the validation (hits on surfaces,
material along rays). What ACTS builds of it is the adapter's:
:mod:`acts_hough.acts.odd_geometry` (the tracking geometry) and
:func:`acts_hough.acts.odd_setup.build_odd`.
"""

from __future__ import annotations

from acts_hough.detectors.odd.layout import BFIELD_COLLIDERML_T, BFIELD_DEFAULT_T, VOLUMES  # noqa: F401
from acts_hough.detectors.odd.profile import ODD, ODD_BARRELS, ODD_DISKS  # noqa: F401
