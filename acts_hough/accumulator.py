"""The Hough accumulator: a (q/pT, phi) plane per slice that counts detector layers.

A space point at (r_s, phi_s) maps to the curve of tracks through it,
phi(q/pT) = phi_s + asin(r_s * A * q/pT) (exact, d0 = 0), or its small-curvature
form phi_s + r_s * A * q/pT (the paper's equation). A = 0.299792458 * B / 2 per
mm per (GeV/e), so A = 3.0e-4 at 2 T.

Rasterization: in every q/pT column the point fills *all* phi bins between the
curve's values at the column's lower and upper q/pT edges (plus an optional
+-k bins), so no point is lost to the discretisation, whatever the column width.
Each bin counts distinct layers: points are processed sorted by layer and a bin
is incremented only when its stamp differs from the current layer.

The plane does not store per-bin lists of points, which would cost
N_points x 256 entries; the points of any bin are recovered exactly by
rasterizing again (``collect_bin_points``), which the engine does once for all
peaks of a slice.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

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

    def __post_init__(self):
        if self.n_phi < 32 or self.n_qpt < 4:
            raise ValueError("the plane needs at least 4 q/pT and 32 phi bins")
        if not 0 < self.qpt_fine_max < self.qpt_max:
            raise ValueError("need 0 < qpt_fine_max < qpt_max")
        coarse = self.n_qpt - self.n_qpt_fine
        if self.n_qpt_fine < 0 or self.n_qpt_fine % 2 or coarse <= 0 or coarse % 2:
            raise ValueError("n_qpt_fine and n_qpt - n_qpt_fine must be even and positive")
        if self.bfield_tesla <= 0:
            raise ValueError("bfield_tesla must be positive")
        if self.phi_extension < 0:
            raise ValueError("phi_extension must be >= 0")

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
def _edge_positions(phi_s, r_a, qpt_edges, exact, inv_dphi, out):
    """Continuous phi-bin coordinate of the point's curve at every q/pT edge."""
    for e in range(len(qpt_edges)):
        off = _curve_offset(r_a * qpt_edges[e], exact)
        if off > 2.0 * math.pi:
            out[e] = -1.0e9  # unreachable: marks the column as empty
        else:
            out[e] = (phi_s + math.pi + off) * inv_dphi


@numba.njit(inline="always")
def _column_span(u, i, ext, n_phi):
    """First and last (unwrapped) phi bin of the curve in column i, or (1, 0) if none."""
    a = u[i]
    b = u[i + 1]
    if a < -1.0e8 or b < -1.0e8:
        return 1, 0
    lo = min(a, b)
    hi = max(a, b)
    jlo = int(math.floor(lo)) - ext
    jhi = int(math.floor(hi)) + ext
    if jhi - jlo >= n_phi:
        jlo = 0
        jhi = n_phi - 1
    return jlo, jhi


@numba.njit(inline="always")
def _wrap(j, n_phi):
    if j < 0:
        return j + n_phi
    if j >= n_phi:
        return j - n_phi
    return j


@numba.njit(nogil=True, cache=True)
def _fill_kernel(phi, r, layer, qpt_edges, curvature, exact, ext, cells):
    # A cell packs the layer stamp (high byte) with the layer count (low byte): one
    # load and one store per update, and one cache line instead of two.
    n_qpt, n_phi = cells.shape
    inv_dphi = n_phi / (2.0 * math.pi)
    u = np.empty(len(qpt_edges), dtype=np.float64)
    for p in range(len(phi)):
        tag = np.uint16((layer[p] + 1) << 8)
        _edge_positions(phi[p], r[p] * curvature, qpt_edges, exact, inv_dphi, u)
        for i in range(n_qpt):
            jlo, jhi = _column_span(u, i, ext, n_phi)
            row = cells[i]
            for j in range(jlo, jhi + 1):
                jj = _wrap(j, n_phi)
                c = row[jj]
                if (c & np.uint16(0xFF00)) != tag:
                    row[jj] = tag | ((c & np.uint16(0xFF)) + np.uint16(1))


@numba.njit(nogil=True, cache=True)
def _counts_of(cells):
    n_qpt, n_phi = cells.shape
    plane = np.empty((n_qpt, n_phi), dtype=np.uint8)
    for i in range(n_qpt):
        for j in range(n_phi):
            plane[i, j] = cells[i, j] & 0xFF
    return plane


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
    layer = np.asarray(layer)
    phi = np.asarray(phi, dtype=np.float64)
    # by layer for the distinct-layer stamp, then by phi so that consecutive
    # points touch the same cache lines of every q/pT row
    order = np.lexsort((phi, layer))
    n_qpt = len(qpt_edges) - 1
    cells = np.zeros((n_qpt, config.n_phi), dtype=np.uint16)
    _fill_kernel(
        np.ascontiguousarray(phi[order]),
        np.ascontiguousarray(r[order], dtype=np.float64),
        np.ascontiguousarray(layer[order], dtype=np.int64),
        np.ascontiguousarray(qpt_edges, dtype=np.float64),
        config.curvature_constant,
        config.exact,
        config.phi_extension,
        cells,
    )
    return _counts_of(cells)


@numba.njit(nogil=True, cache=True)
def _collect_kernel(phi, r, qpt_edges, curvature, exact, ext, bin_map, occupied, n_bins):
    n_qpt, n_phi = bin_map.shape
    inv_dphi = n_phi / (2.0 * math.pi)
    u = np.empty(len(qpt_edges), dtype=np.float64)
    cap = max(1024, 16 * n_bins)
    pair_bin = np.empty(cap, dtype=np.int64)
    pair_point = np.empty(cap, dtype=np.int64)
    n = 0
    for p in range(len(phi)):
        _edge_positions(phi[p], r[p] * curvature, qpt_edges, exact, inv_dphi, u)
        for i in range(n_qpt):
            jlo, jhi = _column_span(u, i, ext, n_phi)
            for j in range(jlo, jhi + 1):
                jj = _wrap(j, n_phi)
                # the bit plane (a few hundred kB) answers "no peak here" from cache
                if not (occupied[i, jj >> 6] >> np.uint64(jj & 63)) & np.uint64(1):
                    continue
                b = bin_map[i, jj]
                if n == cap:
                    cap *= 2
                    grown_b = np.empty(cap, dtype=np.int64)
                    grown_p = np.empty(cap, dtype=np.int64)
                    grown_b[:n] = pair_bin[:n]
                    grown_p[:n] = pair_point[:n]
                    pair_bin = grown_b
                    pair_point = grown_p
                pair_bin[n] = b
                pair_point[n] = p
                n += 1
    # counting sort by bin keeps each bin's points in input order
    offsets = np.zeros(n_bins + 1, dtype=np.int64)
    for k in range(n):
        offsets[pair_bin[k] + 1] += 1
    for b in range(n_bins):
        offsets[b + 1] += offsets[b]
    fill = offsets[:-1].copy()
    points = np.empty(n, dtype=np.int64)
    for k in range(n):
        b = pair_bin[k]
        points[fill[b]] = pair_point[k]
        fill[b] += 1
    return offsets, points


def collect_bin_points(
    phi: np.ndarray,
    r: np.ndarray,
    qpt_edges: np.ndarray,
    qpt_bin: np.ndarray,
    phi_bin: np.ndarray,
    config: AccumulatorConfig = AccumulatorConfig(),
):
    """The points whose curves fill each of the given bins, as CSR (offsets, rows).

    Rows index into ``phi``/``r`` and are in increasing order within each bin.
    The given bins must be distinct.
    """
    n_qpt = len(qpt_edges) - 1
    qpt_bin = np.asarray(qpt_bin, dtype=np.int64)
    phi_bin = np.asarray(phi_bin, dtype=np.int64)
    bin_map = np.full((n_qpt, config.n_phi), -1, dtype=np.int32)
    bin_map[qpt_bin, phi_bin] = np.arange(len(qpt_bin), dtype=np.int32)
    if len(qpt_bin) and np.count_nonzero(bin_map >= 0) != len(qpt_bin):
        raise ValueError("collect_bin_points needs distinct bins")
    occupied = np.zeros((n_qpt, (config.n_phi + 63) // 64), dtype=np.uint64)
    np.bitwise_or.at(
        occupied, (qpt_bin, phi_bin >> 6), np.left_shift(np.uint64(1), (phi_bin & 63).astype(np.uint64))
    )
    phi = np.asarray(phi, dtype=np.float64)
    order = np.argsort(phi, kind="stable")  # cache locality, as in the fill
    offsets, rows = _collect_kernel(
        np.ascontiguousarray(phi[order]),
        np.ascontiguousarray(np.asarray(r, dtype=np.float64)[order]),
        np.ascontiguousarray(qpt_edges, dtype=np.float64),
        config.curvature_constant,
        config.exact,
        config.phi_extension,
        bin_map,
        occupied,
        len(qpt_bin),
    )
    rows = order[rows]
    # restore increasing rows within each bin
    seg = np.repeat(np.arange(len(qpt_bin)), np.diff(offsets))
    rows = rows[np.lexsort((rows, seg))]
    return offsets, rows
