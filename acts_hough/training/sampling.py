"""Which windows train and which validate, and the loss weight of each (numpy only).

The split into training and validation is by event (windows of one event never
straddle it). Fake windows may be subsampled (at build time, recorded in
``WindowSet.base_weight``, and here with ``fake_fraction`` / ``max_windows``) to
bound the CPU cost. Within each class the weights flatten q/pT (the paper's
reweighting); the classes then carry equal shares of the loss (``balanced``, the
paper's unit mean per class) or the proportions the windows stand for
(``natural``, which calibrates P(true) to the real fake:true mixture).
"""

from __future__ import annotations

import numpy as np

from acts_hough.training.config import TrainConfig
from acts_hough.training.data import WindowSet, qpt_flat_weights


def split_events(ws: WindowSet, val_fraction: float, seed: int):
    """Indices of the training and validation windows, split by event."""
    rng = np.random.default_rng(seed)
    events = np.unique(ws.event)
    rng.shuffle(events)
    n_val = max(1, int(round(val_fraction * len(events)))) if len(events) > 1 else 0
    val_events = events[:n_val]
    is_val = np.isin(ws.event, val_events)
    return np.flatnonzero(~is_val), np.flatnonzero(is_val)


def subsample(idx, label, fake_fraction: float, max_windows: int | None, rng):
    """Keep every true window and a fraction of the fakes (then at most ``max_windows``)."""
    lab = label[idx]
    fakes = idx[lab == 0]
    trues = idx[lab == 1]
    if fake_fraction < 1.0:
        fakes = rng.choice(fakes, int(round(fake_fraction * len(fakes))), replace=False)
    if max_windows is not None and len(trues) + len(fakes) > max_windows:
        keep = max_windows / (len(trues) + len(fakes))
        trues = rng.choice(trues, int(round(keep * len(trues))), replace=False)
        fakes = rng.choice(fakes, int(round(keep * len(fakes))), replace=False)
    return np.sort(np.concatenate([trues, fakes]))


def class_totals(ws: WindowSet, idx, balance: str = "natural") -> dict:
    """Loss weight each class carries: the windows it stands for (base weights
    summed, ``natural``) or an equal share (``balanced``)."""
    if balance not in ("natural", "balanced"):
        raise ValueError(f"class_balance must be 'natural' or 'balanced', got {balance!r}")
    if balance == "balanced":
        return {0: 0.5, 1: 0.5}
    return {c: float(ws.base_weight[idx][ws.label[idx] == c].sum()) for c in (0, 1)}


def sample_weights(qpt, label, cfg: TrainConfig, totals: dict | None = None) -> np.ndarray:
    """q/pT flattened within each class; class c then carries ``totals[c]`` (default: its count)."""
    label = np.asarray(label)
    w = qpt_flat_weights(qpt, label, bins=cfg.qpt_bins, qpt_range=(-1.0 / 0.9, 1.0 / 0.9)).astype(np.float64)
    for c in (0, 1):
        m = label == c
        if m.any():
            target = totals[c] if totals else float(m.sum())
            w[m] *= target / w[m].sum()
    return (w / w.mean()).astype(np.float32)
