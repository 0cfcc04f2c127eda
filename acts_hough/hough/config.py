"""The seeder's configuration: one dataclass per stage gathered in HoughConfig, and
what the seeder derives from it once (DerivedConfig), in the manner of ACTS's
Seeding2 (a config, a derived config, and a cache the caller owns)."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, is_dataclass, replace

import numpy as np

from acts_hough.hough.classifier import MAX_THREADS, ClassifierConfig, check_count
from acts_hough.hough.layers import DetectorProfile, get_profile, hough_layer_selection
from acts_hough.hough.overlaps import OverlapMergeConfig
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
    #: One peak per track across the overlapping slices (after every slice's stages).
    overlaps: OverlapMergeConfig = OverlapMergeConfig()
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
    #: Events with more space points are refused (a ValueError naming the count). The
    #: engine's memory and time grow faster than the points once the plane saturates:
    #: 5 x 10^5 hits (pile-up ~1000) take ~40 s and ~1 GB on one core (NOTES.md).
    max_event_points: int = 1_000_000

    def __post_init__(self):
        if self.classify not in ("auto", "seeded", "all"):
            raise ValueError(f"classify must be 'auto', 'seeded' or 'all', got {self.classify!r}")
        check_count(self.n_threads, "n_threads", MAX_THREADS)
        check_option_values(self)
        self.peaks.thresholds(self.slices.n_slices)  # one per slice, or a clear error

    @property
    def profile(self) -> DetectorProfile:
        return get_profile(self.detector)

    def with_field(self, bfield_tesla: float) -> HoughConfig:
        return replace(self, accumulator=replace(self.accumulator, bfield_tesla=bfield_tesla))


@dataclass(frozen=True)
class Bound:
    """The range of one option: ``low`` <= value (``low_open``: <) and value <= ``high``."""

    low: float | None = None
    high: float | None = None
    low_open: bool = False

    def problem(self, value) -> str | None:
        below = self.low is not None and (value <= self.low if self.low_open else value < self.low)
        if below or (self.high is not None and value > self.high):
            lo = "" if self.low is None else f"{'>' if self.low_open else '>='} {self.low:g}"
            hi = "" if self.high is None else f"<= {self.high:g}"
            return f"must be {' and '.join(t for t in (lo, hi) if t)}, got {value!r}"
        return None


#: The ranges of the options that their own stage's checks leave open, by
#: ``section.field`` (the ``--set`` name). Each stage's dataclass checks its own
#: relations (qpt_fine_max < qpt_max, ...); these are the bounds beyond which a value
#: means nothing (a negative tolerance) or makes a plane, a window or a thread pool
#: that no machine holds. Every float of every section must also be finite
#: (check_option_values): NaN passes any comparison and so every check written as
#: ``if value < 0``.
OPTION_BOUNDS = {
    "slices.excluded_pixel_barrel_layers": Bound(0),
    "accumulator.n_phi": Bound(high=1 << 16),
    "accumulator.n_qpt": Bound(high=1 << 12),
    "rz.min_layers": Bound(3, 255),  # fewer than 3 points always lie on a line
    "rz.z0_margin_mm": Bound(0),
    "rz.eta_margin": Bound(0),
    "ridges.phi_bins": Bound(0, high=1024),  # a window less than half the plane: it wraps once
    "overlaps.phi_bins": Bound(0, high=1024),
    "seeds.theta_tolerance": Bound(0),
    "seeds.scattering_tolerance": Bound(0),
    "seeds.coarse_z_mm": Bound(0),
    "seeds.coarse_r_mm": Bound(0),
    "seeds.position_uncertainty_mm": Bound(0, low_open=True),
    "windows.size": Bound(high=256),
    # a span of 2 x phi_extension + 1 bins: beyond the plane's width it fills whole rows
    "accumulator.phi_extension": Bound(0, high=4096),
    "max_event_points": Bound(1),
}


def check_option_values(config) -> None:
    """ValueError naming the first option (``section.field``) that is not a finite
    number where a number is expected, or lies outside its OPTION_BOUNDS."""
    for name, value in _leaf_options(config):
        for v in value if isinstance(value, tuple) else (value,):
            if isinstance(v, (float, np.floating)) and not math.isfinite(v):
                raise ValueError(f"{name} must be a finite number, got {v!r}")
        bound = OPTION_BOUNDS.get(name)
        if bound is not None and value is not None and (problem := bound.problem(value)) is not None:
            raise ValueError(f"{name} {problem}")


def _leaf_options(config, prefix=""):
    """(section.field, value) of every field of a config's dataclasses, nested."""
    for f in fields(config):
        value = getattr(config, f.name)
        if is_dataclass(value) and not isinstance(value, type):
            yield from _leaf_options(value, f"{prefix}{f.name}.")
        else:
            yield f"{prefix}{f.name}", value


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
