"""Uncertainties of the report: binomial intervals, means, Poisson counts, ratios.

All intervals are central 68.27% (one standard deviation) intervals.
"""

from __future__ import annotations

import math

import numba
import numpy as np

#: one-sigma central coverage
CL_1SIGMA = 0.6826894921370859


def clopper_pearson(k, n, cl: float = CL_1SIGMA):
    """Exact (Clopper-Pearson) binomial interval (lo, hi) of k successes in n trials.

    Bins with n == 0 give NaN. k == 0 gives lo = 0; k == n gives hi = 1. The bounds
    are beta quantiles, computed here (numba, no scipy) by bisection on the
    regularized incomplete beta function.
    """
    k, n = np.broadcast_arrays(np.asarray(k, dtype=np.float64), np.asarray(n, dtype=np.float64))
    k = np.clip(k, 0.0, np.where(n > 0, n, 0.0))
    lo = np.empty(k.shape)
    hi = np.empty(k.shape)
    _clopper_pearson(k.ravel(), n.ravel(), 1.0 - cl, lo.reshape(-1), hi.reshape(-1))
    if lo.ndim == 0:
        return lo[()], hi[()]
    return lo, hi


@numba.njit(cache=True)
def _incomplete_beta(x, a, b):
    """I_x(a, b) for a, b > 0, 0 <= x <= 1: the continued fraction (modified Lentz),
    taken where it converges fast, x < (a + 1) / (a + b + 2), and through
    I_x(a, b) = 1 - I_{1-x}(b, a) elsewhere. It needs O(sqrt(max(a, b))) terms."""
    if x <= 0.0:
        return 0.0
    if x >= 1.0:
        return 1.0
    flip = x >= (a + 1.0) / (a + b + 2.0)
    if flip:
        x, a, b = 1.0 - x, b, a
    log_front = (a * math.log(x) + b * math.log1p(-x)
                 + math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) - math.log(a))
    tiny = 1e-300
    qab, qap, qam = a + b, a + 1.0, a - 1.0
    c = 1.0
    d = 1.0 - qab * x / qap
    d = 1.0 / (tiny if abs(d) < tiny else d)
    h = d
    for m in range(1, 1_000_000):
        m2 = 2 * m
        num = m * (b - m) * x / ((qam + m2) * (a + m2))
        d = 1.0 + num * d
        d = 1.0 / (tiny if abs(d) < tiny else d)
        c = 1.0 + num / c
        c = tiny if abs(c) < tiny else c
        h *= d * c
        num = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2))
        d = 1.0 + num * d
        d = 1.0 / (tiny if abs(d) < tiny else d)
        c = 1.0 + num / c
        c = tiny if abs(c) < tiny else c
        delta = d * c
        h *= delta
        if abs(delta - 1.0) < 1e-15:
            break
    value = math.exp(log_front) * h
    return 1.0 - value if flip else value


@numba.njit(cache=True)
def _beta_quantile(p, a, b):
    """x with I_x(a, b) = p: bisection, 64 halvings (double precision)."""
    lo, hi = 0.0, 1.0
    for _ in range(64):
        mid = 0.5 * (lo + hi)
        if _incomplete_beta(mid, a, b) < p:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def _clopper_pearson(k, n, alpha, lo, hi):
    for i in range(len(k)):
        if not n[i] > 0:
            lo[i] = np.nan
            hi[i] = np.nan
            continue
        lo[i] = _beta_quantile(alpha / 2, k[i], n[i] - k[i] + 1) if k[i] > 0 else 0.0
        hi[i] = _beta_quantile(1 - alpha / 2, k[i] + 1, n[i] - k[i]) if k[i] < n[i] else 1.0


def wilson(k, n, z: float = 1.0):
    """Wilson score interval (lo, hi) of k successes in n trials (z standard deviations)."""
    k = np.asarray(k, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        p = k / n
        denom = 1.0 + z * z / n
        centre = (p + z * z / (2 * n)) / denom
        half = z / denom * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    bad = ~(n > 0)
    return np.where(bad, np.nan, centre - half), np.where(bad, np.nan, centre + half)


def efficiency(k, n, method: str = "clopper-pearson"):
    """(value, error below, error above) of k/n per bin; NaN where n == 0."""
    k = np.asarray(k, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        eff = np.where(n > 0, k / np.where(n > 0, n, 1.0), np.nan)
    lo, hi = (clopper_pearson if method == "clopper-pearson" else wilson)(k, n)
    return eff, eff - lo, hi - eff


def mean_and_error(total, sumsq, n):
    """Mean and its standard error from per-bin sum, sum of squares and count.

    The standard error is sqrt(sample variance / n); NaN where n < 2 (mean NaN where n == 0).
    """
    total = np.asarray(total, dtype=np.float64)
    sumsq = np.asarray(sumsq, dtype=np.float64)
    n = np.asarray(n, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / n
        var = np.where(n > 1, (sumsq - n * mean**2) / (n - 1), np.nan)
        err = np.sqrt(np.clip(var, 0.0, None) / n)
    bad = ~(n > 0)
    return np.where(bad, np.nan, mean), np.where(n > 1, err, np.nan)


def poisson_per_event(count, n_events):
    """Average per event of a Poisson count summed over n_events: (mean, sqrt(count)/n_events).

    This is the convention of the paper's Table 3 (acts_hough.report.paper.TABLE3).
    """
    count = np.asarray(count, dtype=np.float64)
    return count / n_events, np.sqrt(count) / n_events


def per_event_mean(values):
    """Mean over events and its standard error (sample std / sqrt(events)), per column."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim == 1:
        v = v[:, None]
    m = v.shape[0]
    mean = v.mean(axis=0)
    err = v.std(axis=0, ddof=1) / np.sqrt(m) if m > 1 else np.full(v.shape[1], np.nan)
    return mean, err


def ratio(num, num_lo, num_hi, den, den_lo, den_hi):
    """num/den with errors propagated as if independent (asymmetric errors kept separately)."""
    num = np.asarray(num, dtype=np.float64)
    den = np.asarray(den, dtype=np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = num / den
        rel_lo = np.hypot(np.asarray(num_lo) / num, np.asarray(den_hi) / den)
        rel_hi = np.hypot(np.asarray(num_hi) / num, np.asarray(den_lo) / den)
        lo, hi = np.abs(r) * rel_lo, np.abs(r) * rel_hi
    # a zero numerator: the relative error is undefined; use the numerator's absolute error
    zero = (num == 0) & (den > 0)
    lo = np.where(zero, 0.0, lo)
    hi = np.where(zero, np.asarray(num_hi, dtype=np.float64) / np.where(den > 0, den, 1), hi)
    return r, lo, hi


def nested_ratio(k_sub, k):
    """Ratio of two efficiencies with the same denominator where the numerator of one is a
    subset of the other's (filtering found ⊂ finding found): k_sub/k is itself binomial."""
    return efficiency(k_sub, k)
