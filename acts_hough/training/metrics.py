"""Classifier figures: ROC curve, AUC, confusion matrix at a working point, and their plots."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def roc_curve(y, score, weight=None):
    """(false positive rate, true positive rate, thresholds), thresholds descending."""
    y = np.asarray(y).astype(bool)
    s = np.asarray(score, np.float64)
    w = np.ones(len(y)) if weight is None else np.asarray(weight, np.float64)
    order = np.argsort(-s, kind="mergesort")
    s, y, w = s[order], y[order], w[order]
    tp = np.cumsum(w * y)
    fp = np.cumsum(w * ~y)
    last = np.r_[np.flatnonzero(np.diff(s)), len(s) - 1] if len(s) else np.zeros(0, int)
    tp, fp, thr = tp[last], fp[last], s[last]
    ptot, ntot = (tp[-1], fp[-1]) if len(tp) else (0.0, 0.0)
    tpr = np.r_[0.0, tp / ptot if ptot else tp * 0]
    fpr = np.r_[0.0, fp / ntot if ntot else fp * 0]
    return fpr, tpr, np.r_[np.inf, thr]


def roc_auc(y, score, weight=None) -> float:
    y = np.asarray(y).astype(bool)
    if y.all() or not y.any():
        return float("nan")
    fpr, tpr, _ = roc_curve(y, score, weight)
    return float(np.trapezoid(tpr, fpr))


def confusion(y, score, threshold: float = 0.5, weight=None) -> dict:
    """Counts and row-normalized matrix [[TN, FP], [FN, TP]] (rows: truth fake, true).

    ``weight``: windows each entry stands for (subsampled fakes), so that the counts
    and the purity of the kept windows are those of the full sample.
    """
    y = np.asarray(y).astype(bool)
    pred = np.asarray(score) >= threshold
    w = np.ones(len(y)) if weight is None else np.asarray(weight, np.float64)
    m = np.array([[w[~y & ~pred].sum(), w[~y & pred].sum()], [w[y & ~pred].sum(), w[y & pred].sum()]])
    rows = m.sum(axis=1, keepdims=True)
    norm = np.divide(m, rows, out=np.zeros((2, 2)), where=rows > 0)
    return {"threshold": float(threshold), "labels": ["fake", "true"], "counts": m.tolist(),
            "normalized": norm.tolist(),
            "purity_of_kept": float(m[1, 1] / max(m[:, 1].sum(), 1))}


def plot_roc_and_confusion(y, score, path, title: str = "", threshold: float = 0.5) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fpr, tpr, _ = roc_curve(y, score)
    auc = roc_auc(y, score)
    cm = np.array(confusion(y, score, threshold)["normalized"])  # rows: unaffected by weights
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(10, 4.2))
    im = a0.imshow(cm, cmap="Blues", vmin=0, vmax=1)
    for i in range(2):
        for j in range(2):
            a0.text(j, i, f"{cm[i, j]:.3f}", ha="center", va="center",
                    color="white" if cm[i, j] > 0.5 else "black")
    a0.set_xticks([0, 1], ["fake", "true"])
    a0.set_yticks([0, 1], ["fake", "true"])
    a0.set_xlabel(f"predicted (score >= {threshold:g})")
    a0.set_ylabel("truth")
    a0.set_title("normalized confusion matrix")
    fig.colorbar(im, ax=a0, fraction=0.046)
    a1.plot(fpr, tpr, label=f"AUC = {auc:.4f}")
    a1.plot([0, 1], [0, 1], ls=":", color="grey")
    a1.set_xlabel("false positive rate")
    a1.set_ylabel("true positive rate")
    a1.set_title("ROC")
    a1.legend(loc="lower right")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
