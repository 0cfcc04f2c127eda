"""The fill: one pass over a slice's points that fills its plane, counting distinct
layers per bin, and collects the points of the plane's local maxima.

Rasterization: in every q/pT column the point fills *all* phi bins between the
curve's values at the column's lower and upper q/pT edges (plus an optional
+-k bins), so no point is lost to the discretisation, whatever the column width.
Each bin counts distinct layers: points are processed sorted by layer and a bin
is incremented only when its stamp (the last layer that counted in it) differs
from the current point's layer.

The plane does not store per-bin lists of points, which would cost
N_points x 256 entries: the pass collects the points of each local maximum from
the spans it has just filled (acts_hough.hough.reference recovers the points of
any bins by a search per layer, the reference the tests compare this with).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.hough.plane import AccumulatorConfig, _curve_position, _qpt_samples
from acts_hough.hough.plateaux import is_local_max


@numba.njit(nogil=True, cache=True)
def _row_positions(phi, r_a, qpt, exact, inv_dphi, pad, out):
    """_curve_position for all points, branch-free when every |r A q/pT| < 0.6.

    The series branch of _curve_offset is then always taken; writing it without
    the branch lets LLVM vectorize the loop. The arithmetic is the same
    expression, so the positions are bit-identical to _curve_position's.
    """
    x_max = 0.0
    for p in range(len(r_a)):
        x_max = max(x_max, abs(r_a[p] * qpt))
    if exact and x_max < 0.6:
        for p in range(len(phi)):
            x = r_a[p] * qpt
            x2 = x * x
            off = x * (
                1.0
                + x2
                * (
                    1.0 / 6.0
                    + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))
                )
            )
            out[p] = (phi[p] + math.pi + off) * inv_dphi + pad
    else:
        for p in range(len(phi)):
            out[p] = _curve_position(phi[p], r_a[p], qpt, exact, inv_dphi, pad)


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


def _wrap_padding(config, r_max):
    """Pad width (bins) and the points to copy across +-pi so that no kernel wraps.

    A point's curve moves at most asin(r_max A qpt_max) away from phi_s. Points that
    close to +-pi get a copy 2 pi away; the plane is filled over
    [-pi - pad, pi + pad) without any wrap-around, and its central n_phi bins are
    then exactly the wrapped plane: every point reaches a given bin through one
    copy only, so layer counts stay distinct.
    """
    x = min(r_max * config.curvature_constant * config.qpt_max, 0.999999)
    reach = math.asin(x) if config.exact else x
    pad = int(math.ceil(reach / config.phi_bin_width)) + config.phi_extension + 2
    return pad, pad * config.phi_bin_width


def _with_wrap_copies(phi, r, layer, config):
    """Points plus their copies across +-pi; ``source`` maps each back to its row.

    Only points whose own curve reaches the boundary are copied (the reach grows
    with r), far fewer than with the largest reach for all.
    """
    r_max = float(r.max()) if len(r) else 0.0
    pad, _ = _wrap_padding(config, r_max)
    x = np.minimum(r * (config.curvature_constant * config.qpt_max), 0.999999)
    reach = (np.arcsin(x) if config.exact else x) + (config.phi_extension + 2) * config.phi_bin_width
    hi = np.flatnonzero(phi > math.pi - reach)
    lo = np.flatnonzero(phi < -math.pi + reach)
    source = np.concatenate([np.arange(len(phi)), hi, lo])
    shift = np.concatenate([np.zeros(len(phi)), np.full(len(hi), -2.0 * math.pi), np.full(len(lo), 2.0 * math.pi)])
    return phi[source] + shift, r[source], layer[source], source, pad


#: Bins of a span updated without a loop in the fill (see _fill_kernel).
UNROLL = 3


@numba.njit(inline="always")
def _fill_row(row, stamp, lower, upper, layer, ext, width, span_lo, span_hi):
    """Fill one row; keep each point's span (jlo > jhi: none) for the maxima's points."""
    stamp[:] = -1
    for p in range(len(layer)):
        tag = layer[p]
        jlo, jhi = _span(lower[p], upper[p], ext, width)
        span_lo[p] = jlo
        span_hi[p] = jhi
        if jlo > jhi:
            continue
        # Points come sorted by layer, so a bin counts once per layer: the stamp
        # makes a repeated update a no-op. That also lets the first UNROLL bins
        # be updated unconditionally (clamped to jhi), which removes the
        # mispredicted short loop of the common narrow spans.
        for t in range(UNROLL):
            j = min(jlo + t, jhi)
            row[j] += stamp[j] != tag
            stamp[j] = tag
        for j in range(jlo + UNROLL, jhi + 1):
            row[j] += stamp[j] != tag
            stamp[j] = tag


@numba.njit(nogil=True, cache=True)
def _fill_kernel(phi, r, layer, source, qpt_samples, curvature, exact, ext, centre, pad,
                 threshold, w, plane):
    """Fill the padded plane row by row; with threshold > 0 also find its maxima.

    One q/pT row at a time (the paper's "one kernel per q/pT column"): the row,
    its layer stamps and the points' positions stream through L1 cache. Row c's
    local maxima are known once row c + w is filled; its points are then
    collected from the spans the fill used (kept for the last w + 1 rows), so
    the points of a maximum are exactly those counted in it, at the cost of one
    sweep per row instead of one search per peak.
    """
    n_qpt, width = plane.shape
    n_phi = width - 2 * pad
    n = len(phi)
    inv_dphi = n_phi / (2.0 * math.pi)
    r_a = r * curvature
    ring = w + 1
    lower = np.empty(n)
    upper = np.empty(n)
    span_lo = np.empty((ring, n), dtype=np.int32)
    span_hi = np.empty((ring, n), dtype=np.int32)
    stamp = np.empty(width, dtype=np.int16)
    cand_id = np.full(width, -1, dtype=np.int64)
    bits = np.zeros((width + 63) // 64, dtype=np.uint64)
    cand_q = np.empty(1024, dtype=np.int32)
    cand_p = np.empty(1024, dtype=np.int32)
    n_cand = 0
    pair_c = np.empty(4096, dtype=np.int64)
    pair_p = np.empty(4096, dtype=np.int64)
    n_pairs = 0
    if not centre:
        _row_positions(phi, r_a, qpt_samples[0], exact, inv_dphi, pad, lower)
    for i in range(n_qpt + w):
        if i < n_qpt:
            _row_positions(phi, r_a, qpt_samples[i if centre else i + 1], exact, inv_dphi, pad, upper)
            if centre:
                lower[:] = upper
            _fill_row(plane[i], stamp, lower, upper, layer, ext, width, span_lo[i % ring], span_hi[i % ring])
            lower, upper = upper, lower
        c = i - w
        if threshold <= 0 or c < 0:
            continue
        first = n_cand
        cand_q, cand_p, n_cand = _row_maxima(plane, c, threshold, w, pad, cand_q, cand_p, n_cand, cand_id)
        if n_cand == first:
            continue
        for k in range(first, n_cand):
            j = cand_p[k] + pad
            bits[j >> 6] |= np.uint64(1) << np.uint64(j & 63)
        pair_c, pair_p, n_pairs = _collect_row(
            span_lo[c % ring], span_hi[c % ring], bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs
        )
        for k in range(first, n_cand):
            j = cand_p[k] + pad
            cand_id[j] = -1
            bits[j >> 6] = np.uint64(0)
    offsets, rows = _group_pairs(pair_c, pair_p, n_pairs, n_cand)
    return cand_q[:n_cand].copy(), cand_p[:n_cand].copy(), offsets, rows


@numba.njit(inline="always")
def _row_maxima(plane, c, threshold, w, pad, cand_q, cand_p, n_cand, cand_id):
    """Append row c's local maxima to the candidates (cand_id: their index per bin)."""
    n_phi = plane.shape[1] - 2 * pad
    row = plane[c]
    # room for the row's maxima (at most one in two bins) before the scan: no
    # reallocation inside it (see _collect_row)
    if n_cand + n_phi // 2 + 1 > len(cand_q):
        cand_q = _grown(cand_q, n_cand, n_cand + n_phi // 2 + 1)
        cand_p = _grown(cand_p, n_cand, n_cand + n_phi // 2 + 1)
    for j in range(pad, pad + n_phi):
        if row[j] < threshold or not is_local_max(plane, c, j, w, pad, n_phi):
            continue
        cand_q[n_cand] = c
        cand_p[n_cand] = j - pad
        cand_id[j] = n_cand
        n_cand += 1
    return cand_q, cand_p, n_cand


@numba.njit(inline="always")
def _group_pairs(pair_c, pair_p, n_pairs, n_cand):
    """The (candidate, point) pairs as CSR per candidate."""
    # pairs come candidate-ordered within a row and rows in order: already grouped
    offsets = np.zeros(n_cand + 1, dtype=np.int64)
    for k in range(n_pairs):
        offsets[pair_c[k] + 1] += 1
    for k in range(n_cand):
        offsets[k + 1] += offsets[k]
    fill = offsets[:-1].copy()
    rows = np.empty(n_pairs, dtype=np.int64)
    for k in range(n_pairs):
        rows[fill[pair_c[k]]] = pair_p[k]
        fill[pair_c[k]] += 1
    return offsets, rows


@numba.njit(nogil=True, cache=True)
def _collect_row(row_lo, row_hi, bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs):
    """Append (candidate, point) for every point whose span covers a candidate bin.

    The pair buffers grow before the loop, to the row's total span: an array that
    may be reallocated inside the loop costs numba reference counting on every
    append.
    """
    need = n_pairs
    for p in range(len(row_lo)):
        need += max(min(row_hi[p], pad + n_phi - 1) - max(row_lo[p], pad) + 1, 0)
    if need > len(pair_c):
        size = max(need, 2 * len(pair_c))
        grown_c = np.empty(size, dtype=pair_c.dtype)
        grown_p = np.empty(size, dtype=pair_p.dtype)
        grown_c[:n_pairs] = pair_c[:n_pairs]
        grown_p[:n_pairs] = pair_p[:n_pairs]
        pair_c, pair_p = grown_c, grown_p
    n_pairs = _collect_row_into(row_lo, row_hi, bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs)
    return pair_c, pair_p, n_pairs


@numba.njit(nogil=True, cache=True)
def _collect_row_into(row_lo, row_hi, bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs):
    for p in range(len(row_lo)):
        jlo = max(row_lo[p], pad)
        jhi = min(row_hi[p], pad + n_phi - 1)
        if jlo > jhi or not _any_bit(bits, jlo, jhi):  # the common case, from L1
            continue
        for j in range(jlo, jhi + 1):
            k = cand_id[j]
            if k >= 0:
                pair_c[n_pairs] = k
                pair_p[n_pairs] = source[p]
                n_pairs += 1
    return n_pairs


@numba.njit(inline="always")
def _any_bit(bits, jlo, jhi):
    """Is any bit in [jlo, jhi] set?"""
    w0 = jlo >> 6
    w1 = jhi >> 6
    lo_mask = ~np.uint64(0) << np.uint64(jlo & 63)
    hi_mask = ~np.uint64(0) >> np.uint64(63 - (jhi & 63))
    if w0 == w1:
        return (bits[w0] & lo_mask & hi_mask) != 0
    if bits[w0] & lo_mask or bits[w1] & hi_mask:
        return True
    for w in range(w0 + 1, w1):
        if bits[w]:
            return True
    return False


@numba.njit(inline="always")
def _grown(a, n, at_least=0):
    b = np.empty(max(2 * len(a), at_least), dtype=a.dtype)
    b[:n] = a[:n]
    return b


def curve_arguments(qpt_edges, config: AccumulatorConfig) -> tuple:
    """How the kernels draw the curves: (q/pT samples, A, exact form, extra phi bins,
    centre-only), in their argument order."""
    return (_qpt_samples(qpt_edges, config), config.curvature_constant, config.exact, config.phi_extension,
            config.line_mode == "centre")


def _run_fill(phi, r, layer, qpt_edges, config, threshold=0, neighbourhood=1):
    phi = np.asarray(phi, dtype=np.float64)
    r = np.asarray(r, dtype=np.float64)
    layer = np.asarray(layer, dtype=np.int64)
    n_qpt = len(qpt_edges) - 1
    if len(phi) == 0:
        empty = np.zeros(0, np.int32)
        return np.zeros((n_qpt, config.n_phi), np.uint8), empty, empty, np.zeros(1, np.int64), np.zeros(0, np.int64)
    phi, r, layer, source, pad = _with_wrap_copies(phi, r, layer, config)
    order = np.argsort(layer, kind="stable")
    padded = np.zeros((n_qpt, config.n_phi + 2 * pad), dtype=np.uint8)
    qi, pj, offsets, rows = _fill_kernel(
        np.ascontiguousarray(phi[order]),
        np.ascontiguousarray(r[order]),
        np.ascontiguousarray(layer[order]),
        np.ascontiguousarray(source[order]),
        *curve_arguments(qpt_edges, config),
        pad,
        threshold,
        neighbourhood,
        padded,
    )
    return np.ascontiguousarray(padded[:, pad : pad + config.n_phi]), qi, pj, offsets, rows


def fill_and_find_maxima(phi, r, layer, qpt_edges, config: AccumulatorConfig, threshold: int,
                         neighbourhood: int = 1):
    """The plane, its local maxima above ``threshold`` and the points of each, in one pass.

    Returns (plane, qpt_bin, phi_bin, offsets, rows): the same maxima as
    ``acts_hough.hough.reference.find_peaks`` on the plane (scan order) and, as CSR, the rows of
    ``phi``/``r``/``layer`` whose curves fill each of them (grouped by layer).
    """
    if threshold < 1:
        raise ValueError("threshold must be >= 1")
    return _run_fill(phi, r, layer, qpt_edges, config, threshold, neighbourhood)
