"""ONNX export (dynamic batch) and the JSON model card written beside each model."""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import torch
from torch import nn

INPUT_NAMES = ("image", "qpt")
OUTPUT_NAME = "probability"


class _WithSoftmax(nn.Module):
    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, image, qpt, features=None):
        return torch.softmax(self.model(image, qpt, features), dim=1)


def input_names(model: nn.Module) -> tuple:
    return INPUT_NAMES + (("features",) if getattr(model, "n_features", 0) else ())


def export_onnx(model: nn.Module, path, window: int | None = None, opset: int = 17) -> Path:
    """Write ``path`` (.onnx): inputs image (N,1,S,S), qpt (N,1) and, for a model with
    features, features (N,F); output (N,2) softmax."""
    from acts_hough.training.models import input_window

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


def torch_probability(model: nn.Module, image: np.ndarray, qpt: np.ndarray, features=None,
                      batch: int = 4096):
    """P(true) from the torch model on normalized inputs (N,1,S,S), (N,1) and (N,F)."""
    model.eval()
    out = []
    with torch.no_grad():
        for a in range(0, len(qpt), batch):
            f = None if features is None else torch.from_numpy(features[a : a + batch])
            logits = model(torch.from_numpy(image[a : a + batch]), torch.from_numpy(qpt[a : a + batch]), f)
            out.append(torch.softmax(logits, dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0, np.float32)


def card_path(model_path) -> Path:
    return Path(model_path).with_suffix(".json")


def write_card(model_path, card: dict) -> Path:
    path = card_path(model_path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(card, indent=2) + "\n")
    tmp.replace(path)
    return path
