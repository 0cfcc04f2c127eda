"""acts-hough: Hough-transform + CNN track seeding for ACTS.

The engine works on numpy arrays and never imports acts; ``acts_hough.acts`` is
the thin adapter to the ACTS examples framework.
"""

from .accumulator import AccumulatorConfig, fill_layer_count_plane, qpt_bin_edges
from .classifier import ClassifierConfig
from .detector import GENERIC, ODD, DetectorProfile, get_profile
from .peaks import PeakFinderConfig, find_peaks
from .pipeline import EventResult, HoughConfig, HoughSeeder, Peaks
from .seeds import SeedConfig, Seeds, build_seeds, cot_theta_outliers
from .slicing import EtaSliceConfig, eta_slice_mask
from .spacepoints import SpacePoints
from .windows import WindowBatch, WindowConfig, extract_windows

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
    "PeakFinderConfig",
    "Peaks",
    "SeedConfig",
    "Seeds",
    "SpacePoints",
    "WindowBatch",
    "WindowConfig",
    "build_seeds",
    "cot_theta_outliers",
    "eta_slice_mask",
    "extract_windows",
    "fill_layer_count_plane",
    "find_peaks",
    "get_profile",
    "qpt_bin_edges",
]
