"""Peak features: what the seed of a peak says about it, the classifier's second input.

The window shows the layer counts around a peak; it cannot show whether the
bin's points lie on one r-z line, come from the beam spot, or sit on the curve
within the bin. The seed built from the peak (acts_hough.hough.seeds) knows, and costs
nothing more: its points are in hand before the classifier runs. Per peak, from
the first of its seeds (the peak's own maximum's, else its ridge's first
fallback), a row of ``FEATURE_NAMES``:

- ``n_layers``, ``peak_points``, ``points_per_layer``, ``plateau_size``: the bin
  (crowded bins of many points per layer are where strays make fakes);
- ``seed_points``, ``seed_fraction`` (seed points / bin layers), ``seeds_of_peak``
  (its own and its ridge's fallbacks);
- ``z_residual_mm`` (RMS of z about the seed's straight r-z line), ``z0_mm`` (that
  line at r = 0), ``abs_cot_theta``;
- ``phi_residual_bins`` (RMS distance of the seed's points from the peak's curve,
  in phi bins), ``r_inner_m`` and ``r_outer_m`` (the layer span);
- ``shared_fraction`` and ``in_larger_fraction``: the fraction of the seed's points
  that are also in a seed of another peak, and in a longer one. A fake is most often
  made of the points of real tracks, whose own seeds are longer.

A peak without a seed (the classifier sees every peak: ``classify="all"``) gets
zeros for the seed's entries. Each column is scaled to order one (``SCALES``).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.edm import COARSE_Z, Peaks, PointColumns, Seeds
from acts_hough.hough.plane import PlaneBinning, _curve_offset
from acts_hough.hough.selection import first_seeds

FEATURE_NAMES = (
    "n_layers", "peak_points", "points_per_layer", "plateau_size",
    "seed_points", "seed_fraction", "seeds_of_peak",
    "z_residual_mm", "z0_mm", "abs_cot_theta",
    "phi_residual_bins", "r_inner_m", "r_outer_m",
    "shared_fraction", "in_larger_fraction",
)
#: each raw feature is divided by its scale (the model sees numbers of order one)
SCALES = np.array([10.0, 20.0, 2.0, 10.0, 10.0, 1.0, 4.0, 5.0, 150.0, 5.0, 2.0, 1.0, 1.0, 1.0, 1.0],
                  np.float32)
N_FEATURES = len(FEATURE_NAMES)


@numba.njit(inline="always")
def _longest_seeds(seed_offsets, seed_rows, seed_peak, n_rows):
    """Per point: the longest seed of any peak holding it, that peak, and the longest
    of a different peak (a seed compares itself with other peaks' seeds only)."""
    best = np.zeros(n_rows, np.int64)
    best_peak = np.full(n_rows, -1, np.int64)
    second = np.zeros(n_rows, np.int64)
    for k in range(len(seed_peak)):
        p = seed_peak[k]
        m = seed_offsets[k + 1] - seed_offsets[k]
        for j in range(seed_offsets[k], seed_offsets[k + 1]):
            q = seed_rows[j]
            if best_peak[q] == p:
                if m > best[q]:
                    best[q] = m
            elif m > best[q]:
                second[q] = best[q]
                best[q] = m
                best_peak[q] = p
            elif m > second[q]:
                second[q] = m
    return best, best_peak, second


@numba.njit(inline="always")
def _rz_line(rows, r, z, coarse):
    """(z0, slope, points fitted, all points used) of the least-squares r-z line through
    a seed's points of known z (strips kept at their centre would pull it), or through
    all of them when fewer than two are known."""
    n_fit = 0
    for q in rows:
        if coarse[q] != COARSE_Z:
            n_fit += 1
    use_all = n_fit < 2
    if use_all:
        n_fit = len(rows)
    sr = 0.0
    sz = 0.0
    for q in rows:
        if use_all or coarse[q] != COARSE_Z:
            sr += r[q]
            sz += z[q]
    mr, mz = sr / n_fit, sz / n_fit
    srr = 0.0
    srz = 0.0
    for q in rows:
        if use_all or coarse[q] != COARSE_Z:
            dr = r[q] - mr
            srr += dr * dr
            srz += dr * (z[q] - mz)
    slope = srz / srr if srr > 0.0 else 0.0
    return mz - slope * mr, slope, n_fit, use_all


@numba.njit(inline="always")
def _seed_residuals(rows, columns, z0, slope, use_all, qpt, phi0, curvature, exact, dphi):
    """(sum of squared z residuals about the r-z line, sum of squared distances from the
    peak's curve in phi bins) over a seed's points."""
    _, r, z, phi, coarse = columns
    res = 0.0
    dp = 0.0
    for q in rows:
        if use_all or coarse[q] != COARSE_Z:
            e = z[q] - (z0 + slope * r[q])
            res += e * e
        d = phi[q] + _curve_offset(r[q] * curvature * qpt, exact) - phi0
        d = (d + math.pi) % (2.0 * math.pi) - math.pi
        dp += (d / dphi) ** 2
    return res, dp


@numba.njit(inline="always")
def _shared_points(rows, p, m, best, best_peak, second):
    """(points also on another peak's seed, points on a longer seed of another peak)."""
    shared = 0
    larger = 0
    for q in rows:
        other = second[q] if best_peak[q] == p else best[q]
        if other > 0:
            shared += 1
        if other > m:
            larger += 1
    return shared, larger


@numba.njit(nogil=True, cache=True)
def _features_kernel(want, first, peak_columns, seed_columns, columns, curve, out):
    peak_offsets, n_layers, plateau_size, peak_qpt, peak_phi = peak_columns
    seed_offsets, seed_rows, seed_peak = seed_columns
    curvature, exact, dphi = curve
    r = columns[1]
    count = np.zeros(len(first), np.int64)
    for k in range(len(seed_peak)):
        count[seed_peak[k]] += 1
    best, best_peak, second = _longest_seeds(seed_offsets, seed_rows, seed_peak, len(r))
    for i in range(len(want)):
        p = want[i]
        n_pts = peak_offsets[p + 1] - peak_offsets[p]
        nl = max(n_layers[p], 1)
        out[i, 0] = n_layers[p]
        out[i, 1] = n_pts
        out[i, 2] = n_pts / nl
        out[i, 3] = plateau_size[p]
        out[i, 6] = count[p]
        k = first[p]
        if k < 0:
            continue
        rows = seed_rows[seed_offsets[k] : seed_offsets[k + 1]]
        m = len(rows)
        out[i, 4] = m
        out[i, 5] = m / nl
        z0, slope, n_fit, use_all = _rz_line(rows, r, columns[2], columns[4])
        res, dp = _seed_residuals(rows, columns, z0, slope, use_all, peak_qpt[p], peak_phi[p], curvature, exact,
                                  dphi)
        out[i, 7] = math.sqrt(res / n_fit)
        out[i, 8] = z0
        out[i, 9] = abs(slope)
        out[i, 10] = math.sqrt(dp / m)
        out[i, 11] = r[rows[0]] / 1000.0
        out[i, 12] = r[rows[m - 1]] / 1000.0
        shared, larger = _shared_points(rows, p, m, best, best_peak, second)
        out[i, 13] = shared / m
        out[i, 14] = larger / m


def peak_features(want, peaks: Peaks, seeds: Seeds, points: PointColumns, binning: PlaneBinning,
                  scaled: bool = True) -> np.ndarray:
    """(len(want), N_FEATURES) float32 features of the peaks ``want`` (indices into
    ``peaks``), from their seeds and the event's point columns; scaled by ``SCALES``
    unless ``scaled`` is False. Points marked coarse in z stay out of the r-z line."""
    want = np.asarray(want, np.int64)
    out = np.zeros((len(want), N_FEATURES), np.float64)
    if len(want):
        peak_columns = (np.asarray(peaks.offsets, np.int64), np.asarray(peaks.n_layers, np.int64),
                        np.asarray(peaks.plateau_size, np.int64), np.asarray(peaks.qpt, np.float64),
                        np.asarray(peaks.phi, np.float64))
        seed_columns = (np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                        np.asarray(seeds.peak, np.int64))
        curve = (float(binning.curvature), bool(binning.exact), float(binning.phi_bin_width))
        _features_kernel(want, first_seeds(seeds, len(peaks)), peak_columns, seed_columns, points.as_tuple(),
                         curve, out)
    out = out.astype(np.float32)
    return out / SCALES if scaled else out
