"""The fill: one pass over a slice's points that fills its plane, counting distinct
layers per bin, and collects the points of the plane's local maxima.

Rasterization: in every q/pT column the point fills *all* phi bins between the
curve's values at the column's lower and upper q/pT edges (plus an optional
+-k bins), so no point is lost to the discretisation, whatever the column width.
Each bin counts distinct layers: a row holds per bin the OR of its points' layer
bits (one bit per layer of the slice, in the narrowest unsigned type), and its count
is the popcount, so the points' order does not matter to the counts.

The plane does not store per-bin lists of points, which would cost
N_points x 256 entries: the pass collects the points of each local maximum, layer
by layer from the bin's mask, testing the spans it has just filled
(acts_hough.hough.maxima; acts_hough.hough.reference
recovers the points of any bins by a search per layer, and fills the plane with
per-bin layer stamps: the references the tests compare this with).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.hough.bits import load_word, popcount_narrow, store_word
from acts_hough.hough.buffers import room
from acts_hough.hough.maxima import (
    BUCKET_SHIFT,
    ROWS_PER_INDEX,
    _collect_by_layer,
    _row_maxima,
    build_layer_index,
    index_windows,
    layer_ranks,
    row_neighbour_max,
)
from acts_hough.hough.plane import (
    NO_BIN,
    AccumulatorConfig,
    _curve_position,
    _qpt_samples,
    asin_series,
)


@numba.njit(inline="always")
def _abs_max(values):
    top = 0.0
    for v in values:
        top = max(top, abs(v))
    return top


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


def wrap_reach(r, config):
    """How far from phi_s (rad) each point's curve may fill, with the extension and a
    two-bin margin: points that close to +-pi get a wrap copy."""
    x = np.minimum(r * (config.curvature_constant * config.qpt_max), 0.999999)
    return (np.arcsin(x) if config.exact else x) + (config.phi_extension + 2) * config.phi_bin_width


def _with_wrap_copies(phi, r, layer, config):
    """Points plus their copies across +-pi; ``source`` maps each back to its row.

    Only points whose own curve reaches the boundary are copied (the reach grows
    with r), far fewer than with the largest reach for all.
    """
    r_max = float(r.max()) if len(r) else 0.0
    pad, _ = _wrap_padding(config, r_max)
    reach = wrap_reach(r, config)
    hi = np.flatnonzero(phi > math.pi - reach)
    lo = np.flatnonzero(phi < -math.pi + reach)
    source = np.concatenate([np.arange(len(phi)), hi, lo])
    shift = np.concatenate([np.zeros(len(phi)), np.full(len(hi), -2.0 * math.pi), np.full(len(lo), 2.0 * math.pi)])
    return phi[source] + shift, r[source], layer[source], source, pad


@numba.njit(nogil=True, cache=True)
def _row_bins(phi, r_a, ra_max, qpt, exact, inv_dphi, pad, ext, width, out):
    """The padded phi bin of every point's curve at ``qpt``, clamped to
    [ext, width - 1 - ext] (NO_BIN: unreachable); returns whether any is NO_BIN.

    The positions are _curve_position's, bit for bit; where every |r A q/pT| < 0.6
    (``ra_max``: the largest |r A|; rounding is monotonic, so max |r A q| is
    ``ra_max`` |q| exactly) its series branch is always taken, and writing it without
    the branch lets LLVM vectorize the loop. int() truncates, and a reachable position
    is > -1 (it lies in the plane or its padding), so int() is floor() here. The clamp
    keeps every span, widened by ``ext``, inside the padded row, so the fill needs no
    bounds test; what it moves lies in the padding, whose bins are neither counted nor
    collected (the wrap copies stand in for them).

    Not inlined, as _fill_row: inside the fill kernel the vectorized loop reloaded
    the series' constants from memory on every step.
    """
    top = width - 1 - ext
    if exact and ra_max * abs(qpt) < 0.6:
        for p in range(len(phi)):
            off = asin_series(r_a[p] * qpt)
            out[p] = min(max(np.int32((phi[p] + math.pi + off) * inv_dphi + pad), np.int32(ext)), np.int32(top))
        return False
    unreachable = False
    for p in range(len(phi)):
        x = _curve_position(phi[p], r_a[p], qpt, exact, inv_dphi, pad)
        if x > -1.0e8:
            out[p] = min(max(int(x), ext), top)
        else:
            out[p] = NO_BIN
            unreachable = True
    return unreachable


@numba.njit(nogil=True, cache=True)
def _fill_row(row_bits, lower, upper, bit, spread_bit, lane_masks, ext, unreachable):
    """OR each point's layer bit into the bins of its span.

    The first bins of a span (as many masks as fit 64 bits: 4 of uint16) are OR-ed
    as one unaligned 64-bit word, ``spread_bit`` (the point's bit in every lane)
    cut to the span by ``lane_masks``: one read-modify-write and no branch on the
    span's width, which is what mispredicts for the common 1-4 bin spans. The rest
    of a longer span loops. ``row_bits`` has room for a word past its last bin.
    Bins come clamped (_row_bins), so a span needs no bounds test; only a row with
    unreachable curves tests for them.

    A function of its own (one call per row), not inlined: inside the fill kernel's
    many live values, the loop's invariants spilled to the stack and were reloaded
    for every point; on its own it keeps them in registers.
    """
    lanes = len(lane_masks)
    top = np.uint64(lanes - 1)
    for p in range(len(bit)):
        a = lower[p]
        b = upper[p]
        if unreachable and (a == NO_BIN or b == NO_BIN):
            continue
        # a <= b: a curve's position rises with q/pT (A > 0, the samples rise; the
        # series of asin falls short of asin, so its hand-over at 0.6 jumps up too)
        jlo = a - ext
        jhi = b + ext
        extra = np.uint64(jhi - jlo)
        # unsigned indices: numba then emits no negative-index wrap-around per access
        u = np.uint64(jlo)
        store_word(row_bits, u, load_word(row_bits, u) | (spread_bit[p] & lane_masks[min(extra, top)]))
        if extra > top:
            m = bit[p]
            for j in range(jlo + lanes, jhi + 1):
                row_bits[np.uint64(j)] |= m


def word_lanes(dtype) -> tuple[np.ndarray, np.ndarray]:
    """(the multiplier that copies a mask into every lane of a 64-bit word, the word
    masks of the first 1, 2, ... lanes) for layer masks of ``dtype``."""
    bits = np.dtype(dtype).itemsize * 8
    lanes = 64 // bits
    spread = sum(1 << (bits * k) for k in range(lanes))
    masks = np.array([(1 << (bits * (k + 1))) - 1 for k in range(lanes)], dtype=np.uint64)
    return np.uint64(spread), masks


@numba.njit(inline="always")
def _count_row(row_bits, pad, out):
    """Distinct layers of the row's central bins into ``out`` (the masks stay: the
    collection of the row's maxima reads which layers each bin holds)."""
    # unsigned indices and the count in the mask's own width: the loop vectorizes
    base = np.uint64(pad)
    for j in range(len(out)):
        u = np.uint64(j)
        out[u] = np.uint8(popcount_narrow(row_bits[base + u]))


@numba.njit(cache=True)
def _layer_index_buffers(bit, r_a, width):
    """The per-slice layer index's inputs and room: (each point's layer rank, the
    ranks' r A ranges, the number of ranks and of bin groups, the index's starts,
    order and groups)."""
    n = len(bit)
    rank, ra_lo, ra_hi = layer_ranks(bit, r_a)
    n_ranks = 1
    for p in range(n):
        n_ranks = max(n_ranks, rank[p] + 1)
    n_groups = (width >> BUCKET_SHIFT) + 2
    index_start = np.zeros(n_ranks * n_groups + 1, dtype=np.int32)
    index_order = np.empty(n, dtype=np.int32)
    index_group = np.empty(n, dtype=np.int64)
    return rank, ra_lo, ra_hi, n_ranks, n_groups, index_start, index_order, index_group


@numba.njit(nogil=True, cache=True)
def _fill_kernel(phi, r, bit, spread_bit, lane_masks, source, qpt_samples, curvature, exact, ext, centre, pad,
                 threshold, w, plane, rows):
    """Fill the plane row by row; with threshold > 0 also find its maxima.

    One q/pT row at a time (the paper's "one kernel per q/pT column"): a bin holds
    the OR of its points' layer bits (one bit per layer of the slice), streamed
    through L1 cache with the points' positions, and its count is the mask's
    popcount. Row c's local maxima are known once row c + w is counted; its points
    are then collected layer by layer from the bin's mask (the masks of the last
    w + 1 rows and the curve's bins at the last w + 2 q/pT samples are kept), so the
    points of a maximum are exactly those counted in it. ``plane`` is the
    (n_qpt, n_phi) output; the fill itself runs on a row padded by ``pad`` bins on
    each side, which the wrap copies make periodic.
    """
    n_qpt, n_phi = plane.shape
    width = n_phi + 2 * pad
    n = len(phi)
    inv_dphi = n_phi / (2.0 * math.pi)
    r_a = r * curvature
    ring = w + 2
    ra_max = _abs_max(r_a)
    bins = np.empty((ring, n), dtype=np.int32)
    collect = threshold > 0
    # the masks of rows c .. c + w stay until row c's maxima are collected
    open_rows = w + 1 if collect else 1
    row_bits = np.zeros((open_rows, width + 8), dtype=bit.dtype)  # room for a word past the last bin
    (rank, ra_lo, ra_hi, n_ranks, n_groups, index_start, index_order,
     index_group) = _layer_index_buffers(bit, r_a, width)
    index_block = -1
    q_ref = 0.0
    window = np.zeros((2, 64), dtype=np.int64)
    found = np.empty(n, dtype=np.int64)
    wrapped = np.empty(n_phi + 2 * w, dtype=np.uint8)
    window_max = np.empty(n_phi, dtype=np.uint8)
    neighbour_max = np.empty((3, n_phi), dtype=np.uint8)  # the 3 x 3 maxima's rows (w = 1)
    # every bin of a row can be a maximum (a flat row of ties): room for n_phi per row
    cand_q = np.empty(max(1024, 2 * n_phi), dtype=np.int32)
    cand_p = np.empty(max(1024, 2 * n_phi), dtype=np.int32)
    n_cand = 0
    # the maxima's points, grouped by maximum as they are collected (CSR)
    offsets = np.zeros(len(cand_q) + 1, dtype=np.int64)
    # row i spans the curve's bins at samples (i, i + 1), or at sample i alone (centre)
    step = 0 if centre else 1
    unreachable = np.zeros(ring, dtype=np.bool_)
    if not centre:
        unreachable[0] = _row_bins(phi, r_a, ra_max, qpt_samples[0], exact, inv_dphi, pad, ext, width, bins[0])
    for i in range(n_qpt + w):
        if i < n_qpt:
            _plane_row(i, i + step, phi, r_a, ra_max, qpt_samples, exact, inv_dphi, pad, ext, width, bins,
                       unreachable, row_bits, bit, spread_bit, lane_masks, plane, neighbour_max, collect and w == 1)
        c = i - w
        if not collect or c < 0:
            continue
        cand_q = room(cand_q, n_cand, n_cand + n_phi)
        cand_p = room(cand_p, n_cand, n_cand + n_phi)
        offsets = room(offsets, n_cand + 1, len(cand_q) + 1)
        first = n_cand
        n_cand = _row_maxima(plane, c, threshold, w, cand_q, cand_p, n_cand, wrapped, window_max, neighbour_max)
        if n_cand == first:
            continue
        block = c // ROWS_PER_INDEX
        if block != index_block:
            # the index sorts by the newest sample the ring holds, c + w + 1 (its bins
            # are computed already); it serves rows c .. c + ROWS_PER_INDEX - 1
            ref = min(c + w + 1, n_qpt) if not centre else min(c + w, n_qpt - 1)
            q_ref = qpt_samples[ref]
            build_layer_index(bins[ref % ring], unreachable[ref % ring], phi, r_a, rank, n_ranks, q_ref, exact,
                              inv_dphi, pad, n_groups, index_group, index_start, index_order)
            index_block = block
        index_windows(ra_lo, ra_hi, n_ranks, q_ref, qpt_samples[c], qpt_samples[c + step], exact, ext, inv_dphi,
                      window)
        rows = _collect_by_layer(first, n_cand, cand_p, row_bits[c % open_rows], pad, ext, bins[c % ring],
                                 bins[(c + step) % ring], unreachable[c % ring] or unreachable[(c + step) % ring],
                                 n_groups, index_start, index_order, window, source, offsets, rows, found)
    return cand_q[:n_cand].copy(), cand_p[:n_cand].copy(), offsets[: n_cand + 1].copy(), rows


@numba.njit(inline="always")
def _plane_row(i, k, phi, r_a, ra_max, qpt_samples, exact, inv_dphi, pad, ext, width, bins, unreachable, row_bits,
               bit, spread_bit, lane_masks, plane, neighbour_max, with_neighbours):
    """Row i of the plane, between q/pT samples i and k: the curves' bins at sample k
    (those at i are in the ring already), the OR fill, the counts and, for the 3 x 3
    maxima, the counts' phi-neighbour maxima."""
    ring = len(unreachable)
    unreachable[k % ring] = _row_bins(phi, r_a, ra_max, qpt_samples[k], exact, inv_dphi, pad, ext, width,
                                      bins[k % ring])
    masks = row_bits[i % len(row_bits)]
    _clear(masks)
    _fill_row(masks, bins[i % ring], bins[k % ring], bit, spread_bit, lane_masks, ext,
              unreachable[i % ring] or unreachable[k % ring])
    _count_row(masks, pad, plane[i])
    if with_neighbours:
        row_neighbour_max(plane[i], neighbour_max[i % 3])


@numba.njit(inline="always")
def _clear(masks):
    for j in range(len(masks)):
        masks[np.uint64(j)] = 0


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
    plane = np.zeros((n_qpt, config.n_phi), np.uint8)
    if len(phi) == 0:
        empty = np.zeros(0, np.int32)
        return plane, empty, empty, np.zeros(1, np.int64), np.zeros(0, np.int64)
    # the pipeline's slice inputs, for one slice of all these points (imported here:
    # the pipeline imports this module)
    from acts_hough.hough.pipeline import slice_inputs

    inputs = slice_inputs(phi, r, layer, [np.arange(len(phi))], config)
    qi, pj, offsets, rows = _fill_kernel(inputs.phi, inputs.r, inputs.bit, inputs.spread_bit, inputs.lane_masks,
                                         inputs.source, *curve_arguments(qpt_edges, config), int(inputs.pad[0]),
                                         threshold, neighbourhood, plane,
                                         np.empty(max(4096, 64 * len(inputs.phi)), np.int64))
    return plane, qi, pj, offsets, rows[: offsets[-1]].copy()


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
