"""Training loop: seeded, reproducible, early stopping on validation AUC, checkpoints.

``OUT/best.pt`` holds the best epoch's weights, ``OUT/last.pt`` the state to resume
from. Which windows train and validate, and their weights: ``sampling``.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from acts_hough.extras import require
from acts_hough.training.config import TrainConfig, normalize
from acts_hough.training.data import WindowSet
from acts_hough.training.metrics import roc_auc
from acts_hough.training.models import build_model, multiply_adds, n_parameters, torch_probability
from acts_hough.training.sampling import class_totals, sample_weights, split_events, subsample

torch = require("torch", "the CNN training (acts_hough.training.train)")


def seed_everything(seed: int, threads: int) -> None:
    np.random.seed(seed)
    torch.manual_seed(seed)
    torch.set_num_threads(max(1, threads))
    torch.use_deterministic_algorithms(True, warn_only=True)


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


@dataclass
class _Inputs:
    """Normalized network inputs of some windows, their labels and (training) weights."""

    img: np.ndarray
    q: np.ndarray
    y: np.ndarray
    features: np.ndarray | None
    weight: np.ndarray | None


def _inputs(ws: WindowSet, idx, cfg: TrainConfig, totals: dict | None = None) -> _Inputs:
    img, q = normalize(ws.images[idx], ws.qpt[idx], cfg)
    weight = None if totals is None else sample_weights(ws.qpt[idx], ws.label[idx], cfg, totals)
    features = np.ascontiguousarray(ws.features[idx]) if cfg.features else None
    return _Inputs(img, q, ws.label[idx].astype(np.int64), features, weight)


def _split(ws: WindowSet, cfg: TrainConfig):
    """(training indices, validation indices, class totals of the training loss)."""
    rng = np.random.default_rng(cfg.seed)
    tr_idx, va_idx = split_events(ws, cfg.val_fraction, cfg.seed)
    totals = class_totals(ws, tr_idx, cfg.class_balance)
    tr_idx = subsample(tr_idx, ws.label, cfg.fake_fraction, cfg.max_windows, rng)
    va_idx = subsample(va_idx, ws.label, 1.0,
                       None if cfg.max_windows is None else max(cfg.max_windows // 4, 1), rng)
    return tr_idx, va_idx, totals


@dataclass
class _Progress:
    """Where the training stands: epochs done, the best so far."""

    history: list = field(default_factory=list)
    best_auc: float = -1.0
    best_epoch: int = -1
    start: int = 0


def _resume(model, opt, path: Path, log) -> _Progress:
    state = load_checkpoint(path)
    model.load_state_dict(state["model"])
    opt.load_state_dict(state["optimizer"])
    torch.set_rng_state(state["torch_rng"])
    log(f"resumed from {path} at epoch {state['epoch'] + 1}")
    return _Progress(state["history"], state["best_auc"], state["best_epoch"], state["epoch"] + 1)


def _epoch(model, opt, loss_fn, data: _Inputs, cfg: TrainConfig, epoch: int, gen, t_start: float):
    """One pass over the training windows: (loss sum, windows seen, out of time)."""
    from tqdm import tqdm

    X, Q = torch.from_numpy(data.img), torch.from_numpy(data.q)
    Y, W = torch.from_numpy(data.y), torch.from_numpy(data.weight)
    F = None if data.features is None else torch.from_numpy(data.features)
    gen.manual_seed(cfg.seed * 1000 + epoch)
    perm = torch.randperm(len(Y), generator=gen)
    model.train()
    total, seen = 0.0, 0
    bar = tqdm(range(0, len(Y), cfg.batch_size), desc=f"{cfg.arch} epoch {epoch}",
               unit="batch", disable=not cfg.progress, leave=False)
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
            return total, seen, True
    return total, seen, False


def _checkpoint(model, opt, cfg: TrainConfig, epoch: int, auc: float, progress: _Progress,
                out_dir: Path) -> None:
    """Record the epoch; best.pt when it is the best so far, last.pt always."""
    if progress.best_epoch < 0 or auc > progress.best_auc:
        progress.best_auc, progress.best_epoch = auc, epoch
        torch.save({"model": model.state_dict(), "epoch": epoch, "val_auc": auc,
                    "config": asdict(cfg)}, out_dir / "best.pt")
    torch.save({"model": model.state_dict(), "optimizer": opt.state_dict(), "epoch": epoch,
                "torch_rng": torch.get_rng_state(), "history": progress.history,
                "best_auc": progress.best_auc, "best_epoch": progress.best_epoch,
                "config": asdict(cfg)}, out_dir / "last.pt")


def _fit(model, opt, cfg: TrainConfig, tr: _Inputs, va: _Inputs, progress: _Progress, out_dir: Path,
         log) -> tuple[str, float]:
    """The epochs, until the last, the patience or the time runs out: (why it stopped, start time)."""
    loss_fn = torch.nn.CrossEntropyLoss(reduction="none")
    gen = torch.Generator().manual_seed(cfg.seed)
    t_start = time.perf_counter()
    for epoch in range(progress.start, cfg.epochs):
        total, seen, out_of_time = _epoch(model, opt, loss_fn, tr, cfg, epoch, gen, t_start)
        auc = roc_auc(va.y, torch_probability(model, va.img, va.q, va.features, batch=2048))
        progress.history.append({"epoch": epoch, "loss": total / max(seen, 1), "val_auc": auc,
                                 "windows_seen": seen, "elapsed_s": time.perf_counter() - t_start})
        log(f"{cfg.arch} epoch {epoch}: loss {total / max(seen, 1):.4f}  val AUC {auc:.5f}"
            f"  ({time.perf_counter() - t_start:.0f} s)")
        _checkpoint(model, opt, cfg, epoch, auc, progress, out_dir)
        if out_of_time:
            return "time budget", t_start
        if epoch - progress.best_epoch >= cfg.patience:  # NaN AUCs never improve
            return "early stopping", t_start
    return "epochs", t_start


def _windows_info(tr: _Inputs, va: _Inputs, cfg: TrainConfig, totals: dict, va_events: int) -> dict:
    y, w = tr.y, tr.weight
    return {
        "training_windows": {"total": int(len(y)), "true": int(y.sum()),
                             "class_balance": cfg.class_balance,
                             "class_share_fake": totals[0] / (totals[0] + totals[1]),
                             "mean_weight_fake": float(w[y == 0].mean()) if (y == 0).any() else None,
                             "mean_weight_true": float(w[y == 1].mean()) if (y == 1).any() else None},
        "validation_windows": {"total": int(len(va.y)), "true": int(va.y.sum()), "events": va_events},
    }


def train(ws: WindowSet, cfg: TrainConfig, out_dir, resume: bool = False, log=print, init=None):
    """Train ``cfg.arch`` on ``ws``; returns (model, info dict). Checkpoints in ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    seed_everything(cfg.seed, cfg.threads)
    ws = replace(ws, label=cfg.labels(ws))
    tr_idx, va_idx, totals = _split(ws, cfg)
    tr, va = _inputs(ws, tr_idx, cfg, totals), _inputs(ws, va_idx, cfg)

    model = build_model(cfg.arch, **cfg.model_kwargs())
    if init is not None:  # warm start from an earlier run's checkpoint
        model.load_state_dict(load_checkpoint(init)["model"])
        log(f"initialized from {init}")
    opt = torch.optim.Adam(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    progress = _Progress()
    if resume and (out_dir / "last.pt").is_file():
        progress = _resume(model, opt, out_dir / "last.pt", log)
    stopped, t_start = _fit(model, opt, cfg, tr, va, progress, out_dir, log)
    model.load_state_dict(load_checkpoint(out_dir / "best.pt")["model"])
    model.eval()
    info = {
        "config": asdict(cfg),
        "initialized_from": None if init is None else str(init),
        "history": progress.history,
        "best_epoch": progress.best_epoch,
        "val_auc": progress.best_auc,
        "stopped_by": stopped,
        "train_time_s": time.perf_counter() - t_start,
        "parameters": n_parameters(model),
        "multiply_adds_per_window": multiply_adds(model),
        **_windows_info(tr, va, cfg, totals, int(len(np.unique(ws.event[va_idx])))),
    }
    return model, info
