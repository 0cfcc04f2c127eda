"""Binned ratios (numerator and denominator per bin) and what the sections do with them."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acts_hough.report import stats


@dataclass
class Hist:
    """A binned ratio: numerator and denominator per bin (or sum/sumsq/count for means)."""

    edges: np.ndarray
    passed: np.ndarray
    total: np.ndarray
    sumsq: np.ndarray | None = None

    def rebin(self, factor: int) -> Hist:
        """Neighbouring bins merged by ``factor`` (which must divide the number of bins)."""
        if factor == 1:
            return self
        n = len(self.total)
        if n % factor:
            raise ValueError(f"cannot merge {n} bins by {factor}")

        def merge(a):
            return None if a is None else np.asarray(a).reshape(-1, factor).sum(axis=1)

        return Hist(self.edges[::factor], merge(self.passed), merge(self.total), merge(self.sumsq))

    @property
    def centres(self):
        return 0.5 * (self.edges[1:] + self.edges[:-1])


def coarse(*hists, min_mean=10.0):
    """Merge neighbouring bins (by 2, 3, ...) while the mean denominator per filled bin is
    below ``min_mean`` (small samples: 200 muons in 30 eta bins); the same factor for all."""
    h0 = hists[0]
    n = len(h0.total)
    chosen = 1
    for factor in (f for f in (1, 2, 3) if n % f == 0):
        chosen = factor
        tot = h0.total.reshape(-1, factor).sum(axis=1)
        filled = tot[tot > 0]
        if not len(filled) or filled.mean() >= min_mean:
            break
    return tuple(h.rebin(chosen) for h in hists) if chosen > 1 else hists


def sum_bins(h, mask):
    """(numerator, denominator) summed over the bins of ``mask``."""
    return float(np.sum(h.passed[mask])), float(np.sum(h.total[mask]))


def worst_bin(h, min_total=1):
    """(efficiency, lo, hi, bin low edge, bin high edge) of the lowest-efficiency bin
    among those with at least ``min_total`` entries; None when there is none."""
    ok = h.total >= min_total
    if not ok.any():
        return None
    e, lo, hi = stats.efficiency(h.passed, h.total)
    e = np.where(ok, e, np.inf)
    i = int(np.argmin(e))
    return float(e[i]), float(lo[i]), float(hi[i]), float(h.edges[i]), float(h.edges[i + 1])


def slice_fake_hist(run, stage):
    """Fake peaks / peaks per eta slice (13 slices of width 0.4615 over [-3, 3]) from summary.json."""
    st = run.peaks.get(stage) or {}
    tot, true = st.get("peaks_per_event_by_slice"), st.get("true_peaks_per_event_by_slice")
    if not tot or not true or len(tot) != len(true):
        return None
    tot = np.rint(np.asarray(tot, float) * run.events)
    true = np.rint(np.asarray(true, float) * run.events)
    edges = np.linspace(-3.0, 3.0, len(tot) + 1)
    return Hist(edges, tot - true, tot)
