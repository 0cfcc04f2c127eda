"""Reference implementations the tests hold the engine to: simpler, slower, and
not used by the seeder. The plane filled alone, the points of any bins found by a
search per layer, and the peaks of a filled plane found by a scan."""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.hough.fill import _with_wrap_copies, curve_arguments
from acts_hough.hough.plane import AccumulatorConfig, _curve_offset, _curve_position
from acts_hough.hough.plateaux import PeakFinderConfig, cluster_plateaux, is_local_max


@numba.njit(inline="always")
def _span(a, b, ext, width):
    """Bins [jlo, jhi] of the padded plane between positions a and b (jlo > jhi: none).

    Positions below 0 truncate towards 0 and land in the left pad, never in the
    plane proper, so int() can stand in for floor() here.
    """
    if a < -1.0e8 or b < -1.0e8:
        return 1, 0
    jlo = max(int(min(a, b)) - ext, 0)
    jhi = min(int(max(a, b)) + ext, width - 1)
    return jlo, jhi


def fill_layer_count_plane(
    phi: np.ndarray,
    r: np.ndarray,
    layer: np.ndarray,
    qpt_edges: np.ndarray,
    config: AccumulatorConfig = AccumulatorConfig(),
) -> np.ndarray:
    """The (n_qpt, n_phi) uint8 plane of distinct-layer counts for these points.

    ``layer`` is a dense layer index. Independent of the fill's kernel: every
    point's curve position from _curve_position, its span from _span (the fill's rule,
    from its curve bins), and a bin
    counts a layer when its stamp (the last layer counted there) differs, with
    the points taken in layer order.
    """
    phi = np.asarray(phi, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    layer = np.asarray(layer, dtype=np.int64)
    n_qpt = len(qpt_edges) - 1
    if len(phi) == 0:
        return np.zeros((n_qpt, config.n_phi), np.uint8)
    phi, r, layer, _, pad = _with_wrap_copies(phi, r, layer, config)
    order = np.argsort(layer, kind="stable")
    padded = np.zeros((n_qpt, config.n_phi + 2 * pad), np.uint8)
    _stamp_fill_kernel(phi[order], r[order], layer[order], *curve_arguments(qpt_edges, config), pad, padded)
    return np.ascontiguousarray(padded[:, pad : pad + config.n_phi])


@numba.njit(nogil=True, cache=True)
def _stamp_fill_kernel(phi, r, layer, qpt_samples, curvature, exact, ext, centre, pad, plane):
    n_qpt, width = plane.shape
    inv_dphi = (width - 2 * pad) / (2.0 * math.pi)
    stamp = np.empty(width, dtype=np.int64)
    for i in range(n_qpt):
        q_lo = qpt_samples[i]
        q_hi = qpt_samples[i] if centre else qpt_samples[i + 1]
        stamp[:] = -1
        for p in range(len(phi)):
            a = _curve_position(phi[p], r[p] * curvature, q_lo, exact, inv_dphi, pad)
            b = _curve_position(phi[p], r[p] * curvature, q_hi, exact, inv_dphi, pad)
            jlo, jhi = _span(a, b, ext, width)
            for j in range(jlo, jhi + 1):
                if stamp[j] != layer[p]:
                    stamp[j] = layer[p]
                    plane[i, j] += 1


@numba.njit(nogil=True, cache=True)
def _collect_kernel(
    phi, r, original, group_start, group_rmin, group_rmax,
    qpt_samples, curvature, exact, ext, centre, pad, width, qi, pj,
):
    """Points of each peak bin, found by binary search in (layer, phi)-sorted points.

    For the bin's column and each layer, the curve offsets asin(r A q/pT) are
    bounded by the layer's r range and the column's q/pT range, which bounds the
    phi_s of any point that can reach the bin; candidates in that phi_s window
    are then checked with exactly the fill's arithmetic (same positions, same
    span), so the points found are exactly those the fill counted. Cost is per
    peak, not per point and column.
    """
    n_qpt = len(qpt_samples) - (0 if centre else 1)
    n_groups = len(group_start) - 1
    inv_dphi = (width - 2 * pad) / (2.0 * math.pi)
    dphi = 1.0 / inv_dphi
    r_a = r * curvature
    # per column and layer: the range of curve offsets any of its points can have
    off_min = np.empty((n_qpt, n_groups))
    off_max = np.empty((n_qpt, n_groups))
    for i in range(n_qpt):
        q_lo = qpt_samples[i]
        q_hi = qpt_samples[i] if centre else qpt_samples[i + 1]
        for g in range(n_groups):
            a = _curve_offset(group_rmin[g] * curvature * q_lo, exact)
            b = _curve_offset(group_rmin[g] * curvature * q_hi, exact)
            c = _curve_offset(group_rmax[g] * curvature * q_lo, exact)
            d = _curve_offset(group_rmax[g] * curvature * q_hi, exact)
            off_min[i, g] = min(min(a, b), min(c, d))
            off_max[i, g] = max(max(a, b), max(c, d))
    n_peaks = len(qi)
    offsets = np.zeros(n_peaks + 1, dtype=np.int64)
    cap = max(1024, 16 * n_peaks)
    rows = np.empty(cap, dtype=np.int64)
    n = 0
    eps = 1.0e-9
    for k in range(n_peaks):
        i = qi[k]
        jc = pj[k] + pad
        q_lo = qpt_samples[i]
        q_hi = qpt_samples[i] if centre else qpt_samples[i + 1]
        # the curve must pass through bins [jc - ext, jc + ext] of the padded plane
        phi_a = (jc - ext - pad) * dphi - math.pi
        phi_b = (jc + ext + 1 - pad) * dphi - math.pi
        for g in range(n_groups):
            g0 = group_start[g]
            g1 = group_start[g + 1]
            if off_max[i, g] > 2.0 * math.pi:  # some point may be unreachable
                lo = g0
                hi = g1
            else:
                seg = phi[g0:g1]
                lo = g0 + np.searchsorted(seg, phi_a - off_max[i, g] - eps)
                hi = g0 + np.searchsorted(seg, phi_b - off_min[i, g] + eps)
            for p in range(lo, hi):
                a = _curve_position(phi[p], r_a[p], q_lo, exact, inv_dphi, pad)
                b = _curve_position(phi[p], r_a[p], q_hi, exact, inv_dphi, pad)
                jlo, jhi = _span(a, b, ext, width)
                if jlo <= jc <= jhi:
                    if n == cap:
                        cap *= 2
                        grown = np.empty(cap, dtype=np.int64)
                        grown[:n] = rows[:n]
                        rows = grown
                    rows[n] = original[p]
                    n += 1
        offsets[k + 1] = n
    return offsets, rows[:n].copy()


def collect_bin_points(
    phi: np.ndarray,
    r: np.ndarray,
    layer: np.ndarray,
    qpt_edges: np.ndarray,
    qpt_bin: np.ndarray,
    phi_bin: np.ndarray,
    config: AccumulatorConfig = AccumulatorConfig(),
):
    """The points whose curves fill each of the given bins, as CSR (offsets, rows).

    Exactly the points that ``fill_layer_count_plane`` counted in those bins (all
    of them, several per layer where a layer has several). ``rows`` index into
    ``phi``/``r``/``layer``; within a bin they are grouped by layer.
    """
    phi = np.asarray(phi, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    layer = np.asarray(layer, dtype=np.int64)
    # contiguous: a column of a maxima table (strided) would compile the kernel once more
    qpt_bin = np.ascontiguousarray(qpt_bin, dtype=np.int64)
    phi_bin = np.ascontiguousarray(phi_bin, dtype=np.int64)
    if len(phi) == 0 or len(qpt_bin) == 0:
        return np.zeros(len(qpt_bin) + 1, np.int64), np.zeros(0, np.int64)
    phi, r, layer, source, pad = _with_wrap_copies(phi, r, layer, config)
    order = np.lexsort((phi, layer))
    phi, r, layer, source = phi[order], r[order], layer[order], source[order]
    # contiguous runs of one layer, and the r range of each
    starts = np.flatnonzero(np.diff(layer, prepend=-1))
    group_start = np.append(starts, len(layer))
    group_rmin = np.minimum.reduceat(r, starts)
    group_rmax = np.maximum.reduceat(r, starts)
    return _collect_kernel(
        np.ascontiguousarray(phi),
        np.ascontiguousarray(r),
        np.ascontiguousarray(source),
        group_start,
        group_rmin,
        group_rmax,
        *curve_arguments(qpt_edges, config),
        pad,
        config.n_phi + 2 * pad,
        qpt_bin,
        phi_bin,
    )


@numba.njit(nogil=True, cache=True)
def _local_maxima(plane, threshold, w):
    n_qpt, n_phi = plane.shape
    n = 0
    cap = 4096
    qi = np.empty(cap, dtype=np.int32)
    pj = np.empty(cap, dtype=np.int32)
    for i in range(n_qpt):
        row = plane[i]
        for j in range(n_phi):
            if row[j] < threshold or not is_local_max(plane, i, j, w, 0, n_phi):
                continue
            if n == cap:
                cap *= 2
                qi2 = np.empty(cap, dtype=np.int32)
                pj2 = np.empty(cap, dtype=np.int32)
                qi2[:n] = qi[:n]
                pj2[:n] = pj[:n]
                qi = qi2
                pj = pj2
            qi[n] = i
            pj[n] = j
            n += 1
    return qi[:n].copy(), pj[:n].copy()


def find_peaks(plane: np.ndarray, config: PeakFinderConfig = PeakFinderConfig(), cand_map=None):
    """Peaks of a layer-count plane.

    Returns (qpt_bin, phi_bin, n_layers, plateau_size) arrays in scan order
    (q/pT bin, then phi bin).
    """
    qi, pj = _local_maxima(plane, config.threshold, config.neighbourhood)
    rep, size = cluster_plateaux(plane, qi, pj, config, cand_map)
    qi, pj = qi[rep], pj[rep]
    return qi, pj, plane[qi, pj].astype(np.uint8), size
