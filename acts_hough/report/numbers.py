"""How the report writes a number: a value, a value with its interval, a difference."""

from __future__ import annotations

import math

import numpy as np

from acts_hough.report import stats


def fmt(x, digits=3) -> str:
    """A number for a table: n/a for None, NaN or inf."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    return f"{x:.{digits}f}"


def with_errors(v, lo, hi=None, digits=3) -> str:
    """``v ± e`` for symmetric errors (at ``digits``), else ``v +hi/−lo``."""
    if v is None or not np.isfinite(v):
        return "n/a"
    hi = lo if hi is None else hi
    if abs(lo - hi) < 0.5 * 10 ** (-digits):
        return f"{v:.{digits}f} ± {lo:.{digits}f}"
    return f"{v:.{digits}f} +{hi:.{digits}f}/−{lo:.{digits}f}"


def efficiency(k, n, digits=3) -> str:
    """k / n with its Clopper-Pearson interval; n/a without trials."""
    if not n:
        return "n/a"
    e, lo, hi = stats.efficiency(k, n)
    return with_errors(float(e), float(lo), float(hi), digits)


def difference(ours, ref, note="") -> str:
    """``ours − ref`` signed, with an optional note; n/a when either is missing."""
    if ours is None or ref is None or not np.isfinite(ours) or not np.isfinite(ref):
        return "n/a"
    s = f"{ours - ref:+.3f}"
    return f"{s} ({note})" if note else s


def bin_value(w) -> str:
    """The efficiency of a ``binned.worst_bin`` with its interval: ``e (+hi/−lo)``."""
    return f"{w[0]:.3f} (+{w[2]:.3f}/−{w[1]:.3f})"


def bin_range(w) -> str:
    """The edges of a ``binned.worst_bin``: ``[low, high]``."""
    return f"[{w[3]:g}, {w[4]:g}]"
