"""Training loop: seeded, reproducible, early stopping on validation AUC, checkpoints.

The split into training and validation is by event (windows of one event never
straddle it). Fake windows may be subsampled (at build time, recorded in
``WindowSet.base_weight``, and here with ``fake_fraction`` / ``max_windows``) to
bound the CPU cost. Within each class the weights flatten q/pT (the paper's
reweighting); the classes then carry equal shares of the loss (``balanced``, the
paper's unit mean per class) or the proportions the windows stand for
(``natural``, which calibrates P(true) to the real fake:true mixture).
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path

import numpy as np
import torch
from torch import nn

from acts_hough.hough.features import FEATURE_NAMES, N_FEATURES, SCALES
from acts_hough.training.data import WindowSet, qpt_flat_weights
from acts_hough.training.metrics import roc_auc
from acts_hough.training.models import build_model, multiply_adds, n_parameters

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
    img = images.astype(np.float32)[:, None, :, :] * np.float32(cfg.image_scale)
    q = (np.asarray(qpt, np.float32) * np.float32(cfg.qpt_scale))[:, None]
    return np.ascontiguousarray(img), np.ascontiguousarray(q)


def seed_everything(seed: int, threads: int) -> None:
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(max(1, threads))
    torch.use_deterministic_algorithms(True, warn_only=True)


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


@torch.no_grad()
def predict(model, img, q, features=None, batch: int = 2048) -> np.ndarray:
    model.eval()
    out = []
    for a in range(0, len(q), batch):
        f = None if features is None else torch.from_numpy(features[a : a + batch])
        logits = model(torch.from_numpy(img[a : a + batch]), torch.from_numpy(q[a : a + batch]), f)
        out.append(torch.softmax(logits, dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0, np.float32)


def load_checkpoint(path) -> dict:
    """A checkpoint of this module's training, loaded as weights only: tensors and
    plain containers, never code (a crafted pickle is refused, not run)."""
    import pickle

    try:
        state = torch.load(path, weights_only=True, map_location="cpu")
    except (pickle.UnpicklingError, RuntimeError, EOFError, OSError, ValueError) as e:
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise ValueError(f"{path}: not a loadable training checkpoint ({first}); only weights, "
                         "tensors and plain values are loaded") from None
    if not isinstance(state, dict) or "model" not in state:
        raise ValueError(f"{path}: not a training checkpoint (no 'model' entry)")
    return state


def train(ws: WindowSet, cfg: TrainConfig, out_dir, resume: bool = False, log=print, init=None):
    """Train ``cfg.arch`` on ``ws``; returns (model, info dict). Checkpoints in ``out_dir``."""
    from tqdm import tqdm

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    seed_everything(cfg.seed, cfg.threads)
    rng = np.random.default_rng(cfg.seed)
    ws = replace(ws, label=cfg.labels(ws))
    tr_idx, va_idx = split_events(ws, cfg.val_fraction, cfg.seed)
    totals = class_totals(ws, tr_idx, cfg.class_balance)
    tr_idx = subsample(tr_idx, ws.label, cfg.fake_fraction, cfg.max_windows, rng)
    va_idx = subsample(va_idx, ws.label, 1.0,
                       None if cfg.max_windows is None else max(cfg.max_windows // 4, 1), rng)
    tr_img, tr_q = normalize(ws.images[tr_idx], ws.qpt[tr_idx], cfg)
    tr_y = ws.label[tr_idx].astype(np.int64)
    tr_w = sample_weights(ws.qpt[tr_idx], ws.label[tr_idx], cfg, totals)
    va_img, va_q = normalize(ws.images[va_idx], ws.qpt[va_idx], cfg)
    va_y = ws.label[va_idx].astype(np.int64)
    tr_f = np.ascontiguousarray(ws.features[tr_idx]) if cfg.features else None
    va_f = np.ascontiguousarray(ws.features[va_idx]) if cfg.features else None

    model = build_model(cfg.arch, **cfg.model_kwargs())
    if init is not None:  # warm start from an earlier run's checkpoint
        model.load_state_dict(load_checkpoint(init)["model"])
        log(f"initialized from {init}")
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    loss_fn = nn.CrossEntropyLoss(reduction="none")
    history, best_auc, best_epoch, start = [], -1.0, -1, 0
    ckpt_last, ckpt_best = out_dir / "last.pt", out_dir / "best.pt"
    if resume and ckpt_last.is_file():
        state = load_checkpoint(ckpt_last)
        model.load_state_dict(state["model"])
        opt.load_state_dict(state["optimizer"])
        torch.set_rng_state(state["torch_rng"])
        history, best_auc, best_epoch = state["history"], state["best_auc"], state["best_epoch"]
        start = state["epoch"] + 1
        log(f"resumed from {ckpt_last} at epoch {start}")

    X, Q = torch.from_numpy(tr_img), torch.from_numpy(tr_q)
    Y, W = torch.from_numpy(tr_y), torch.from_numpy(tr_w)
    F = None if tr_f is None else torch.from_numpy(tr_f)
    gen = torch.Generator().manual_seed(cfg.seed)
    t_start = time.perf_counter()
    stopped = "epochs"
    for epoch in range(start, cfg.epochs):
        gen.manual_seed(cfg.seed * 1000 + epoch)
        perm = torch.randperm(len(Y), generator=gen)
        model.train()
        total, seen = 0.0, 0
        bar = tqdm(range(0, len(Y), cfg.batch_size), desc=f"{cfg.arch} epoch {epoch}",
                   unit="batch", disable=not cfg.progress, leave=False)
        out_of_time = False
        for a in bar:
            b = perm[a : a + cfg.batch_size]
            opt.zero_grad(set_to_none=True)
            loss = (loss_fn(model(X[b], Q[b], None if F is None else F[b]), Y[b]) * W[b]).mean()
            loss.backward()
            opt.step()
            total += loss.detach().item() * len(b)
            seen += len(b)
            bar.set_postfix(loss=f"{total / seen:.4f}")
            if cfg.max_minutes and time.perf_counter() - t_start > 60 * cfg.max_minutes:
                out_of_time = True
                break
        p = predict(model, va_img, va_q, va_f)
        auc = roc_auc(va_y, p)
        history.append({"epoch": epoch, "loss": total / max(seen, 1), "val_auc": auc,
                        "windows_seen": seen, "elapsed_s": time.perf_counter() - t_start})
        log(f"{cfg.arch} epoch {epoch}: loss {total / max(seen, 1):.4f}  val AUC {auc:.5f}"
            f"  ({time.perf_counter() - t_start:.0f} s)")
        if best_epoch < 0 or auc > best_auc:
            best_auc, best_epoch = auc, epoch
            torch.save({"model": model.state_dict(), "epoch": epoch, "val_auc": auc,
                        "config": asdict(cfg)}, ckpt_best)
        torch.save({"model": model.state_dict(), "optimizer": opt.state_dict(), "epoch": epoch,
                    "torch_rng": torch.get_rng_state(), "history": history, "best_auc": best_auc,
                    "best_epoch": best_epoch, "config": asdict(cfg)}, ckpt_last)
        if out_of_time:
            stopped = "time budget"
            break
        if epoch - best_epoch >= cfg.patience:  # NaN AUCs never improve
            stopped = "early stopping"
            break
    model.load_state_dict(load_checkpoint(ckpt_best)["model"])
    model.eval()
    info = {
        "config": asdict(cfg),
        "initialized_from": None if init is None else str(init),
        "history": history,
        "best_epoch": best_epoch,
        "val_auc": best_auc,
        "stopped_by": stopped,
        "train_time_s": time.perf_counter() - t_start,
        "parameters": n_parameters(model),
        "multiply_adds_per_window": multiply_adds(model),
        "training_windows": {"total": int(len(tr_y)), "true": int(tr_y.sum()),
                             "class_balance": cfg.class_balance,
                             "class_share_fake": totals[0] / (totals[0] + totals[1]),
                             "mean_weight_fake": float(tr_w[tr_y == 0].mean()) if (tr_y == 0).any() else None,
                             "mean_weight_true": float(tr_w[tr_y == 1].mean()) if (tr_y == 1).any() else None},
        "validation_windows": {"total": int(len(va_y)), "true": int(va_y.sum()),
                               "events": int(len(np.unique(ws.event[va_idx])))},
    }
    return model, info
