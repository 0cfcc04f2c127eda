"""The JSON model card written beside each exported network: what it classifies, its
inputs, how it was trained and how it does on the test windows (no torch here)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from acts_hough.edm import WindowBatch
from acts_hough.training.config import TrainConfig
from acts_hough.training.metrics import confusion, plot_roc_and_confusion, roc_auc
from acts_hough.training.windows import built_from, windows_trained_on

LABEL_TEXT = {"bin": "true: the paper's 50% rule on the peak's points",
              "bin_or_seed": "true: the paper's 50% rule, or a first seed at least {purity:g} from one particle"}


def card_path(model_path) -> Path:
    return Path(model_path).with_suffix(".json")


def write_card(model_path, card: dict) -> Path:
    path = card_path(model_path)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(card, indent=2) + "\n")
    tmp.replace(path)
    return path


def window_batch(ws, k: int | None = None) -> WindowBatch:
    """The classifier's input for the first ``k`` windows of the WindowSet ``ws`` (all: None)."""
    k = len(ws) if k is None else k
    return WindowBatch(ws.images[:k].astype(np.float32), ws.qpt[:k], features=ws.features[:k])


def model_card(name: str, file: str, cfg: TrainConfig, ws, info: dict, threshold: float, *,
               layers: list, input_side: int, versions: dict, windows_file=None) -> dict:
    """The card of a network trained on ``ws`` (``info``: what train returned)."""
    from acts_hough.hough.provenance import engine_signature

    card = {
        "name": name,
        "format": "onnx",
        "file": file,
        "task": "P(true peak) for a Hough peak from its 32x32 window, q/pT"
                + (" and its seed's features" if cfg.features else ""),
        "label": LABEL_TEXT[cfg.label].format(purity=cfg.seed_purity),
        # the engine that made the training windows: a seeder whose peak finder or
        # cleaning differs gets a warning (acts_hough.hough.classifier.check_engine)
        "engine": engine_signature(),
        # the detector and field of the training windows: elsewhere the seeder runs
        # without this network (acts_hough.hough.provenance.trained_elsewhere)
        "trained_on": windows_trained_on(windows_file),
        # the peaks it was trained on and is meant for: "all", or "seeded" (the cascade:
        # the peaks that give a seed after the cot(theta) cleaning); classify="auto" follows it
        "peaks": ws.peak_set,
        "inputs": cfg.normalization(),
        "output": {"name": "probability", "shape": ["N", 2], "content": "softmax (fake, true)"},
        "threshold": threshold,
        "architecture": {"arch": cfg.arch, "layers": layers,
                         "parameters": info["parameters"],
                         "multiply_adds_per_window": info["multiply_adds_per_window"]},
        "training": {k: info[k] for k in ("config", "initialized_from", "best_epoch", "val_auc", "stopped_by",
                                           "train_time_s", "training_windows",
                                           "validation_windows", "history")},
        "training_sample": {**ws.summary(), **built_from(windows_file)},
        "versions": versions,
    }
    if card["trained_on"] is None:
        del card["trained_on"]
    if input_side != 32:
        card["inputs"]["image"].update(shape=["N", 1, input_side, input_side], content=(
            f"layer counts of the central {input_side}x{input_side} bins of the 32x32 window around "
            "the peak (the classifier cuts them out; rows q/pT, columns phi)"))
    return card


def add_test_results(card: dict, clf, test, threshold: float, plot_path: Path, name: str):
    """The card's test AUC, confusion matrix at ``threshold`` and ROC / confusion plot,
    from the classifier's scores of the test windows (returned)."""
    p = clf(window_batch(test))
    card["test_auc"] = roc_auc(test.label, p)
    card["confusion_at_working_point"] = confusion(test.label, p, threshold, test.base_weight)
    plot = plot_roc_and_confusion(test.label, p, plot_path, threshold=threshold,
                                  title=f"{name}: independent ttbar PU200 test windows")
    card["plots"] = [plot.name]
    return p
