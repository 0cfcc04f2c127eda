"""The training's settings, the label they define and the input normalization the
model card records (numpy only: no torch)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from acts_hough.hough.features import FEATURE_NAMES, N_FEATURES, SCALES

if TYPE_CHECKING:
    from acts_hough.training.data import WindowSet

LABELS = ("bin", "bin_or_seed")


@dataclass
class TrainConfig:
    arch: str = "nominal"
    epochs: int = 20
    batch_size: int = 256
    lr: float = 1e-3
    weight_decay: float = 0.0
    patience: int = 3
    seed: int = 1
    val_fraction: float = 0.2
    fake_fraction: float = 1.0
    max_windows: int | None = None
    image_scale: float = 0.1
    qpt_scale: float = 0.9
    qpt_bins: int = 32
    #: "balanced": each class carries half the loss (the paper; P = 0.5 is the
    #: neutral point); "natural": the classes keep the proportions the windows
    #: stand for (fakes subsampled at build time are weighted back)
    class_balance: str = "balanced"
    threads: int = 1
    max_minutes: float | None = None
    progress: bool = True
    arch_kwargs: dict | None = None
    #: the peaks' seed features as a third input (acts_hough.hough.features)
    features: bool = True
    #: what "true" means: "bin" (the paper's 50% rule on the peak's points) or
    #: "bin_or_seed" (also a peak whose first seed is at least ``seed_purity`` one
    #: particle's: a track the CKF can follow, though strays fill its bin)
    label: str = "bin"
    seed_purity: float = 0.75

    def __post_init__(self):
        if self.label not in LABELS:
            raise ValueError(f"label must be one of {LABELS}, got {self.label!r}")

    def model_kwargs(self) -> dict:
        return {"n_features": N_FEATURES if self.features else 0, **(self.arch_kwargs or {})}

    def labels(self, ws: WindowSet) -> np.ndarray:
        """The training label of each window (1 = keep)."""
        if self.label == "bin":
            return ws.label.astype(np.int8)
        return ((ws.label == 1) | (ws.purity >= self.seed_purity)).astype(np.int8)

    def normalization(self) -> dict:
        features = {}
        if self.features:
            features = {"features": {
                "name": "features", "shape": ["N", N_FEATURES], "dtype": "float32",
                "content": "the peak's seed features, scaled by the seeder (acts_hough.hough.features)",
                "names": list(FEATURE_NAMES), "scales": [float(x) for x in SCALES]}}
        return features | {
            "image": {"name": "image", "shape": ["N", 1, 32, 32], "dtype": "float32",
                      "content": "layer counts of the 32x32 window around the peak (rows q/pT, columns phi)",
                      "scale": self.image_scale, "offset": 0.0},
            "qpt": {"name": "qpt", "shape": ["N", 1], "dtype": "float32",
                    "content": "q/pT of the peak's bin centre in e/GeV",
                    "scale": self.qpt_scale, "offset": 0.0},
        }


def normalize(images, qpt, cfg: TrainConfig):
    """The network's inputs: images (N, 1, S, S) and q/pT (N, 1), scaled as the card says."""
    img = images.astype(np.float32)[:, None, :, :] * np.float32(cfg.image_scale)
    q = (np.asarray(qpt, np.float32) * np.float32(cfg.qpt_scale))[:, None]
    return np.ascontiguousarray(img), np.ascontiguousarray(q)


def engine_config(detector: str):
    """The engine alone (no classifier: the models under study are passed in)."""
    from acts_hough.hough.classifier import ClassifierConfig
    from acts_hough.hough.config import HoughConfig

    return HoughConfig(detector=detector, classifier=ClassifierConfig(model=None))
