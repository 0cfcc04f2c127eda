"""The best r-z line of a peak's points: the fine cell of the r-z test
(acts_hough.hough.rzcheck) that holds the most distinct layers, as a line z = z0 +
cot(theta) s (s: the transverse arc length at the peak's q/pT). The overlap merge
(acts_hough.hough.overlaps) takes it as the line of a peak without a seed of its own.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.edm import COARSE_Z, PointColumns
from acts_hough.hough.bits import popcount
from acts_hough.hough.rzcheck import RzCheckConfig, _mark_cells, _number_slots, rz_cells


@numba.njit(nogil=True, cache=True)
def _rz_line_kernel(offsets, rows, peak_slice, layer, r, z, coarse, qpt, curvature, z0_max, n_z0, cot_lo, width,
                    n_cot, tol, coarse_tol):
    """Per peak: (layers on its best line, the line's z0 and cot theta): the middle of
    the fine cells of the test that hold the most distinct layers."""
    n_peaks = len(offsets) - 1
    best = np.zeros(n_peaks, np.uint8)
    z0 = np.zeros(n_peaks)
    cot = np.zeros(n_peaks)
    cap = 1
    for k in range(n_peaks):
        cap = max(cap, offsets[k + 1] - offsets[k])
    n_cot_max = 1
    for s in range(len(n_cot)):
        n_cot_max = max(n_cot_max, n_cot[s])
    cells = np.zeros(n_cot_max, np.uint64)
    u_hi = np.empty(cap)
    u_step = np.empty(cap)
    u_tol = np.empty(cap)
    slot = np.empty(cap, np.int64)
    slot_of = np.full(64, -1, np.int64)
    dz0 = 2.0 * z0_max / n_z0
    for k in range(n_peaks):
        a = offsets[k]
        m = offsets[k + 1] - a
        if m == 0:
            continue
        s_ = peak_slice[k]
        _number_slots(layer, rows, a, m, slot, slot_of)
        aq = curvature * qpt[k]
        inv_w = 1.0 / width[s_]
        for t in range(m):
            p = rows[a + t]
            x = r[p] * aq
            s = r[p]
            if abs(x) > 1e-6:
                s = math.asin(min(max(x, -1.0), 1.0)) / aq
            u_hi[t] = (z[p] + z0_max - cot_lo[s_] * s) * inv_w / s
            u_step[t] = dz0 * inv_w / s
            u_tol[t] = (coarse_tol if coarse[p] == COARSE_Z else tol) * inv_w / s
        top = 0
        n_top = 0
        sum_iz = 0.0
        sum_j = 0.0
        for iz in range(n_z0):
            lo, hi = _mark_cells(u_hi, u_step, u_tol, slot, m, iz, n_cot[s_], cells)
            for j in range(lo, hi + 1):
                c = popcount(cells[np.uint64(j)])
                cells[np.uint64(j)] = 0
                if c > top:  # a new best: the cells of that count start anew
                    top = c
                    n_top = 0
                    sum_iz = 0.0
                    sum_j = 0.0
                if c == top and c > 0:
                    n_top += 1
                    sum_iz += iz
                    sum_j += j
        if n_top:  # the middle of the cells that hold the most layers
            z0[k] = -z0_max + (sum_iz / n_top + 0.5) * dz0
            cot[k] = cot_lo[s_] + (sum_j / n_top + 0.5) * width[s_]
        best[k] = top
    return best, z0, cot


def rz_lines(offsets, rows, peak_slice, points: PointColumns, qpt, curvature: float, slices,
             config: RzCheckConfig = RzCheckConfig()):
    """Per peak: (the most distinct layers on one r-z line, that line's z0 and cot theta):
    the fine cell of the r-z test (``slices``: the EtaSliceConfig whose slice each peak
    is in, ``peak_slice``)."""
    cells = [rz_cells(slices.eta_range(s), config) for s in range(slices.n_slices)]
    return _rz_line_kernel(np.asarray(offsets, np.int64), np.asarray(rows, np.int64),
                           np.asarray(peak_slice, np.int64), points.layer, points.r, points.z, points.coarse,
                           np.asarray(qpt, np.float64), float(curvature),
                           float(slices.z0_max_mm) + config.z0_margin_mm, config.z0_bins,
                           np.array([c[0] for c in cells]), np.array([c[1] for c in cells]),
                           np.array([c[3][-1] for c in cells], np.int64), config.tolerance_mm,
                           config.coarse_tolerance_mm)
