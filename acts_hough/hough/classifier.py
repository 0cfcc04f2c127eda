"""In-process CNN peak filter: an ONNX model run with onnxruntime on all windows of an event.

The model (``models/*.onnx``, exported by ``acts_hough.training``) takes

- ``image``: (N, 1, S, S) float32, the window's layer counts times ``image.scale``;
- ``qpt``: (N, 1) float32, the peak's q/pT times ``qpt.scale``;
- ``features`` (models that have it): (N, F) float32, the peak's seed features
  (acts_hough.hough.features, scaled by the seeder; the card lists their names);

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

from acts_hough.edm import WindowBatch
from acts_hough.hough.selection import SecondChanceConfig

#: the shipped models (repository ``models/``); ``$ACTS_HOUGH_MODELS`` overrides
MODEL_NAMES = ("nominal", "medium", "small", "fast")
#: the seeder's network unless told otherwise: the one cheap enough for every event
DEFAULT_MODEL = "fast"
#: the names that switch the classifier off (``--model none``)
NO_MODEL = ("none", "off")
#: the ONNX graph's inputs (the window, its q/pT and, where the model takes them, the
#: peak features) and output: what the trainer exports and the classifier feeds
IMAGE_INPUT, QPT_INPUT, FEATURES_INPUT, OUTPUT = "image", "qpt", "features", "probability"
#: the most threads a thread option takes: beyond a few hundred a pool only costs
#: memory and start-up time (100000 onnxruntime threads took 16 GB), whatever the cores
MAX_THREADS = 256
#: the side of the test windows of a model whose input does not fix it (the seeder's default)
DEFAULT_WINDOW = 32


class ModelNotFound(FileNotFoundError, ValueError):
    """A model option that names no file: an OSError for the callers that open files,
    a ValueError (a bad option) for the commands."""


def models_dir() -> Path:
    """The shipped models' folder: ``$ACTS_HOUGH_MODELS``, else ``models/`` beside the
    package (a source checkout or an editable install), else the copy a wheel
    installs under ``<prefix>/share/acts-hough/models``."""
    env = os.environ.get("ACTS_HOUGH_MODELS")
    if env:
        return Path(env)
    beside = Path(__file__).resolve().parents[2] / "models"
    if beside.is_dir():
        return beside
    return Path(sys.prefix) / "share" / "acts-hough" / "models"


def default_model_path(name: str = DEFAULT_MODEL) -> Path:
    """Path of a shipped model (the default one, ``DEFAULT_MODEL``, unless named)."""
    if name not in MODEL_NAMES:
        raise ValueError(f"unknown shipped model {name!r}; choose from {MODEL_NAMES}")
    path = models_dir() / f"peak_cnn_{name}.onnx"
    if not path.is_file():
        raise ModelNotFound(
            f"shipped model {name!r} not found at {path} (set ACTS_HOUGH_MODELS to the models folder)"
        )
    return path


def is_no_model(model) -> bool:
    """Whether a model option means no network: None, or "none" / "off" (any case)."""
    return model is None or (isinstance(model, str) and model.strip().lower() in NO_MODEL)


def resolve_model(model) -> Path | None:
    """The one reading of a model option, for every command and config: the file it
    names, or None for no network.

    None, "none", "off": no network (None); "default": the shipped DEFAULT_MODEL; a
    shipped model's name (unless a file of that name is here); else the path of an
    .onnx file, which must exist (ModelNotFound)."""
    if is_no_model(model):
        return None
    s = str(model).strip()
    if s == "default":
        return default_model_path()
    if s in MODEL_NAMES and not Path(s).exists():
        return default_model_path(s)
    path = Path(model)
    if not path.is_file():
        raise ModelNotFound(f"no such file: {path} (classifier model not found; a shipped model is one of "
                            f"default, {', '.join(MODEL_NAMES)}, or give the path of an .onnx file)")
    return path


@dataclass(frozen=True)
class ClassifierConfig:
    """The CNN filter of the seeder's config: the shipped default network unless
    ``model`` is None (or "none"), which means peak finding only."""

    #: an .onnx path or a shipped model's name ("default", "nominal", ...); None or
    #: "none": no classifier
    model: str | None = "default"
    #: working point on P(true); None takes the model card's (0.5 if it has none)
    threshold: float | None = None
    #: onnxruntime intra-op threads
    n_threads: int = 1
    #: windows per onnxruntime call: bounds the memory (nominal: +0.35 GB at 1024,
    #: +3.9 GB at 16384) and is no slower (smaller activations stay in cache)
    chunk: int = 1024
    #: peaks below the working point whose points no kept seed claims are kept
    #: (acts_hough.hough.selection)
    second_chance: SecondChanceConfig = SecondChanceConfig()
    #: run the network even on a detector or field other than its card's (the seeder
    #: otherwise runs without it, with a warning)
    force: bool = False

    def __post_init__(self):
        if is_no_model(self.model):
            object.__setattr__(self, "model", None)
        if self.model is not None and not isinstance(self.model, (str, os.PathLike)):
            raise ValueError(f"classifier model must be a path, a shipped name or None, got {self.model!r}")
        if self.threshold is not None:
            check_threshold(self.threshold, "classifier threshold")
        check_count(self.n_threads, "classifier n_threads", MAX_THREADS)
        check_count(self.chunk, "classifier chunk")

    def build(self):
        """The OnnxPeakClassifier this config describes, or None without a model."""
        if self.model is None:
            return None
        return OnnxPeakClassifier(self.model, self.threshold, self.n_threads, self.chunk)


def check_threshold(value, what: str) -> float:
    """A working point on P(true): a number in [0, 1], else a ValueError naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{what} must be a number in [0, 1], got {value!r}")
    if not 0.0 <= float(value) <= 1.0:  # also rejects NaN
        raise ValueError(f"{what} must lie in [0, 1], got {value}")
    return float(value)


def check_count(value, what: str, maximum: int | None = None) -> int:
    """A count >= 1 (threads, windows per call) and <= ``maximum``, else a ValueError
    naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
        raise ValueError(f"{what} must be an integer >= 1, got {value!r}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{what} must be at most {maximum}, got {value}")
    return int(value)


def read_card(model_path) -> dict:
    """The JSON card beside a model ({} when there is none); ValueError naming the
    card when it is not a JSON object or an entry the seeder reads has the wrong form."""
    card = Path(model_path).with_suffix(".json")
    if not card.is_file():
        return {}
    try:
        data = json.loads(card.read_text())
    except (ValueError, UnicodeDecodeError) as e:
        raise ValueError(f"model card {card} is not valid JSON ({e})") from None
    except OSError as e:
        raise ValueError(f"model card {card} cannot be read ({e.strerror or e})") from None
    if not isinstance(data, dict):
        raise ValueError(f"model card {card} must hold a JSON object, got {type(data).__name__}")
    check_card(data, card)
    return data


def check_card(card: dict, card_file) -> None:
    """ValueError naming the card and the entry when an entry the seeder reads has the
    wrong form: each read would otherwise fail later, in every event or shard, with an
    AttributeError ("engine": "v2", "inputs": {"features": []}, ...)."""
    def wrong(key, expected, value):
        return ValueError(f"model card {card_file}: {key} must be {expected}, got {value!r}")

    def section(node, key):
        value = node.get(key.rsplit(".", 1)[-1], {})
        if not isinstance(value, dict):
            raise wrong(key, "a JSON object", value)
        return value

    if "peaks" in card and card["peaks"] not in ("all", "seeded"):
        raise wrong("peaks", "'all' or 'seeded'", card["peaks"])
    engine = section(card, "engine")
    for name in engine:
        section(engine, f"engine.{name}")
    inputs = section(card, "inputs")
    for name in (IMAGE_INPUT, QPT_INPUT):
        section(inputs, f"inputs.{name}")
    names = section(inputs, "inputs.features").get("names", [])
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise wrong("inputs.features.names", "a list of feature names", names)


def _card_number(card: dict, path: Path, *keys, default: float = 0.0) -> float:
    node = card
    for k in keys[:-1]:
        node = node.get(k, {})
        if not isinstance(node, dict):
            raise ValueError(f"model card {path.with_suffix('.json')}: {'.'.join(keys[:-1])} must be an object")
    value = node.get(keys[-1], default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
        raise ValueError(f"model card {path.with_suffix('.json')}: {'.'.join(keys)} must be a finite "
                         f"number, got {value!r}")
    return float(value)


def check_probabilities(prob, n: int, name: str) -> np.ndarray:
    """P(true) of ``n`` windows from a model output, which must be (n, 2) softmax
    probabilities: a broadcast, a missing column, NaN or logits are errors, never
    scores."""
    prob = np.asarray(prob)
    if prob.shape != (n, 2):
        raise ValueError(f"{name}: the model returned an output of shape {prob.shape} for {n} windows, "
                         f"expected ({n}, 2) probabilities (fake, true)")
    if not np.all(np.isfinite(prob)):
        bad = int(np.count_nonzero(~np.isfinite(prob).all(axis=1)))
        raise ValueError(f"{name}: the model returned NaN or infinite outputs for {bad} of {n} windows")
    tol = 1e-4
    if prob.min() < -tol or prob.max() > 1 + tol:
        raise ValueError(f"{name}: the model's outputs span [{prob.min():.3g}, {prob.max():.3g}], not "
                         "probabilities in [0, 1] (logits? the model must end with a softmax)")
    return np.clip(prob[:, 1], 0.0, 1.0).astype(np.float32)


class OnnxPeakClassifier:
    """Scores P(true peak) for every window of a WindowBatch; ``threshold`` is the cut.

    Parameters
    ----------
    path : the .onnx model, or "default" / a shipped model's name (resolve_model; an
        OnnxPeakClassifier always has a network: no model is no classifier object)
    threshold : working point (default: the card's, else 0.5)
    n_threads : onnxruntime intra-op threads
    chunk : windows per onnxruntime call (bounds the memory of huge events)
    """

    def __init__(self, path, threshold: float | None = None, n_threads: int = 1,
                 chunk: int = 1024):
        import onnxruntime as ort

        self.path = resolve_model(path)
        if self.path is None:
            raise ValueError(f"OnnxPeakClassifier({path!r}): no network named; without one, "
                             "the seeder runs no classifier (ClassifierConfig(model=None))")
        self.card = read_card(self.path)
        card_file = self.path.with_suffix(".json")
        self.image_scale = _card_number(self.card, self.path, "inputs", "image", "scale", default=1.0)
        self.image_offset = _card_number(self.card, self.path, "inputs", "image", "offset")
        self.qpt_scale = _card_number(self.card, self.path, "inputs", "qpt", "scale", default=1.0)
        self.qpt_offset = _card_number(self.card, self.path, "inputs", "qpt", "offset")
        if threshold is None:
            self.threshold = check_threshold(self.card.get("threshold", 0.5), f"the threshold of {card_file}")
        else:
            self.threshold = check_threshold(threshold, "classifier threshold")
        #: the peaks the model was trained on: "all" or "seeded" (cards before the
        #: cascade have no such entry: all peaks)
        self.peaks = str(self.card.get("peaks", "all"))
        self.n_threads = check_count(n_threads, "classifier n_threads", MAX_THREADS)
        self.chunk = check_count(chunk, "classifier chunk")
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = self.n_threads
        opts.inter_op_num_threads = 1
        opts.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        try:
            self.session = ort.InferenceSession(str(self.path), opts, providers=["CPUExecutionProvider"])
        except Exception as e:  # onnxruntime raises its own types for corrupt or truncated files
            first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            raise ValueError(f"{self.path}: not a loadable ONNX model ({first})") from None
        self._inputs = {i.name: i.shape for i in self.session.get_inputs()}
        self._output = self.session.get_outputs()[0].name
        self._check_inputs({i.name: i.type for i in self.session.get_inputs()})
        shape = self._inputs[IMAGE_INPUT]
        self.window = shape[2] if isinstance(shape[2], int) else None
        #: whether the model takes the peaks' seed features (a third input)
        self.uses_features = FEATURES_INPUT in self._inputs
        if self.uses_features:
            self._check_feature_names(card_file)
        self._check_on_test_windows()

    #: rank of each input the seeder feeds: (N, 1, S, S), (N, 1), (N, F)
    _INPUT_RANKS = {IMAGE_INPUT: 4, QPT_INPUT: 2, FEATURES_INPUT: 2}

    def _check_inputs(self, types: dict) -> None:
        """The model's inputs must be those the seeder feeds, float32, of their rank:
        else every event would fail on the first window, after start-up."""
        expected = "'image' (N, 1, S, S) and 'qpt' (N, 1), float32 (and 'features' (N, F))"
        names = set(self._inputs)
        if not {IMAGE_INPUT, QPT_INPUT} <= names or not names <= set(self._INPUT_RANKS):
            raise ValueError(f"{self.path}: the model's inputs are {self._describe()}, expected {expected}")
        for name, shape in self._inputs.items():
            if types[name] != "tensor(float)":
                raise ValueError(f"{self.path}: input {name!r} is {types[name]}, expected {expected}")
            rank = self._INPUT_RANKS[name]
            channels = shape[1] if len(shape) == rank and name != FEATURES_INPUT else 1  # one, or named
            if len(shape) != rank or (isinstance(channels, int) and channels != 1):
                raise ValueError(f"{self.path}: input {name!r} has shape {tuple(shape)}, expected {expected}")

    def _check_on_test_windows(self) -> None:
        """Run the model once on two empty windows, as the first event would: a model
        that cannot run on what the seeder feeds, or answers with anything but two
        probabilities per window, fails here, at start-up, not in every event."""
        from acts_hough.hough.features import FEATURE_NAMES

        side = self.window or DEFAULT_WINDOW
        features = np.zeros((2, len(FEATURE_NAMES)), np.float32) if self.uses_features else None
        test = WindowBatch(np.zeros((2, side, side), np.float32), np.zeros(2, np.float32), features=features)
        try:
            self(test)
        except ValueError as e:  # check_probabilities's, which names the file's stem
            reason = str(e).removeprefix(f"{self.path.name}: ")
            raise ValueError(f"{self.path}: on a test batch of 2 windows, {reason}") from None
        except Exception as e:  # onnxruntime's own error types
            first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            raise ValueError(f"{self.path}: the model fails on a test batch of 2 windows ({first})") from None

    def _check_feature_names(self, card_file):
        from acts_hough.hough.features import FEATURE_NAMES

        names = self.card.get("inputs", {}).get("features", {}).get("names")
        if names is None:
            raise ValueError(f"{self.path.name} takes peak features but its card {card_file} does not "
                             "name them (inputs.features.names)")
        if list(names) != list(FEATURE_NAMES):
            raise ValueError(f"{self.path.name} was trained on the peak features {list(names)}, but this "
                             f"seeder computes {list(FEATURE_NAMES)}: retrain the model")
        width = self._inputs[FEATURES_INPUT][-1]
        if isinstance(width, int) and width != len(FEATURE_NAMES):
            raise ValueError(f"{self.path.name}: input 'features' has {width} columns, the card names "
                             f"{len(FEATURE_NAMES)}")

    def _describe(self) -> str:
        return ", ".join(f"{k!r} {tuple(v)}" for k, v in self._inputs.items())

    def check(self, windows: WindowBatch) -> None:
        """The seeder's windows must be the model's, or larger: a model on a central crop
        (``self.window`` smaller than the windows, the same centre) gets that crop."""
        shape = self._inputs[IMAGE_INPUT]
        found = tuple(windows.images.shape[1:])
        expected = tuple(d if isinstance(d, int) else None for d in shape[2:])
        ok = len(found) == 2 and found[0] == found[1]
        for e, f in zip(expected, found, strict=False):
            ok = ok and (e is None or (e <= f and (f - e) % 2 == 0))
        if not ok:
            raise ValueError(
                f"{self.path.name}: the model expects windows of shape (N, 1, {expected[0]}, "
                f"{expected[1]}) but found windows of shape (N, 1, {found[0] if found else '?'}, "
                f"{found[1] if len(found) > 1 else '?'}); the seeder's WindowConfig.size must match "
                "the model's (or exceed it by an even number: the model then sees the central crop)"
            )

    def _crop(self, images: np.ndarray) -> np.ndarray:
        side = images.shape[-1]
        if self.window is None or self.window == side:
            return images
        lo = (side - self.window) // 2  # the peak sits at side // 2, and at window // 2 of the crop
        return images[:, lo : lo + self.window, lo : lo + self.window]

    def normalize(self, images: np.ndarray, qpt: np.ndarray):
        img = images[:, None].astype(np.float32, order="C")  # one copy, scaled in place
        img *= np.float32(self.image_scale)
        img += np.float32(self.image_offset)
        q = (np.asarray(qpt, np.float32) * np.float32(self.qpt_scale) + np.float32(self.qpt_offset))
        return img, np.ascontiguousarray(q[:, None], np.float32)

    def __call__(self, windows: WindowBatch) -> np.ndarray:
        n = len(windows)
        if n == 0:
            return np.zeros(0, np.float32)
        self.check(windows)
        if self.uses_features and windows.features is None:
            raise ValueError(f"{self.path.name} needs the peaks' seed features (WindowBatch.features)")
        out = np.empty(n, np.float32)
        for a in range(0, n, self.chunk):
            img, q = self.normalize(self._crop(windows.images[a : a + self.chunk]),
                                    windows.qpt[a : a + self.chunk])
            feeds = {IMAGE_INPUT: img, QPT_INPUT: q}
            if self.uses_features:
                feeds[FEATURES_INPUT] = np.ascontiguousarray(windows.features[a : a + self.chunk], np.float32)
            prob = self.session.run([self._output], feeds)[0]
            out[a : a + len(q)] = check_probabilities(prob, len(q), self.path.name)
        return out

    def __repr__(self) -> str:
        return (f"OnnxPeakClassifier({self.path.name!r}, threshold={self.threshold}, "
                f"n_threads={self.n_threads}, peaks={self.peaks!r})")
