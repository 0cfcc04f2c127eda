"""A row's local maxima and the points of each, for the fill (acts_hough.hough.fill).

Row c's maxima are found once rows c - w .. c + w are counted: a bin reaching the
threshold that equals the largest count of its (2w + 1)^2 window, tested for the whole
row at once. Their points are then collected layer by layer: the bin's layer mask
(kept by the fill for the rows still open) names its layers, and a layer index (the
slice's points counting-sorted by layer and by the group of bins their curve reaches
at one q/pT sample, rebuilt every ROWS_PER_INDEX rows) gives the few points of each
layer that can reach the bin; each is tested against the bin with the fill's own
spans. A maximum's points come out grouped by maximum, in point order, as CSR.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.hough.bits import lowest_bit
from acts_hough.hough.buffers import room, sort_run
from acts_hough.hough.plane import NO_BIN, _curve_offset


@numba.njit(inline="always")
def row_neighbour_max(row, out):
    """Each bin's largest count among itself and its two phi neighbours (phi wraps):
    the row's part of the 3 x 3 window maximum, once per row."""
    n = np.uint64(len(row))
    one = np.uint64(1)
    for j in range(one, n - one):
        a = row[j - one]
        b = row[j]
        d = row[j + one]
        a = a if a > b else b
        out[j] = a if a > d else d
    out[0] = max(row[n - one], row[0], row[one])
    out[n - one] = max(row[n - np.uint64(2)], row[n - one], row[0])


@numba.njit(inline="always")
def _row_maxima(plane, c, threshold, w, cand_q, cand_p, n_cand, wrapped, window_max, neighbour_max):
    """Append row c's local maxima to the candidates (room for n_phi of them is
    there).

    A bin is a maximum when it reaches the threshold and equals the largest count
    of its (2w + 1)^2 window (phi wraps, rows beyond the plane count 0): the same
    test as is_local_max, but as whole-row maxima that vectorize (unsigned indices:
    numba's wrap-around of negative ones would stop that). ``wrapped`` and
    ``window_max`` are scratch rows of n_phi + 2w and n_phi bins; for w = 1,
    ``neighbour_max`` holds row_neighbour_max of the last three rows (row i at i % 3).
    """
    n_qpt, n_phi_signed = plane.shape
    n_phi = np.uint64(n_phi_signed)
    uw = np.uint64(w)
    for j in range(n_phi):
        window_max[j] = 0
    if w == 1:
        for ii in range(max(c - 1, 0), min(c + 1, n_qpt - 1) + 1):
            h = neighbour_max[ii % 3]
            for j in range(n_phi):
                a = h[j]
                m = window_max[j]
                window_max[j] = a if a > m else m
        return _flagged_maxima(plane[c], c, threshold, cand_q, cand_p, n_cand, window_max)
    for ii in range(max(c - w, 0), min(c + w, n_qpt - 1) + 1):
        row = plane[ii]
        for j in range(uw):
            wrapped[j] = row[n_phi - uw + j]
            wrapped[uw + n_phi + j] = row[j]
        for j in range(n_phi):
            wrapped[uw + j] = row[j]
        for j in range(n_phi):
            m = window_max[j]
            for d in range(np.uint64(2) * uw + np.uint64(1)):
                v = wrapped[j + d]
                m = v if v > m else m
            window_max[j] = m
    return _flagged_maxima(plane[c], c, threshold, cand_q, cand_p, n_cand, window_max)


@numba.njit(inline="always")
def _flagged_maxima(row, c, threshold, cand_q, cand_p, n_cand, window_max):
    """Append the bins of ``row`` (row c) that reach the threshold and their window's
    maximum (``window_max``, turned into flags) to the candidates."""
    n_phi = np.uint64(len(row))
    thr = np.uint8(min(threshold, 255))
    for j in range(n_phi):  # now a flag: the bin is a maximum
        v = row[j]
        window_max[j] = np.uint8(v >= thr) & np.uint8(v >= window_max[j])
    n_words = n_phi >> np.uint64(3)
    words = window_max[: n_words * np.uint64(8)].view(np.uint64)
    for t in range(n_words):
        if words[t] == 0:
            continue
        for j in range(t * np.uint64(8), t * np.uint64(8) + np.uint64(8)):
            if window_max[j]:
                cand_q[n_cand] = c
                cand_p[n_cand] = j
                n_cand += 1
    for j in range(n_words * np.uint64(8), n_phi):
        if window_max[j]:
            cand_q[n_cand] = c
            cand_p[n_cand] = j
            n_cand += 1
    return n_cand


#: phi bins per group of the layer index (layer_index): a group holds ~1 point of a layer
BUCKET_SHIFT = 3
#: q/pT rows that share one layer index: the index sorts points by their curve's bin at
#: one q/pT sample near the block's start, and a point's bin drifts from it by r A dq
#: over the block (more rows: fewer rebuilds, wider windows)
ROWS_PER_INDEX = 16


@numba.njit(inline="always")
def layer_ranks(bit, r_a):
    """(each point's layer as the index of its bit, the least and largest r A of each
    layer) of a slice's points."""
    n = len(bit)
    rank = np.empty(n, dtype=np.int64)
    ra_lo = np.full(64, np.inf)
    ra_hi = np.full(64, -np.inf)
    for p in range(n):
        k = lowest_bit(np.uint64(bit[p]))
        rank[p] = k
        ra_lo[k] = min(ra_lo[k], r_a[p])
        ra_hi[k] = max(ra_hi[k], r_a[p])
    return rank, ra_lo, ra_hi


@numba.njit(inline="always")
def _key_group(phi, ra, q_ref, exact, inv_dphi, pad, n_groups):
    """The group of padded phi bins the curve of (phi, r A) reaches at ``q_ref``, clamped
    to the index."""
    off = _curve_offset(min(max(ra * q_ref, -0.999999), 0.999999), exact)
    x = (phi + math.pi + off) * inv_dphi + pad
    if x <= 0.0:
        return 0
    return min(np.int64(x) >> BUCKET_SHIFT, n_groups - 1)


@numba.njit(inline="always")
def build_layer_index(bins_ref, gaps, phi, r_a, rank, n_ranks, q_ref, exact, inv_dphi, pad, n_groups, group, start,
                      order):
    """The slice's points by (layer, group of the bins their curve reaches at
    ``q_ref``), a counting sort: those of layer k and group g are
    ``order[start[k * n_groups + g]:start[k * n_groups + g + 1]]``, in point order.
    ``bins_ref`` are the fill's bins at ``q_ref`` (the curve's position, floored and
    clamped); where ``gaps`` some are NO_BIN and the position is computed here.
    ``group`` is scratch for one entry per point."""
    n = len(phi)
    last = n_groups - 1
    for b in range(n_ranks * n_groups + 1):
        start[b] = 0
    for p in range(n):
        b = bins_ref[p]
        if gaps and b == NO_BIN:
            g = _key_group(phi[p], r_a[p], q_ref, exact, inv_dphi, pad, n_groups)
        else:
            g = min(np.int64(b) >> BUCKET_SHIFT, last)
        g += rank[p] * n_groups
        group[p] = g
        start[g + 1] += 1
    for b in range(n_ranks * n_groups):
        start[b + 1] += start[b]
    for p in range(n):  # start[g] moves to the end of group g, then back by one group
        g = group[p]
        order[start[g]] = p
        start[g] += 1
    for b in range(n_ranks * n_groups, 0, -1):
        start[b] = start[b - 1]
    start[0] = 0


@numba.njit(inline="always")
def _drift_bounds(ra_lo, ra_hi, q_ref, q_a, q_b, exact, inv_dphi):
    """The least and largest drift, in bins, of a layer's curves (r A in [ra_lo,
    ra_hi]) from their position at q_ref to that at q_a or q_b: asin(r A q) - asin(r A
    q_ref) is monotonic in r (with the sign of q - q_ref) and in q, so the bounds lie
    at the corners (for a layer whose curves all stay in the plane: index_windows)."""
    lo = 1.0e18
    hi = -1.0e18
    for ra in (ra_lo, ra_hi):
        ref = _curve_offset(ra * q_ref, exact)
        for q in (q_a, q_b):
            d = (_curve_offset(ra * q, exact) - ref) * inv_dphi
            lo = min(lo, d)
            hi = max(hi, d)
    return lo, hi


@numba.njit(inline="always")
def index_windows(ra_lo, ra_hi, n_ranks, q_ref, q_a, q_b, exact, ext, inv_dphi, window):
    """Per layer, the bins (at q_ref) of the curves that may cover padded bin J of the
    row between samples q_a and q_b: J + window[0, k] .. J + window[1, k].

    A point's span is its bins at q_a and q_b (floor of its position) widened by
    ``ext``: covering J needs a position >= J - ext and one < J + ext + 1; its
    position at q_ref is that minus the drift, its bin there the floor of that, and a
    bin more each side absorbs the rounding of either computation (the test on the
    spans themselves is exact: the window only has to hold every point that passes).
    """
    reach = max(abs(q_ref), abs(q_a), abs(q_b))
    for k in range(n_ranks):
        if ra_lo[k] > ra_hi[k]:
            continue
        if exact and ra_hi[k] * reach >= 0.999999:
            # some curves of the layer leave the plane at one of the samples: clamped,
            # the drift is no longer monotonic in r, so the whole layer is read (a strong
            # field or a low pT range; the ODD's layers never reach it at 2 T)
            window[0, k] = -(1 << 40)
            window[1, k] = 1 << 40
            continue
        lo, hi = _drift_bounds(ra_lo[k], ra_hi[k], q_ref, q_a, q_b, exact, inv_dphi)
        window[0, k] = np.int64(math.floor(-ext - hi - 1.0))
        window[1, k] = np.int64(math.floor(ext + 2.0 - lo))


@numba.njit(inline="always")
def _collect_by_layer(first_cand, end_cand, cand_p, masks, pad, ext, lower, upper, gaps, n_groups, start, order,
                      window, source, offsets, rows, found):
    """The points of the row's maxima ``first_cand``..``end_cand - 1`` (as event rows,
    ``source``), grouped by maximum in point order: ``offsets[first_cand + 1:end_cand + 1]``
    and ``rows`` after ``offsets[first_cand]``; returns ``rows`` (grown when needed).

    A maximum's mask says which layers it holds (5-8 of a slice's 10-20); in each, the
    points of the index groups its window covers (index_windows: 1-3 points) are
    tested against the bin with the fill's own spans. A maximum thus reads a few
    points, where testing every point of the row against the row's maxima costs far
    more (one maximum for every ~50 point-rows). ``found`` is scratch for as many
    points as the slice has.
    """
    pos = offsets[first_cand]
    last_group = n_groups - 1
    for c in range(first_cand, end_cand):
        big_j = np.int64(cand_p[c]) + pad
        mask = np.uint64(masks[np.uint64(big_j)])
        m = 0
        while mask:
            k = lowest_bit(mask)
            mask &= mask - np.uint64(1)
            g_lo = min(max(big_j + window[0, k], 0) >> BUCKET_SHIFT, last_group)
            g_hi = min(max(big_j + window[1, k], 0) >> BUCKET_SHIFT, last_group)
            # unsigned: no negative-index wrap-around on these reads
            base = np.uint64(k * n_groups)
            for t in range(start[base + np.uint64(g_lo)], start[base + np.uint64(g_hi) + np.uint64(1)]):
                p = order[np.uint64(t)]
                u = np.uint64(p)
                x = lower[u]
                y = upper[u]
                # written whatever the outcome (about half of them hit, unpredictably)
                found[np.uint64(m)] = p
                # x <= y: a span's ends come ordered (fill._fill_row)
                hit = (x - ext <= big_j) & (big_j <= y + ext)
                if gaps:
                    hit = hit and x != NO_BIN and y != NO_BIN
                m += hit
        # in point order: layers come in point order, each layer's groups one after the
        # other, each group in point order; only a layer's second group can be out of it
        sort_run(found, 0, m)
        rows = room(rows, pos, pos + m)
        for t in range(m):
            rows[np.uint64(pos + t)] = source[np.uint64(found[np.uint64(t)])]
        pos += m
        offsets[c + 1] = pos
    return rows
