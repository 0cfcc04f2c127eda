"""In-process CNN peak filter: an ONNX model run with onnxruntime on all windows of an event.

The model (``models/*.onnx``, exported by ``acts_hough.training``) takes

- ``image``: (N, 1, S, S) float32, the window's layer counts times ``image.scale``;
- ``qpt``: (N, 1) float32, the peak's q/pT times ``qpt.scale``;

and returns (N, 2) softmax probabilities (fake, true). The normalization and the
working point come from the JSON card beside the model (same name, ``.json``).

Use it through the seeder's config (or pass a classifier object)::

    seeder = HoughSeeder(HoughConfig(classifier=ClassifierConfig(model="nominal")))
    seeder = HoughSeeder(config, classifier=OnnxPeakClassifier(default_model_path()))

The card also says which peaks the model was trained on (``peaks``: "all" or
"seeded", the cascade); the seeder's ``classify="auto"`` follows it.
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .windows import WindowBatch

#: the shipped models (repository ``models/``); ``$ACTS_HOUGH_MODELS`` overrides
MODEL_NAMES = ("nominal", "medium", "small", "fast")
DEFAULT_MODEL = "nominal"


def models_dir() -> Path:
    """The shipped models' folder: ``$ACTS_HOUGH_MODELS``, else ``models/`` beside the
    package (a source checkout or an editable install), else the copy a wheel
    installs under ``<prefix>/share/acts-hough/models``."""
    env = os.environ.get("ACTS_HOUGH_MODELS")
    if env:
        return Path(env)
    beside = Path(__file__).resolve().parent.parent / "models"
    if beside.is_dir():
        return beside
    return Path(sys.prefix) / "share" / "acts-hough" / "models"


def default_model_path(name: str = DEFAULT_MODEL) -> Path:
    """Path of a shipped model (``nominal`` by default)."""
    if name not in MODEL_NAMES:
        raise ValueError(f"unknown shipped model {name!r}; choose from {MODEL_NAMES}")
    path = models_dir() / f"peak_cnn_{name}.onnx"
    if not path.is_file():
        raise FileNotFoundError(
            f"shipped model {name!r} not found at {path} (set ACTS_HOUGH_MODELS to the models folder)"
        )
    return path


def resolve_model(model) -> Path:
    """A model path from a path or a shipped model's name ("default" is the nominal one)."""
    s = str(model)
    if s == "default":
        return default_model_path()
    if s in MODEL_NAMES and not Path(s).exists():
        return default_model_path(s)
    return Path(model)


@dataclass(frozen=True)
class ClassifierConfig:
    """The CNN filter of the seeder's config: no model means peak finding only."""

    #: an .onnx path or a shipped model's name ("default", "nominal", ...)
    model: str | None = None
    #: working point on P(true); None takes the model card's (0.5 if it has none)
    threshold: float | None = None
    #: onnxruntime intra-op threads
    n_threads: int = 1
    #: windows per onnxruntime call: bounds the memory (nominal: +0.35 GB at 1024,
    #: +3.9 GB at 16384) and is no slower (smaller activations stay in cache)
    chunk: int = 1024

    def __post_init__(self):
        if self.threshold is not None and not 0.0 <= self.threshold <= 1.0:
            raise ValueError(f"classifier threshold must lie in [0, 1], got {self.threshold}")
        if self.n_threads < 1:
            raise ValueError("classifier n_threads must be >= 1")

    def build(self):
        """The OnnxPeakClassifier this config describes, or None without a model."""
        if self.model is None:
            return None
        return OnnxPeakClassifier(self.model, self.threshold, self.n_threads, self.chunk)


def read_card(model_path) -> dict:
    card = Path(model_path).with_suffix(".json")
    if not card.is_file():
        return {}
    return json.loads(card.read_text())


class OnnxPeakClassifier:
    """Scores P(true peak) for every window of a WindowBatch; ``threshold`` is the cut.

    Parameters
    ----------
    path : the .onnx model, or "default" / a shipped model's name
    threshold : working point (default: the card's, else 0.5)
    n_threads : onnxruntime intra-op threads
    chunk : windows per onnxruntime call (bounds the memory of huge events)
    """

    def __init__(self, path=None, threshold: float | None = None, n_threads: int = 1,
                 chunk: int = 1024):
        import onnxruntime as ort

        self.path = resolve_model("default" if path is None else path)
        if not self.path.is_file():
            raise FileNotFoundError(f"classifier model not found: {self.path}")
        self.card = read_card(self.path)
        inputs = self.card.get("inputs", {})
        self.image_scale = float(inputs.get("image", {}).get("scale", 1.0))
        self.image_offset = float(inputs.get("image", {}).get("offset", 0.0))
        self.qpt_scale = float(inputs.get("qpt", {}).get("scale", 1.0))
        self.qpt_offset = float(inputs.get("qpt", {}).get("offset", 0.0))
        self.threshold = float(threshold if threshold is not None else self.card.get("threshold", 0.5))
        #: the peaks the model was trained on: "all" or "seeded" (cards before the
        #: cascade have no such entry: all peaks)
        self.peaks = str(self.card.get("peaks", "all"))
        self.n_threads = int(n_threads)
        self.chunk = int(chunk)
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = self.n_threads
        opts.inter_op_num_threads = 1
        opts.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        self.session = ort.InferenceSession(str(self.path), opts, providers=["CPUExecutionProvider"])
        self._inputs = {i.name: i.shape for i in self.session.get_inputs()}
        self._output = self.session.get_outputs()[0].name
        for name in ("image", "qpt"):
            if name not in self._inputs:
                raise ValueError(
                    f"{self.path.name}: the model's inputs are {self._describe()}, expected "
                    "'image' (N, 1, S, S) and 'qpt' (N, 1)"
                )
        shape = self._inputs["image"]
        if len(shape) != 4 or shape[1] != 1:
            raise ValueError(
                f"{self.path.name}: input 'image' has shape {shape}, expected (N, 1, S, S)"
            )
        self.window = shape[2] if isinstance(shape[2], int) else None

    def _describe(self) -> str:
        return ", ".join(f"{k!r} {tuple(v)}" for k, v in self._inputs.items())

    def check(self, windows: WindowBatch) -> None:
        shape = self._inputs["image"]
        found = tuple(windows.images.shape[1:])
        expected = tuple(d if isinstance(d, int) else None for d in shape[2:])
        if len(found) != 2 or any(e is not None and e != f for e, f in zip(expected, found, strict=False)):
            raise ValueError(
                f"{self.path.name}: the model expects windows of shape (N, 1, {expected[0]}, "
                f"{expected[1]}) but found windows of shape (N, 1, {found[0] if found else '?'}, "
                f"{found[1] if len(found) > 1 else '?'}); the seeder's WindowConfig.size must match "
                "the model's"
            )

    def normalize(self, images: np.ndarray, qpt: np.ndarray):
        img = images.astype(np.float32, copy=False)[:, None, :, :]
        img = img * np.float32(self.image_scale) + np.float32(self.image_offset)
        q = (np.asarray(qpt, np.float32) * np.float32(self.qpt_scale) + np.float32(self.qpt_offset))
        return np.ascontiguousarray(img, np.float32), np.ascontiguousarray(q[:, None], np.float32)

    def __call__(self, windows: WindowBatch) -> np.ndarray:
        n = len(windows)
        if n == 0:
            return np.zeros(0, np.float32)
        self.check(windows)
        out = np.empty(n, np.float32)
        for a in range(0, n, self.chunk):
            img, q = self.normalize(windows.images[a : a + self.chunk], windows.qpt[a : a + self.chunk])
            prob = self.session.run([self._output], {"image": img, "qpt": q})[0]
            out[a : a + len(q)] = prob[:, 1]
        return out

    def __repr__(self) -> str:
        return (f"OnnxPeakClassifier({self.path.name!r}, threshold={self.threshold}, "
                f"n_threads={self.n_threads}, peaks={self.peaks!r})")
