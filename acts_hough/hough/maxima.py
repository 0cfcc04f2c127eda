"""A row's local maxima and the points of each, for the fill (acts_hough.hough.fill).

Row c's maxima are found once rows c - w .. c + w are counted: a bin reaching the
threshold that equals the largest count of its (2w + 1)^2 window, tested for the whole
row at once. Their points are then collected from the spans the fill used for row c:
each point's span is tested against the row's candidate bins without a branch on the
outcome, and the points that hit are expanded into their maxima, grouped by maximum
in point order, as CSR.
"""

from __future__ import annotations

import numba
import numpy as np

from acts_hough.hough.bits import load_word, lowest_bit, popcount
from acts_hough.hough.plane import NO_BIN


@numba.njit(inline="always")
def _row_maxima(plane, c, threshold, w, cand_q, cand_p, n_cand, cand_id, wrapped, window_max):
    """Append row c's local maxima to the candidates (room for n_phi of them is
    there); cand_id: their index per bin.

    A bin is a maximum when it reaches the threshold and equals the largest count
    of its (2w + 1)^2 window (phi wraps, rows beyond the plane count 0): the same
    test as is_local_max, but as whole-row maxima that vectorize (unsigned indices:
    numba's wrap-around of negative ones would stop that). ``wrapped`` and
    ``window_max`` are scratch rows of n_phi + 2w and n_phi bins.
    """
    n_qpt, n_phi_signed = plane.shape
    n_phi = np.uint64(n_phi_signed)
    uw = np.uint64(w)
    for j in range(n_phi):
        window_max[j] = 0
    for ii in range(max(c - w, 0), min(c + w, n_qpt - 1) + 1):
        row = plane[ii]
        for j in range(uw):
            wrapped[j] = row[n_phi - uw + j]
            wrapped[uw + n_phi + j] = row[j]
        for j in range(n_phi):
            wrapped[uw + j] = row[j]
        if w == 1:
            for j in range(n_phi):
                a = wrapped[j]
                b = wrapped[j + np.uint64(1)]
                d = wrapped[j + np.uint64(2)]
                m = window_max[j]
                a = a if a > b else b
                a = a if a > d else d
                window_max[j] = a if a > m else m
        else:
            for j in range(n_phi):
                m = window_max[j]
                for d in range(np.uint64(2) * uw + np.uint64(1)):
                    v = wrapped[j + d]
                    m = v if v > m else m
                window_max[j] = m
    row = plane[c]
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
                cand_id[j] = n_cand
                n_cand += 1
    for j in range(n_words * np.uint64(8), n_phi):
        if window_max[j]:
            cand_q[n_cand] = c
            cand_p[n_cand] = j
            cand_id[j] = n_cand
            n_cand += 1
    return n_cand


@numba.njit(inline="always")
def _row_hits(lower, upper, unreachable, ext, cand_byte, pad, n_phi, hit_point, hit_bits):
    """The points whose span (the bins ``lower``, ``upper`` of their curve) covers a
    candidate bin of the row; returns (points, pairs). ``hit_point`` and ``hit_bits``
    get each such point and its span's candidates: the span's first 8 bins of the
    row's candidate bytes (``cand_byte``, 1 on a candidate) as one unaligned word,
    byte k for the span's bin k.

    A quarter of the points hit, too many and too randomly for a branch to
    predict: every point's entry is written whatever it holds, and the count of
    kept points moves on when any byte is set. A span of more than 8 bins (a strong
    field's outer layers, a large ``ext``) is kept with its bits 0 and expanded bin
    by bin.
    """
    n_hit = 0
    n_new = 0
    for p in range(len(lower)):
        a = lower[p]
        b = upper[p]
        if unreachable and (a == NO_BIN or b == NO_BIN):
            continue
        jlo = max(min(a, b) - ext - pad, 0)
        jhi = min(max(a, b) + ext - pad, n_phi - 1)
        if jlo > jhi:
            continue
        t = np.uint64(n_hit)
        hit_point[t] = p
        extra = jhi - jlo
        if extra < 8:
            bits = load_word(cand_byte, np.uint64(jlo)) & (~np.uint64(0) >> np.uint64(56 - 8 * extra))
            hit_bits[t] = bits
            n_hit += bits != 0
            n_new += popcount(bits)
        else:
            wide = 0
            for j in range(jlo, jhi + 1):
                wide += cand_byte[np.uint64(j)]
            hit_bits[t] = 0
            n_hit += wide != 0
            n_new += wide
    return n_hit, n_new


@numba.njit(inline="always")
def _expand_hits(n_hit, hit_point, hit_bits, lower, upper, ext, pad, n_phi, source, cand_id, first, end, offsets,
                 rows):
    """The points of the row's maxima ``first``..``end - 1``, grouped by maximum in
    point order: ``offsets[first + 1:end + 1]`` and their ``rows`` after
    ``offsets[first]`` (a counting sort of the kept points' candidate bytes).

    Flat loops over plain arrays: a helper taking the arrays (or a tuple of them)
    costs numba reference counting per call, several times the work itself.
    """
    for k in range(first + 1, end + 1):
        offsets[k] = 0
    for place in range(2):
        if place:
            for k in range(first + 1, end + 1):
                offsets[k] += offsets[k - 1]
            # offsets[k] is now the end of maximum k - 1: its points go from its start on
            for k in range(end, first, -1):
                offsets[k] = offsets[k - 1]
        for t in range(n_hit):
            u = np.uint64(t)
            p = hit_point[u]
            bits = hit_bits[u]
            jlo = max(min(lower[p], upper[p]) - ext - pad, 0)
            if bits == 0:  # a wide span: bin by bin
                for j in range(jlo, min(max(lower[p], upper[p]) + ext - pad, n_phi - 1) + 1):
                    k = cand_id[np.uint64(j)]
                    if k >= 0:
                        if place:
                            rows[np.uint64(offsets[k + 1])] = source[p]
                        offsets[k + 1] += 1
                continue
            while bits:
                k = np.uint64(cand_id[np.uint64(jlo + (lowest_bit(bits) >> 3))]) + np.uint64(1)
                if place:
                    rows[np.uint64(offsets[k])] = source[p]
                offsets[k] += 1
                bits &= bits - np.uint64(1)
