"""acts-hough: Hough-transform + CNN track seeding for ACTS.

``acts_hough.hough`` is the engine (numpy and numba, no detector, no acts),
``acts_hough.edm`` its input and output, ``acts_hough.detectors`` the detectors it
knows, ``acts_hough.io`` the datasets it reads, ``acts_hough.acts`` the thin adapter
to the ACTS examples framework. Each stage's function lives in its module under
``acts_hough.hough``; this package exports the seeder, its configs and the data model.
"""

from acts_hough.numba_cache import ensure_writable_cache, stamp_kernels_by_the_whole_engine

ensure_writable_cache()  # before any numba kernel is defined: a read-only install imports too
stamp_kernels_by_the_whole_engine()  # an edit anywhere in the engine recompiles the kernels that inline it

from acts_hough.detectors import GENERIC, ODD
from acts_hough.edm import Particles, Peaks, Seeds, SpacePoints, WindowBatch
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.layers import DetectorProfile, get_profile
from acts_hough.hough.plane import AccumulatorConfig
from acts_hough.hough.plateaux import PeakFinderConfig
from acts_hough.hough.ridges import RidgeMergeConfig
from acts_hough.hough.rzcheck import RzCheckConfig
from acts_hough.hough.seeder import EventResult, HoughSeeder
from acts_hough.hough.seeds import SeedConfig
from acts_hough.hough.slicing import EtaSliceConfig
from acts_hough.hough.windows import WindowConfig

__version__ = "0.1.0"

__all__ = [
    "AccumulatorConfig",
    "ClassifierConfig",
    "DetectorProfile",
    "EtaSliceConfig",
    "EventResult",
    "GENERIC",
    "HoughConfig",
    "HoughSeeder",
    "ODD",
    "Particles",
    "PeakFinderConfig",
    "Peaks",
    "RidgeMergeConfig",
    "RzCheckConfig",
    "SeedConfig",
    "Seeds",
    "SpacePoints",
    "WindowBatch",
    "WindowConfig",
    "get_profile",
]
