"""The seeder's configuration: one dataclass per stage gathered in HoughConfig, and
what the seeder derives from it once (DerivedConfig), in the manner of ACTS's
Seeding2 (a config, a derived config, and a cache the caller owns)."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.layers import DetectorProfile, get_profile, hough_layer_selection
from acts_hough.hough.plane import AccumulatorConfig, PlaneBinning
from acts_hough.hough.plateaux import PeakFinderConfig
from acts_hough.hough.ridges import RidgeMergeConfig
from acts_hough.hough.rzcheck import RzCheckConfig
from acts_hough.hough.seeds import SeedConfig
from acts_hough.hough.slicing import EtaSliceConfig
from acts_hough.hough.windows import WindowConfig


@dataclass(frozen=True)
class HoughConfig:
    detector: str | DetectorProfile = "odd"
    slices: EtaSliceConfig = EtaSliceConfig()
    accumulator: AccumulatorConfig = AccumulatorConfig()
    peaks: PeakFinderConfig = PeakFinderConfig()
    rz: RzCheckConfig = RzCheckConfig()
    ridges: RidgeMergeConfig = RidgeMergeConfig()
    windows: WindowConfig = WindowConfig()
    seeds: SeedConfig = SeedConfig()
    #: Keep the windows of all peaks in the result (for training data).
    keep_windows: bool = False
    #: The CNN filter: model, working point, threads (no model: peak finding only).
    classifier: ClassifierConfig = ClassifierConfig()
    #: Which peaks the classifier sees: "all" (every peak, as in the paper), "seeded"
    #: (only those that gave a seed after cleaning, the cascade: the other peaks
    #: count as rejected) or "auto": what the model was trained on (its card).
    classify: str = "auto"
    n_threads: int = 1

    def __post_init__(self):
        if self.classify not in ("auto", "seeded", "all"):
            raise ValueError(f"classify must be 'auto', 'seeded' or 'all', got {self.classify!r}")
        if self.n_threads < 1:
            raise ValueError("n_threads must be >= 1")
        self.peaks.thresholds(self.slices.n_slices)  # one per slice, or a clear error

    @property
    def profile(self) -> DetectorProfile:
        return get_profile(self.detector)

    def with_field(self, bfield_tesla: float) -> HoughConfig:
        return replace(self, accumulator=replace(self.accumulator, bfield_tesla=bfield_tesla))


@dataclass(frozen=True)
class DerivedConfig:
    """What every event needs of a HoughConfig, computed once: the detector's layer
    table, the plane's binning, the layers the transform uses and the peak
    threshold of each slice."""

    profile: DetectorProfile
    binning: PlaneBinning
    #: per layer of the profile: used by the Hough transform
    layer_used: np.ndarray
    #: peak threshold (layers) per eta slice
    thresholds: np.ndarray

    @classmethod
    def of(cls, config: HoughConfig) -> DerivedConfig:
        profile = config.profile
        return cls(
            profile,
            PlaneBinning.of(config.accumulator),
            hough_layer_selection(profile, config.slices.excluded_pixel_barrel_layers),
            config.peaks.thresholds(config.slices.n_slices, profile.slice_thresholds),
        )
