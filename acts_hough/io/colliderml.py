"""ColliderML data: the seeder's preset for it and what its hits leave uncertain.

ColliderML simulates the ODD in Geant4 at 3 T and keeps the 1D long-strip hits at
their strip centre. In the barrel (volume 29) the strips run along z, so such a hit
has the true r and phi but a z known only to its module centre, up to 54 mm off
(acts_hough.io.strips says why the barrel hits stay there): those points are marked
``SpacePoints.coarse_z`` for the seed cleaning.
"""

from __future__ import annotations

from acts_hough.detectors.odd.layout import BFIELD_COLLIDERML_T
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.layers import DetectorProfile, SubDetector
from acts_hough.hough.seeds import SeedConfig

#: half the length of a barrel long-strip module: how far a strip centre's z may be off
STRIP_CENTRE_Z_MM = 54.0


def colliderml_config(**kwargs) -> HoughConfig:
    """The seeder for ColliderML data: ODD ids, 3 T, coarse z to STRIP_CENTRE_Z_MM."""
    kwargs.setdefault("seeds", SeedConfig(coarse_z_mm=STRIP_CENTRE_Z_MM))
    return HoughConfig(detector="odd", **kwargs).with_field(BFIELD_COLLIDERML_T)


def coarse_z_layers(profile: DetectorProfile) -> list[tuple[int, int]]:
    """(volume, layer) of the layers whose hits carry z only to the strip centre: the
    barrel long strips."""
    return [(s.volume_id, s.layer_id) for s in profile.layers
            if s.subdetector == SubDetector.LONG_STRIP and s.barrel]
