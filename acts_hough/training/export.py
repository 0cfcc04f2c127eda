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

    def forward(self, image, qpt):
        return torch.softmax(self.model(image, qpt), dim=1)


def export_onnx(model: nn.Module, path, window: int = 32, opset: int = 17) -> Path:
    """Write ``path`` (.onnx): inputs image (N,1,S,S) and qpt (N,1), output (N,2) softmax."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    wrapped = _WithSoftmax(model).eval()
    args = (torch.zeros(2, 1, window, window), torch.zeros(2, 1))
    axes = {INPUT_NAMES[0]: {0: "batch"}, INPUT_NAMES[1]: {0: "batch"}, OUTPUT_NAME: {0: "batch"}}
    tmp = path.with_name(path.name + ".tmp")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(
            wrapped, args, str(tmp), input_names=list(INPUT_NAMES), output_names=[OUTPUT_NAME],
            dynamic_axes=axes, opset_version=opset, dynamo=False, do_constant_folding=True,
        )
    tmp.replace(path)
    return path


def torch_probability(model: nn.Module, image: np.ndarray, qpt: np.ndarray, batch: int = 4096):
    """P(true) from the torch model on normalized inputs (N,1,S,S) and (N,1)."""
    model.eval()
    out = []
    with torch.no_grad():
        for a in range(0, len(qpt), batch):
            logits = model(torch.from_numpy(image[a : a + batch]), torch.from_numpy(qpt[a : a + batch]))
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
