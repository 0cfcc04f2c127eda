"""Seeds from peaks: cot(theta) cleaning, one point per layer, innermost first.

cot(theta) cleaning comes first, on all the points of the peak bin: for a track
from the beam line all pairs of its points share the polar angle theta_ij of the
segment (s_j - s_i, z_j - z_i), cot(theta_ij) = dz/ds, where s is the transverse
arc length at the peak's curvature (z is linear in s; in r only for stiff
tracks: a 1 GeV track in 2 T bends its r-z line by up to 0.02 rad). The majority
direction is the densest value of the pair directions (pairs of points on
different layers), found with a histogram: it belongs to the track even when
strays make half of the pairs, where a median would fall between the two. A pair
agrees when its angle to it is within ``theta_tolerance + position_uncertainty_mm
/ distance_ij`` (an angular budget for scattering, which may grow with |q/pT| by
``scattering_tolerance``, plus the angular error of two points ``distance_ij``
apart), tested as |sin| through a cross product. The point that agrees with the
smallest fraction of its pairs is removed while that fraction is below one half,
one point at a time, so that a bin shared by two tracks keeps the majority track
whole. Comparing directions rather than cot values keeps one tolerance valid from
the barrel (theta ~ pi/2) to the forward disks.

On ttbar PU200 (ODD replica, 4 training events) the densest direction, the arc
length and a 1.5 mrad tolerance keep a seed for 99.05% of the reconstructable
particles (the median and 5 mrad in r: 98.7%) from fewer peaks (5.1k per event
instead of 6.7k, 17% of them fake instead of 36%); 2 mrad keeps 99.13% with 21%
fake. The tighter cut is the cheaper filter: it removes fakes at a smaller cost
in efficiency than the CNN behind it.

One per layer: where a layer keeps several points, the one agreeing best in r-z
is kept, then the one whose curve passes closest to the peak's phi at the peak's
q/pT. Cleaning before choosing matters: choosing first by phi alone picks the
points of other tracks in busy bins (on ttbar PU200, 2 points of pure-seed
efficiency lost).

Seeds need ``min_points`` = 4 points: a fourth consistent point removes most
random three-point coincidences (ttbar PU200 on the ODD replica: 5.3k seeds per
event instead of 32k with 3).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.edm import Seeds
from acts_hough.hough.plane import _curve_offset

#: bin width of the pseudo-angle histogram that finds the majority direction
#: (pseudo-angles span [-1, 1]; a width w is 0.5 w to w rad)
REF_WIDTH = 0.01


@numba.njit(inline="always")
def _direction_histogram():
    return np.zeros(int(2.0 / REF_WIDTH) + 3, dtype=np.int64)

#: acts.SeedContainer stores the number of points of a seed in 8 bits.
MAX_SEED_POINTS = 255


@dataclass(frozen=True)
class SeedConfig:
    one_per_layer: bool = True
    clean_cot_theta: bool = True
    theta_tolerance: float = 0.0015
    #: multiple scattering: the angular budget grows by this many rad per e/GeV of |q/pT|
    scattering_tolerance: float = 0.0
    #: how far off the z of a point marked ``SpacePoints.coarse_z`` may be (a strip
    #: kept at its centre): such points do not set the direction and agree loosely
    coarse_z_mm: float = 50.0
    position_uncertainty_mm: float = 2.0
    min_points: int = 4
    max_points: int = MAX_SEED_POINTS
    #: peaks with more points give no seed (and a warning): the cleaning's scratch
    #: and time grow as the square of a peak's points, and so many points in one
    #: bin are a hot spot or duplicated rows, not a track
    max_peak_points: int = 512

    def __post_init__(self):
        if not 3 <= self.min_points <= self.max_points <= MAX_SEED_POINTS:
            raise ValueError(f"need 3 <= min_points <= max_points <= {MAX_SEED_POINTS}")
        if self.max_peak_points < self.min_points:
            raise ValueError(f"max_peak_points must be >= min_points, got {self.max_peak_points}")


@numba.njit(inline="always")
def _insertion_sort_by(idx, n, key):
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
def _densest_of(values, n, hist, width, n_coarse, only_precise):
    """Mean of values[:n] (in [-1, 1]) in the densest pair of adjacent histogram
    bins of ``width``: the majority direction, however few the pairs that make it.
    A histogram, not a sort: O(n) per call. ``hist`` (2 / width + 2 counts) comes in
    and goes out zeroed; only the bins in use are scanned and cleared.
    With ``only_precise`` the pairs with a coarse-z point (``n_coarse`` > 0) do not vote."""
    nb = len(hist)
    first = nb
    last = -1
    for a in range(n):
        if only_precise and n_coarse[a] > 0:
            continue
        b = min(int((values[a] + 1.0) / width), nb - 2)
        hist[b] += 1
        first = min(first, b)
        last = max(last, b)
    best = first
    for i in range(first + 1, last + 1):
        if hist[i] + hist[i + 1] > hist[best] + hist[best + 1]:
            best = i
    hist[first : last + 1] = 0
    lo = best * width - 1.0
    hi = lo + 2.0 * width
    total = 0.0
    count = 0
    for a in range(n):
        if only_precise and n_coarse[a] > 0:
            continue
        # the same binning as above, not lo <= v < hi: a value within rounding of a
        # bin edge must land where it was counted
        b = min(int((values[a] + 1.0) / width), nb - 2)
        if b == best or b == best + 1:
            total += values[a]
            count += 1
    return total / count if count else 0.5 * (lo + hi)


@numba.njit(cache=True)
def _outliers_into(r, z, layer, coarse, coarse_z, rows, n, theta_tol, sigma, bad, quality, pairs, pair_ends,
                   agree, others, alive, min_layers, layer_mark, hist):
    """Flag outliers among rows[:n] in ``bad[:n]``; ``quality[:n]``: agreeing fraction.

    Only pairs on different layers count (two points of one layer say nothing
    about a direction). The worst point goes first, one at a time, until every
    point agrees with at least half of its pairs: a peak shared by two tracks
    loses the minority one point at a time instead of both at once.
    """
    # scratch: (4, n_pairs) floats and (2, n_pairs) point indices, sized by the caller;
    # coarse[row]: the point's z is known only to +-coarse_z (a strip's length)
    theta, dr, dz, n_coarse = pairs[0], pairs[1], pairs[2], pairs[3]
    pair_a, pair_b = pair_ends[0], pair_ends[1]
    bad[:n] = False
    quality[:n] = 1.0
    tag = layer_mark[-1] + 1
    while True:
        m = 0
        n_layers = 0
        tag += 1
        for a in range(n):
            if not bad[a]:
                alive[m] = a
                m += 1
                if layer_mark[layer[rows[a]]] != tag:
                    layer_mark[layer[rows[a]]] = tag
                    n_layers += 1
        layer_mark[-1] = tag
        if m < 3 or n_layers < min_layers:  # no seed can come out any more
            return
        # Pair directions as pseudo-angles t = dz / (|dr| + |dz|): monotonic in
        # theta, so their median is the median direction, and free of trig.
        k = 0
        n_precise = 0
        for a in range(m):
            pa = rows[alive[a]]
            for b in range(a + 1, m):
                pb = rows[alive[b]]
                if layer[pa] == layer[pb]:
                    continue
                pair_a[k] = a
                pair_b[k] = b
                dr[k] = abs(r[pb] - r[pa])
                dz[k] = z[pb] - z[pa]
                theta[k] = dz[k] / max(dr[k] + abs(dz[k]), 1e-12)
                n_coarse[k] = coarse[pa] + coarse[pb]
                if n_coarse[k] == 0:
                    n_precise += 1
                k += 1
        if k == 0:
            return
        # the direction comes from the precise points when three or more pairs of them exist
        t_ref = _densest_of(theta, k, hist, REF_WIDTH, n_coarse, n_precise >= 3)
        ref_r = 1.0 - abs(t_ref)
        norm = math.sqrt(ref_r * ref_r + t_ref * t_ref)
        ref_r /= norm
        ref_z = t_ref / norm
        agree[:m] = 0
        others[:m] = 0
        for q in range(k):
            # |sin(angle to the reference)| * distance within
            # theta_tol * distance + sigma (see the module docstring)
            cross = dr[q] * ref_z - dz[q] * ref_r
            a = pair_a[q]
            b = pair_b[q]
            others[a] += 1
            others[b] += 1
            # a coarse z moves the pair across the reference by up to coarse_z * sin(theta)
            tol = theta_tol * math.sqrt(dr[q] * dr[q] + dz[q] * dz[q]) + sigma + n_coarse[q] * coarse_z * abs(ref_r)
            if abs(cross) <= tol:
                agree[a] += 1
                agree[b] += 1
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


@numba.njit(cache=True)
def _outliers(r, z, layer, theta_tol, sigma):
    n = len(r)
    npair = max(n * (n - 1) // 2, 1)
    bad = np.zeros(n, dtype=np.bool_)
    _outliers_into(r, z, layer, np.zeros(n, np.uint8), 0.0, np.arange(n), n, theta_tol, sigma, bad, np.empty(n),
                   np.empty((4, npair)), np.empty((2, npair), np.int64), np.empty(n, np.int64),
                   np.empty(n, np.int64), np.empty(n, np.int64), 0,
                   np.zeros((layer.max() if n else 0) + 2, np.int64), _direction_histogram())
    return bad


@numba.njit(inline="always")
def _arc_lengths(rows, m, r, curvature, abs_qpt, exact, path):
    """path[rows[:m]]: the transverse arc length s of each point at the peak's curvature.

    z is linear in s, not in r: s = 2R asin(r / 2R) with r / 2R = r * curvature * |q/pT|.
    At 1 GeV in 2 T ds/dr reaches 1.05 at r = 1 m, which turns the outer segments of
    a track at |eta| ~ 1 by 0.02 rad against the inner ones, far beyond the tolerance.
    """
    for a in range(m):
        q = rows[a]
        x = min(r[q] * curvature * abs_qpt, 0.999999)
        path[q] = r[q] * _curve_offset(x, exact) / x if exact and x > 0.0 else r[q]


@numba.njit(cache=True)
def _peak_outliers_kernel(rows, layer, r, z, coarse, coarse_z, curvature, abs_qpt, exact, theta_tol,
                          sigma, min_layers):
    m = len(rows)
    buf = rows.copy()
    _insertion_sort_by(buf, m, r)
    path = np.empty(len(r))
    _arc_lengths(buf, m, r, curvature, abs_qpt, exact, path)
    npair = max(m * (m - 1) // 2, 1)
    bad = np.zeros(m, dtype=np.bool_)
    _outliers_into(path, z, layer, coarse, coarse_z, buf, m, theta_tol, sigma, bad, np.empty(m),
                   np.empty((4, npair)), np.empty((2, npair), np.int64), np.empty(m, np.int64),
                   np.empty(m, np.int64), np.empty(m, np.int64), min_layers,
                   np.zeros((layer.max() if len(layer) else 0) + 2, np.int64), _direction_histogram())
    return buf, bad


def peak_outliers(rows, layer, r, z, qpt: float, curvature: float, exact: bool,
                  config: SeedConfig = SeedConfig(), coarse_z=None):
    """(rows innermost first, removed by the cot(theta) cleaning) for one peak's points,
    exactly as the seed stage cleans them (for pictures and checks; the seed stage
    runs its own kernel over all peaks)."""
    rows = np.asarray(rows, np.int64)
    if len(rows) > config.max_peak_points:
        raise ValueError(f"peak has {len(rows)} points, more than max_peak_points={config.max_peak_points}")
    coarse = np.zeros(len(r), np.uint8) if coarse_z is None else np.asarray(coarse_z, np.uint8)
    return _peak_outliers_kernel(
        rows, np.asarray(layer, np.int64), np.asarray(r, np.float64), np.asarray(z, np.float64), coarse,
        float(config.coarse_z_mm), float(curvature), abs(float(qpt)), bool(exact),
        config.theta_tolerance + config.scattering_tolerance * abs(float(qpt)),
        config.position_uncertainty_mm, config.min_points if config.one_per_layer else 0)


@numba.njit(cache=True)
def _build_seeds_kernel(
    peak_offsets,
    peak_rows,
    layer,
    r,
    z,
    phi,
    coarse,
    coarse_z,
    peak_qpt,
    peak_phi,
    curvature,
    exact,
    one_per_layer,
    clean,
    theta_tol,
    scattering_tol,
    sigma,
    min_points,
    max_points,
    max_peak_points,
):
    n_peaks = len(peak_offsets) - 1
    out_offsets = np.zeros(n_peaks + 1, dtype=np.int64)
    out_rows = np.empty(len(peak_rows), dtype=np.int64)
    out_peak = np.empty(n_peaks, dtype=np.int64)
    # scratch buffers sized once for the largest peak: no allocation per peak
    m_max = 1
    for k in range(n_peaks):
        m = peak_offsets[k + 1] - peak_offsets[k]
        if m <= max_peak_points:
            m_max = max(m_max, m)
    npair = max(m_max * (m_max - 1) // 2, 1)
    buf = np.empty(m_max, dtype=np.int64)
    resid = np.empty(m_max)
    sel = np.empty(m_max, dtype=np.int64)
    bad = np.empty(m_max, dtype=np.bool_)
    quality = np.empty(m_max)
    others = np.empty(m_max, dtype=np.int64)
    pairs = np.empty((4, npair))
    pair_ends = np.empty((2, npair), dtype=np.int64)
    layer_mark = np.zeros((layer.max() if len(layer) else 0) + 2, dtype=np.int64)  # last: running tag
    agree = np.empty(m_max, dtype=np.int64)
    alive = np.empty(m_max, dtype=np.int64)
    path = np.empty(len(r))  # transverse arc length of the current peak's points
    hist = _direction_histogram()
    n_seeds = 0
    n_out = 0
    for k in range(n_peaks):
        start = peak_offsets[k]
        m = peak_offsets[k + 1] - start
        if m < min_points or m > max_peak_points:
            continue
        for a in range(m):
            buf[a] = peak_rows[start + a]
        if clean:
            _insertion_sort_by(buf, m, r)
            _arc_lengths(buf, m, r, curvature, abs(peak_qpt[k]), exact, path)
            _outliers_into(path, z, layer, coarse, coarse_z, buf, m, theta_tol + scattering_tol * abs(peak_qpt[k]),
                           sigma, bad, quality, pairs, pair_ends,
                           agree, others, alive, min_points if one_per_layer else 0, layer_mark, hist)
            kept = 0
            for a in range(m):
                if not bad[a]:
                    buf[kept] = buf[a]
                    quality[kept] = quality[a]
                    kept += 1
            m = kept
        else:
            quality[:m] = 1.0
        if m < min_points:
            continue
        c = 0
        if one_per_layer:
            # per layer: the point that agrees best in r-z, then the one whose curve
            # passes closest to the peak's phi at the peak's q/pT
            for a in range(m):
                q = buf[a]
                d = phi[q] + _curve_offset(r[q] * curvature * peak_qpt[k], exact) - peak_phi[k]
                if d > math.pi:  # |d| < 3 pi: no fmod needed
                    d -= 2.0 * math.pi
                elif d < -math.pi:
                    d += 2.0 * math.pi
                resid[a] = abs(d)
            for a in range(m):
                best = True
                for b in range(m):
                    if b != a and layer[buf[b]] == layer[buf[a]]:
                        if quality[b] > quality[a] or (
                            quality[b] == quality[a]
                            and (resid[b] < resid[a] or (resid[b] == resid[a] and b < a))
                        ):
                            best = False
                            break
                if best:
                    sel[c] = buf[a]
                    c += 1
        else:
            sel[:m] = buf[:m]
            c = m
        if c < min_points:
            continue
        _insertion_sort_by(sel, c, r)
        c = min(c, max_points)
        out_rows[n_out : n_out + c] = sel[:c]
        n_out += c
        out_peak[n_seeds] = k
        n_seeds += 1
        out_offsets[n_seeds] = n_out
    return out_offsets[: n_seeds + 1].copy(), out_rows[:n_out].copy(), out_peak[:n_seeds].copy()


def build_seeds(
    peak_offsets,
    peak_rows,
    layer,
    r,
    z,
    phi,
    peak_qpt,
    peak_phi,
    curvature: float,
    exact: bool,
    config: SeedConfig = SeedConfig(),
    coarse_z=None,
) -> Seeds:
    """Seeds of the given peaks (CSR of event rows per peak) with the event's columns.

    ``coarse_z`` (optional, bool per point): points whose z is known only to
    ``config.coarse_z_mm`` (strips kept at their centre); see SeedConfig.
    """
    if len(peak_offsets) <= 1:
        return Seeds.empty()
    coarse = np.zeros(len(r), np.uint8) if coarse_z is None else np.asarray(coarse_z, np.uint8)
    if len(coarse) != len(r):
        raise ValueError(f"coarse_z has {len(coarse)} entries for {len(r)} points")
    offsets, rows, peak = _build_seeds_kernel(
        np.asarray(peak_offsets, np.int64),
        np.asarray(peak_rows, np.int64),
        np.asarray(layer, np.int64),
        np.asarray(r, np.float64),
        np.asarray(z, np.float64),
        np.asarray(phi, np.float64),
        coarse,
        float(config.coarse_z_mm),
        np.asarray(peak_qpt, np.float64),
        np.asarray(peak_phi, np.float64),
        float(curvature),
        bool(exact),
        config.one_per_layer,
        config.clean_cot_theta,
        config.theta_tolerance,
        config.scattering_tolerance,
        config.position_uncertainty_mm,
        config.min_points,
        config.max_points,
        config.max_peak_points,
    )
    oversized = np.diff(peak_offsets) > config.max_peak_points
    if oversized.any():
        warnings.warn(
            f"{int(oversized.sum())} peak(s) with more than {config.max_peak_points} points (up to "
            f"{int(np.diff(peak_offsets).max())}) gave no seed: duplicated rows or a hot spot in the "
            "input? (SeedConfig.max_peak_points)", UserWarning, stacklevel=2)
    return Seeds(offsets, rows, peak)


def cot_theta_outliers(r, z, config: SeedConfig = SeedConfig(), layer=None) -> np.ndarray:
    """Outlier flags for the points (r, z) of one seed (see the module docstring).

    ``layer`` (optional): points on the same layer are not compared with each other.
    """
    r = np.asarray(r, np.float64)
    z = np.asarray(z, np.float64)
    layer = np.arange(len(r)) if layer is None else np.asarray(layer, np.int64)
    return _outliers(r, z, layer, config.theta_tolerance, config.position_uncertainty_mm)
