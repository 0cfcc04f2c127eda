"""The Hough accumulator: a (q/pT, phi) plane per slice that counts detector layers.

A space point at (r_s, phi_s) maps to the curve of tracks through it,
phi(q/pT) = phi_s + asin(r_s * A * q/pT) (exact, d0 = 0), or its small-curvature
form phi_s + r_s * A * q/pT (the paper's equation). A = 0.299792458 * B / 2 per
mm per (GeV/e), so A = 3.0e-4 at 2 T.

Rasterization: in every q/pT column the point fills *all* phi bins between the
curve's values at the column's lower and upper q/pT edges (plus an optional
+-k bins), so no point is lost to the discretisation, whatever the column width.
Each bin counts distinct layers: points are processed sorted by layer and a bin
is incremented only when its stamp (the last layer that counted in it) differs
from the current point's layer.

The plane does not store per-bin lists of points, which would cost
N_points x 256 entries. The engine's pass (``fill_and_find_maxima``) collects
the points of each local maximum from the spans it has just filled;
``collect_bin_points`` recovers the points of any given bins exactly, by a
search per layer (the reference the tests compare the one-pass result with).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.hough.plateaux import is_local_max

#: Speed of light in the units used here: A = C_MM_GEV * B[T] / 2.
C_GEV_PER_T_MM = 0.299792458e-3


@dataclass(frozen=True)
class AccumulatorConfig:
    n_phi: int = 7000
    n_qpt: int = 256
    #: |q/pT| range in e/GeV; 1/0.9 as in the authors' prototype (pT >= 0.9 GeV).
    qpt_max: float = 1.0 / 0.9
    #: Bins finer below this |q/pT| (0.05 e/GeV = pT > 20 GeV, as in the paper).
    qpt_fine_max: float = 0.05
    #: Number of the n_qpt bins that cover |q/pT| < qpt_fine_max.
    n_qpt_fine: int = 64
    bfield_tesla: float = 2.0
    #: Use phi_s + asin(r A q/pT) (True) or the linear phi_s + r A q/pT (False).
    exact: bool = True
    #: Extra phi bins filled on each side of a point's curve in every column.
    phi_extension: int = 0
    #: "span": a point fills every phi bin its curve crosses within the column;
    #: "centre": only the bin of the curve at the column's centre q/pT.
    line_mode: str = "span"

    def __post_init__(self):
        if self.n_phi < 32 or self.n_qpt < 4:
            raise ValueError("the plane needs at least 4 q/pT and 32 phi bins")
        if not 0 < self.qpt_fine_max < self.qpt_max:
            raise ValueError("need 0 < qpt_fine_max < qpt_max")
        coarse = self.n_qpt - self.n_qpt_fine
        if self.n_qpt_fine < 0 or self.n_qpt_fine % 2 or coarse <= 0 or coarse % 2:
            raise ValueError("n_qpt_fine and n_qpt - n_qpt_fine must be even and positive")
        if not (isinstance(self.bfield_tesla, (int, float)) and math.isfinite(self.bfield_tesla)
                and self.bfield_tesla > 0):
            raise ValueError(f"bfield_tesla must be a finite number > 0, got {self.bfield_tesla!r}")
        if self.phi_extension < 0:
            raise ValueError("phi_extension must be >= 0")
        if self.line_mode not in ("span", "centre"):
            raise ValueError("line_mode must be 'span' or 'centre'")

    @property
    def curvature_constant(self) -> float:
        """A in phi = phi_s + r A q/pT, per mm per (GeV/e)."""
        return C_GEV_PER_T_MM * self.bfield_tesla / 2.0

    @property
    def phi_bin_width(self) -> float:
        return 2.0 * math.pi / self.n_phi


def qpt_bin_edges(config: AccumulatorConfig = AccumulatorConfig()) -> np.ndarray:
    """Non-uniform q/pT edges, symmetric about 0.

    ``n_qpt_fine`` equal bins cover [-qpt_fine_max, qpt_fine_max] and the remaining
    bins split the two outer ranges equally. With the defaults: 64 bins of
    0.0016 e/GeV for pT > 20 GeV (7x finer than the rest) and 2 x 96 bins of
    0.0111 e/GeV down to pT = 0.9 GeV. High-pT tracks are squeezed near q/pT = 0;
    the finer bins keep close stiff tracks apart while the low-pT region, where
    tracks spread out anyway, keeps a bin width close to the uniform 0.0087.
    """
    half_coarse = (config.n_qpt - config.n_qpt_fine) // 2
    outer = np.linspace(config.qpt_fine_max, config.qpt_max, half_coarse + 1)
    inner = np.linspace(-config.qpt_fine_max, config.qpt_fine_max, config.n_qpt_fine + 1)
    return np.concatenate([-outer[::-1], inner[1:-1], outer])


def qpt_bin_centres(edges: np.ndarray) -> np.ndarray:
    return 0.5 * (edges[1:] + edges[:-1])


def _qpt_samples(edges, config):
    """Where the kernels evaluate the curves: column edges (span) or centres."""
    edges = np.asarray(edges, dtype=np.float64)
    return np.ascontiguousarray(qpt_bin_centres(edges) if config.line_mode == "centre" else edges)


def phi_bin_centres(n_phi: int) -> np.ndarray:
    return -math.pi + (np.arange(n_phi) + 0.5) * (2.0 * math.pi / n_phi)


def curve_phi(phi_s, r, qpt, config: AccumulatorConfig):
    """phi of the track with q/pT ``qpt`` through (r, phi_s) (numpy, for checks)."""
    x = np.asarray(r) * config.curvature_constant * np.asarray(qpt)
    return np.asarray(phi_s) + (np.arcsin(x) if config.exact else x)


@numba.njit(inline="always")
def _curve_offset(x, exact):
    """asin(x) (exact) or x; NaN-free: returns 2.0 (impossible) when |x| >= 1."""
    if not exact:
        return x
    ax = abs(x)
    if ax < 0.6:
        # Taylor series of asin to x^11: error < 3e-6 rad at |x| = 0.6, far below
        # a phi bin (9e-4 rad), and several times cheaper than asin itself.
        x2 = x * x
        return x * (
            1.0
            + x2
            * (
                1.0 / 6.0
                + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))
            )
        )
    if ax < 1.0:
        return math.asin(x)
    return 2.0 * math.pi * 10.0


@numba.njit(inline="always")
def _curve_position(phi_s, r_a, qpt, exact, inv_dphi, pad):
    """Phi-bin coordinate of the curve at ``qpt`` in a plane padded by ``pad`` bins.

    Returns -1e9 where the curve cannot reach ``qpt`` (|r A q/pT| >= 1).
    """
    off = _curve_offset(r_a * qpt, exact)
    if off > 2.0 * math.pi:
        return -1.0e9
    return (phi_s + math.pi + off) * inv_dphi + pad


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
    with r), about 4% of them instead of 11% with the largest reach for all.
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
        if n_cand == first:
            continue
        row_lo = span_lo[c % ring]
        row_hi = span_hi[c % ring]
        for k in range(first, n_cand):
            j = cand_p[k] + pad
            bits[j >> 6] |= np.uint64(1) << np.uint64(j & 63)
        pair_c, pair_p, n_pairs = _collect_row(
            row_lo, row_hi, bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs
        )
        for k in range(first, n_cand):
            j = cand_p[k] + pad
            cand_id[j] = -1
            bits[j >> 6] = np.uint64(0)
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
    return cand_q[:n_cand].copy(), cand_p[:n_cand].copy(), offsets, rows


@numba.njit(nogil=True, cache=True)
def _collect_row(row_lo, row_hi, bits, cand_id, pad, n_phi, source, pair_c, pair_p, n_pairs):
    """Append (candidate, point) for every point whose span covers a candidate bin.

    The pair buffers grow before the loop, to the row's total span: an array that
    may be reallocated inside the loop costs numba reference counting on every
    append (2-3x slower on ttbar PU200).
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
        _qpt_samples(qpt_edges, config),
        config.curvature_constant,
        config.exact,
        config.phi_extension,
        config.line_mode == "centre",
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
    ``peaks._local_maxima`` on the plane (scan order) and, as CSR, the rows of
    ``phi``/``r``/``layer`` whose curves fill each of them (grouped by layer).
    """
    if threshold < 1:
        raise ValueError("threshold must be >= 1")
    return _run_fill(phi, r, layer, qpt_edges, config, threshold, neighbourhood)


def fill_layer_count_plane(
    phi: np.ndarray,
    r: np.ndarray,
    layer: np.ndarray,
    qpt_edges: np.ndarray,
    config: AccumulatorConfig = AccumulatorConfig(),
) -> np.ndarray:
    """The (n_qpt, n_phi) uint8 plane of distinct-layer counts for these points.

    ``layer`` is a dense layer index (< 255). Points need not be sorted: they are
    ordered by layer here, which the distinct-layer stamp relies on.
    """
    return _run_fill(phi, r, layer, qpt_edges, config)[0]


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
    qpt_bin = np.asarray(qpt_bin, dtype=np.int64)
    phi_bin = np.asarray(phi_bin, dtype=np.int64)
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
        _qpt_samples(qpt_edges, config),
        config.curvature_constant,
        config.exact,
        config.phi_extension,
        config.line_mode == "centre",
        pad,
        config.n_phi + 2 * pad,
        qpt_bin,
        phi_bin,
    )
