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

from acts_hough.hough.plane import _curve_offset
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


@numba.njit(nogil=True, cache=True)
def _features_kernel(want, first, peak_offsets, n_layers, plateau_size, peak_qpt, peak_phi,
                     seed_offsets, seed_rows, seed_peak, r, z, phi, coarse, curvature, exact,
                     dphi, out):
    count = np.zeros(len(first), np.int64)
    for k in range(len(seed_peak)):
        count[seed_peak[k]] += 1
    # per point: the longest seed of any peak holding it, that peak, and the longest
    # of a different peak (a seed compares itself with other peaks' seeds only)
    n_rows = len(r)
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
        a, b = seed_offsets[k], seed_offsets[k + 1]
        m = b - a
        out[i, 4] = m
        out[i, 5] = m / nl
        # straight r-z line through the seed (least squares) on its points of known z
        # (strips kept at their centre would pull it: acts_hough.hough.seeds.SeedConfig)
        n_fit = 0
        for j in range(a, b):
            if not coarse[seed_rows[j]]:
                n_fit += 1
        use_all = n_fit < 2
        if use_all:
            n_fit = m
        sr = 0.0
        sz = 0.0
        for j in range(a, b):
            q = seed_rows[j]
            if use_all or not coarse[q]:
                sr += r[q]
                sz += z[q]
        mr, mz = sr / n_fit, sz / n_fit
        srr = 0.0
        srz = 0.0
        for j in range(a, b):
            q = seed_rows[j]
            if use_all or not coarse[q]:
                dr = r[q] - mr
                srr += dr * dr
                srz += dr * (z[q] - mz)
        slope = srz / srr if srr > 0.0 else 0.0
        z0 = mz - slope * mr
        res = 0.0
        dp = 0.0
        for j in range(a, b):
            q = seed_rows[j]
            if use_all or not coarse[q]:
                e = z[q] - (z0 + slope * r[q])
                res += e * e
            d = phi[q] + _curve_offset(r[q] * curvature * peak_qpt[p], exact) - peak_phi[p]
            d = (d + math.pi) % (2.0 * math.pi) - math.pi
            dp += (d / dphi) ** 2
        out[i, 7] = math.sqrt(res / n_fit)
        out[i, 8] = z0
        out[i, 9] = abs(slope)
        out[i, 10] = math.sqrt(dp / m)
        out[i, 11] = r[seed_rows[a]] / 1000.0
        out[i, 12] = r[seed_rows[b - 1]] / 1000.0
        shared = 0
        larger = 0
        for j in range(a, b):
            q = seed_rows[j]
            other = second[q] if best_peak[q] == p else best[q]
            if other > 0:
                shared += 1
            if other > m:
                larger += 1
        out[i, 13] = shared / m
        out[i, 14] = larger / m


def peak_features(want, peaks, seeds, r, z, phi, curvature: float, exact: bool, phi_bin_width: float,
                  scaled: bool = True, coarse_z=None) -> np.ndarray:
    """(len(want), N_FEATURES) float32 features of the peaks ``want`` (indices into
    ``peaks``), from the seeds (``Seeds``: CSR of event rows, ``peak`` per seed) and
    the event's r, z, phi columns; scaled by ``SCALES`` unless ``scaled`` is False.
    ``coarse_z`` (bool per point, optional): points whose z is a strip's centre stay
    out of the r-z line."""
    want = np.asarray(want, np.int64)
    out = np.zeros((len(want), N_FEATURES), np.float64)
    if len(want):
        _features_kernel(want, first_seeds(seeds, len(peaks)), np.asarray(peaks.offsets, np.int64),
                         np.asarray(peaks.n_layers, np.int64), np.asarray(peaks.plateau_size, np.int64),
                         np.asarray(peaks.qpt, np.float64), np.asarray(peaks.phi, np.float64),
                         np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                         np.asarray(seeds.peak, np.int64), np.asarray(r, np.float64),
                         np.asarray(z, np.float64), np.asarray(phi, np.float64),
                         np.zeros(len(r), np.bool_) if coarse_z is None else np.asarray(coarse_z, np.bool_),
                         float(curvature), bool(exact), float(phi_bin_width), out)
    out = out.astype(np.float32)
    return out / SCALES if scaled else out
