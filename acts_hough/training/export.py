"""ONNX export (dynamic batch), checked against torch, with its model card and test plots."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from acts_hough.extras import require
from acts_hough.hough.classifier import FEATURES_INPUT, IMAGE_INPUT, OUTPUT, QPT_INPUT
from acts_hough.training.card import add_test_results, model_card, window_batch, write_card
from acts_hough.training.config import TrainConfig, normalize
from acts_hough.training.models import describe, input_window, torch_probability
from acts_hough.training.windows import built_from

torch = require("torch", "the ONNX export (acts_hough.training.export)")
nn = torch.nn

INPUT_NAMES = (IMAGE_INPUT, QPT_INPUT)
OUTPUT_NAME = OUTPUT


class _WithSoftmax(nn.Module):
    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, image, qpt, features=None):
        return torch.softmax(self.model(image, qpt, features), dim=1)


def input_names(model: nn.Module) -> tuple:
    return INPUT_NAMES + ((FEATURES_INPUT,) if getattr(model, "n_features", 0) else ())


def export_onnx(model: nn.Module, path, window: int | None = None, opset: int = 17) -> Path:
    """Write ``path`` (.onnx): inputs image (N,1,S,S), qpt (N,1) and, for a model with
    features, features (N,F); output (N,2) softmax."""
    require("onnx", "the ONNX export (acts_hough.training.export)")
    window = window or input_window(model)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    wrapped = _WithSoftmax(model).eval()
    names = input_names(model)
    args = (torch.zeros(2, 1, window, window), torch.zeros(2, 1))
    if len(names) == 3:
        args += (torch.zeros(2, model.n_features),)
    axes = {n: {0: "batch"} for n in names} | {OUTPUT_NAME: {0: "batch"}}
    tmp = path.with_name(path.name + ".tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            wrapped, args, str(tmp), input_names=list(names), output_names=[OUTPUT_NAME],
            dynamic_axes=axes, opset_version=opset, dynamo=False, do_constant_folding=True,
        )
    tmp.replace(path)
    return path


def _onnx_check(model, clf, cfg: TrainConfig, src) -> dict:
    """The exported graph against torch on the first (at most 2048) windows of ``src``."""
    k = min(len(src), 2048)
    img, q = normalize(src.images[:k], src.qpt[:k], cfg)
    feats = np.ascontiguousarray(src.features[:k]) if cfg.features else None
    p_torch = torch_probability(model, img, q, feats)
    p_onnx = clf(window_batch(src, k))
    return {"windows": int(k), "max_abs_diff_vs_torch": float(np.max(np.abs(p_torch - p_onnx)) if k else 0.0)}


def finish_model(model, info, cfg, ws, test, models_dir: Path, workdir: Path, name: str,
                 threshold: float = 0.5, log=print, windows_file=None, test_windows_file=None) -> dict:
    """Export ONNX, check it against torch, evaluate on the test windows, write card and plots."""
    import onnxruntime as ort

    from acts_hough.hough.classifier import OnnxPeakClassifier

    path = export_onnx(model, models_dir / f"peak_cnn_{name}.onnx")
    card = model_card(name, path.name, cfg, ws, info, threshold, layers=describe(model),
                      input_side=input_window(model), windows_file=windows_file,
                      versions={"torch": torch.__version__, "onnxruntime": ort.__version__})
    write_card(path, card)
    clf = OnnxPeakClassifier(path, n_threads=cfg.threads)
    card["onnx_check"] = _onnx_check(model, clf, cfg, test if test is not None else ws)
    if test is not None and len(test):
        card["test_sample"] = {**test.summary(), **built_from(test_windows_file)}
        p = add_test_results(card, clf, test, threshold, workdir / f"roc_confusion_{name}.png", name)
        np.save(workdir / f"test_scores_{name}.npy", p)
    card["file_bytes"] = path.stat().st_size
    write_card(path, card)
    log(json.dumps({k: card.get(k) for k in ("name", "test_auc", "confusion_at_working_point",
                                               "onnx_check", "file_bytes")}, indent=1))
    return card
