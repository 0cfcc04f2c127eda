"""acts-hough: Hough-transform + CNN track seeding for ACTS.

The engine works on numpy arrays and never imports acts; ``acts_hough.acts`` is
the thin adapter to the ACTS examples framework.
"""

from acts_hough.detectors import GENERIC, ODD
from acts_hough.edm import Peaks, Seeds, SpacePoints, WindowBatch
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.fill import AccumulatorConfig, fill_layer_count_plane, qpt_bin_edges
from acts_hough.hough.layers import DetectorProfile, get_profile
from acts_hough.hough.plateaux import PeakFinderConfig, find_peaks
from acts_hough.hough.seeder import EventResult, HoughConfig, HoughSeeder
from acts_hough.hough.seeds import SeedConfig, build_seeds, cot_theta_outliers
from acts_hough.hough.slicing import EtaSliceConfig, eta_slice_mask
from acts_hough.hough.windows import WindowConfig, extract_windows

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
