"""The cot(theta) cleaning of a peak's points (numba kernels; the seed stage and its
wrappers in acts_hough.hough.seeds call them).

For a track from the beam line all pairs of its points share the polar angle
theta_ij of the segment (s_j - s_i, z_j - z_i), cot(theta_ij) = dz/ds, where s is
the transverse arc length at the peak's curvature (z is linear in s; in r only for
stiff tracks). The majority direction is the densest value of the pair directions
(pairs of points on different layers), found with a histogram: it belongs to the
track even when strays make half of the pairs, where a median would fall between
the two. A pair agrees when its angle to it is within ``theta_tolerance +
position_uncertainty_mm / distance_ij`` (an angular budget for scattering, which may
grow with |q/pT|, plus the angular error of two points ``distance_ij`` apart),
tested as |sin| through a cross product. The point that agrees with the smallest
fraction of its pairs is removed while that fraction is below one half, one point
at a time, so that a bin shared by two tracks keeps the majority track whole.
Comparing directions rather than cot values keeps one tolerance valid from the
barrel (theta ~ pi/2) to the forward disks.

Points marked coarse in z (a strip kept at its centre) or in r (an end-cap strip
pair's crossing, whose r assumes the track's phi the same on the module's two sides)
do not vote for the direction when three or more precise pairs exist, and agree
within their z or r range (``PointColumns.coarse``: COARSE_Z, COARSE_R).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.edm import COARSE_R, COARSE_Z
from acts_hough.hough.plane import _curve_offset

#: bin width of the pseudo-angle histogram that finds the majority direction
#: (pseudo-angles span [-1, 1]; a width w is 0.5 w to w rad)
REF_WIDTH = 0.01


#: bins of that histogram (the last two beyond +1, where a value of exactly 1 lands)
N_DIRECTION_BINS = int(2.0 / REF_WIDTH) + 3


@numba.njit(inline="always")
def _direction_histogram():
    return np.zeros(N_DIRECTION_BINS, dtype=np.int64)


@numba.njit(inline="always")
def cleaning_scratch(m_max, n_layer_marks):
    """The buffers of one cleaning, sized for peaks of up to ``m_max`` points:
    (bad, quality, agree, others, alive, pairs (5, n_pairs), pair_ends (3, n_pairs: the
    two points and the direction's histogram bin), layer_mark, hist)."""
    npair = max(m_max * (m_max - 1) // 2, 1)
    return (np.zeros(m_max, dtype=np.bool_), np.empty(m_max), np.empty(m_max, np.int64),
            np.empty(m_max, np.int64), np.empty(m_max, np.int64), np.empty((5, npair)),
            np.empty((3, npair), np.int64), np.zeros(n_layer_marks, np.int64), _direction_histogram())


@numba.njit(inline="always")
def insertion_sort_by(idx, n, key):
    """Sort idx[:n] in place by key[idx] (stable); seeds are short, so this wins."""
    for a in range(1, n):
        v = idx[a]
        kv = key[v]
        b = a - 1
        while b >= 0 and key[idx[b]] > kv:
            idx[b + 1] = idx[b]
            b -= 1
        idx[b + 1] = v


@numba.njit(inline="always")
def _direction_bin(value, width, nb):
    """The histogram bin of a pseudo-angle in [-1, 1] (of ``nb`` bins of ``width``)."""
    return min(int((value + 1.0) / width), nb - 2)


@numba.njit(inline="always")
def _densest_of(values, bins, n, hist, width, n_coarse_z, n_coarse_r, only_precise):
    """Mean of values[:n] (in [-1, 1]) in the densest pair of adjacent histogram
    bins of ``width``: the majority direction, however few the pairs that make it.
    A histogram, not a sort: O(n) per call. ``bins[:n]``: each value's bin
    (_direction_bin, computed with the value). ``hist`` (2 / width + 2 counts) comes in
    and goes out zeroed; only the bins in use are scanned and cleared.
    With ``only_precise`` the pairs with a coarse point (``n_coarse_z``, ``n_coarse_r``) do not vote."""
    nb = len(hist)
    first = nb
    last = -1
    for a in range(n):
        if only_precise and n_coarse_z[a] + n_coarse_r[a] > 0:
            continue
        b = bins[a]
        hist[np.uint64(b)] += 1  # unsigned: no negative-index wrap-around
        first = min(first, b)
        last = max(last, b)
    best = first
    for i in range(first + 1, last + 1):
        if hist[i] + hist[i + 1] > hist[best] + hist[best + 1]:
            best = i
    for i in range(first, last + 1):  # a loop: numba writes a slice element by element anyway
        hist[i] = 0
    lo = best * width - 1.0
    hi = lo + 2.0 * width
    total = 0.0
    count = 0
    for a in range(n):
        if only_precise and n_coarse_z[a] + n_coarse_r[a] > 0:
            continue
        # the bin it was counted in, not lo <= v < hi: a value within rounding of a
        # bin edge must land where it was counted
        b = bins[a]
        if b == best or b == best + 1:
            total += values[a]
            count += 1
    return total / count if count else 0.5 * (lo + hi)


@numba.njit(inline="always")
def _alive_points(rows, n, layer, bad, alive, layer_mark):
    """alive[:m] = the points not yet removed; returns (m, their distinct layers)."""
    m = 0
    n_layers = 0
    tag = layer_mark[-1] + 1  # the last entry holds the running tag
    for a in range(n):
        if not bad[a]:
            alive[m] = a
            m += 1
            lay = np.uint64(layer[np.uint64(rows[a])])  # unsigned: no wrap-around
            if layer_mark[lay] != tag:
                layer_mark[lay] = tag
                n_layers += 1
    layer_mark[-1] = tag
    return m, n_layers


@numba.njit(inline="always")
def _pair_directions(r, z, layer, coarse, rows, alive, m, pairs, pair_ends):
    """The pairs of alive points on different layers, as pseudo-angles
    t = dz / (|dr| + |dz|) (monotonic in theta and free of trig), with their coarse-z
    and coarse-r points; returns (pairs, pairs without a coarse point)."""
    theta, dr, dz, n_coarse_z, n_coarse_r = pairs[0], pairs[1], pairs[2], pairs[3], pairs[4]
    k = 0
    n_precise = 0
    for a in range(m):
        # unsigned: no negative-index wrap-around on the gathers
        pa = np.uint64(rows[np.uint64(alive[a])])
        la = layer[pa]
        for b in range(a + 1, m):
            pb = np.uint64(rows[np.uint64(alive[b])])
            if la == layer[pb]:
                continue
            pair_ends[0, k] = a
            pair_ends[1, k] = b
            dr[k] = abs(r[pb] - r[pa])
            dz[k] = z[pb] - z[pa]
            theta[k] = dz[k] / max(dr[k] + abs(dz[k]), 1e-12)
            pair_ends[2, k] = _direction_bin(theta[k], REF_WIDTH, N_DIRECTION_BINS)
            n_coarse_z[k] = (coarse[pa] == COARSE_Z) + (coarse[pb] == COARSE_Z)
            n_coarse_r[k] = (coarse[pa] == COARSE_R) + (coarse[pb] == COARSE_R)
            if n_coarse_z[k] + n_coarse_r[k] == 0:
                n_precise += 1
            k += 1
    return k, n_precise


@numba.njit(inline="always")
def _count_agreement(k, m, pairs, pair_ends, t_ref, theta_tol, sigma, coarse_z, coarse_r, agree, others):
    """agree[:m], others[:m]: per alive point, its pairs along the direction t_ref and all its pairs."""
    dr, dz, n_coarse_z, n_coarse_r = pairs[1], pairs[2], pairs[3], pairs[4]
    ref_r = 1.0 - abs(t_ref)
    norm = math.sqrt(ref_r * ref_r + t_ref * t_ref)
    ref_r /= norm
    ref_z = t_ref / norm
    agree[:m] = 0
    others[:m] = 0
    for q in range(k):
        # |sin(angle to the reference)| * distance within theta_tol * distance + sigma
        cross = dr[q] * ref_z - dz[q] * ref_r
        a = np.uint64(pair_ends[0, q])
        b = np.uint64(pair_ends[1, q])
        others[a] += 1
        others[b] += 1
        # a coarse z moves the pair across the reference by up to coarse_z * sin(theta),
        # a coarse r by up to coarse_r * |cos(theta)|
        tol = (theta_tol * math.sqrt(dr[q] * dr[q] + dz[q] * dz[q]) + sigma
               + n_coarse_z[q] * coarse_z * abs(ref_r) + n_coarse_r[q] * coarse_r * abs(ref_z))
        if abs(cross) <= tol:
            agree[a] += 1
            agree[b] += 1


@numba.njit(inline="always")
def outliers_into(r, z, layer, coarse, rows, n, tolerances, min_layers, scratch):
    """Flag outliers among rows[:n] in ``bad[:n]`` of ``scratch``; its ``quality[:n]``:
    each point's agreeing fraction. ``tolerances``: (theta, position sigma, coarse z, coarse r).

    Only pairs on different layers count (two points of one layer say nothing
    about a direction). The worst point goes first, one at a time, until every
    point agrees with at least half of its pairs: a peak shared by two tracks
    loses the minority one point at a time instead of both at once.

    Inlined into its callers: called once per peak, a compiled call of its own paid
    the reference counts of its dozen array arguments on every peak.
    """
    theta_tol, sigma, coarse_z, coarse_r = tolerances
    bad, quality, agree, others, alive, pairs, pair_ends, layer_mark, hist = scratch
    bad[:n] = False
    quality[:n] = 1.0
    while True:
        m, n_layers = _alive_points(rows, n, layer, bad, alive, layer_mark)
        if m < 3 or n_layers < min_layers:  # no seed can come out any more
            return
        k, n_precise = _pair_directions(r, z, layer, coarse, rows, alive, m, pairs, pair_ends)
        if k == 0:
            return
        # the direction comes from the precise points when three or more pairs of them exist
        t_ref = _densest_of(pairs[0], pair_ends[2], k, hist, REF_WIDTH, pairs[3], pairs[4], n_precise >= 3)
        _count_agreement(k, m, pairs, pair_ends, t_ref, theta_tol, sigma, coarse_z, coarse_r, agree, others)
        worst = -1
        worst_q = 2.0
        for a in range(m):
            q = agree[a] / others[a] if others[a] else 1.0
            quality[alive[a]] = q
            if q < worst_q:
                worst_q = q
                worst = a
        if worst_q >= 0.5:
            return
        bad[alive[worst]] = True
        # points that agree with almost none of their pairs go in the same round:
        # they cannot be the majority, and fake peaks have many of them
        for a in range(m):
            if quality[alive[a]] < 0.2:
                bad[alive[a]] = True


@numba.njit(inline="always")
def arc_lengths(rows, m, r, curvature, abs_qpt, exact, path):
    """path[rows[:m]]: the transverse arc length s of each point at the peak's curvature.

    z is linear in s, not in r: s = 2R asin(r / 2R) with r / 2R = r * curvature * |q/pT|;
    for a soft track the outer segments turn against the inner ones by more than the
    tolerance when r stands in for s.
    """
    for a in range(m):
        q = rows[a]
        x = min(r[q] * curvature * abs_qpt, 0.999999)
        path[q] = r[q] * _curve_offset(x, exact) / x if exact and x > 0.0 else r[q]


@numba.njit(cache=True)
def seed_outliers(r, z, layer, tolerances):
    """Outlier flags of one seed's points (r, z) taken as they are (no arc length)."""
    n = len(r)
    scratch = cleaning_scratch(n, (layer.max() if n else 0) + 2)
    # min_layers an int64, not the literal 0: the engine's compiled outliers_into serves
    outliers_into(r, z, layer, np.zeros(n, np.uint8), np.arange(n), n, tolerances, np.int64(0), scratch)
    return scratch[0]


@numba.njit(cache=True)
def peak_outliers_kernel(rows, layer, r, z, coarse, curvature, abs_qpt, exact, tolerances, min_layers):
    """(rows innermost first, outlier flags) of one peak's points, cleaned at its curvature."""
    m = len(rows)
    buf = rows.copy()
    insertion_sort_by(buf, m, r)
    path = np.empty(len(r))
    arc_lengths(buf, m, r, curvature, abs_qpt, exact, path)
    scratch = cleaning_scratch(m, (layer.max() if len(layer) else 0) + 2)
    outliers_into(path, z, layer, coarse, buf, m, tolerances, min_layers, scratch)
    return buf, scratch[0]
