"""The per-slice stages in one compiled call: fill -> plateaux -> r-z test -> ridges ->
seeds -> windows, for any set of slices, with the GIL released throughout.

Each stage keeps its kernel in its own module (fill.py, plateaux.py, ...); this module
only chains them, so that an event costs one call into compiled code (or one per
thread with ``n_threads > 1``) instead of a Python loop of a dozen numpy calls per
slice. What the stages need of the configuration comes in as ``SliceParams`` (built
once per seeder from the DerivedConfig); the buffers that outlive a call come from a
``SliceCache`` the caller owns, one per thread, so that an event allocates (and
page-faults) almost nothing.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np

from acts_hough.hough.bits import cycles, mask_dtype
from acts_hough.hough.buffers import room, room3
from acts_hough.hough.fill import (
    _fill_kernel,
    _wrap_padding,
    curve_arguments,
    word_lanes,
    wrap_reach,
)
from acts_hough.hough.gather import (
    SliceOutputs,
    _append_peaks,
    _append_seeds,
    _window_peaks,
)
from acts_hough.hough.plateaux import _cluster_plateaux
from acts_hough.hough.ridges import _merge_kernel
from acts_hough.hough.rzcheck import _rz_kernel, rz_cells
from acts_hough.hough.seeds import _build_seeds_kernel, seed_params
from acts_hough.hough.windows import _crop_kernel

#: The stages timed inside the call, in SliceOutputs.ticks
TIMED_STAGES = ("fill", "peaks", "rz", "ridges", "seeds", "windows")


class SliceParams(NamedTuple):
    """The configuration as the compiled stages take it (numbers and small arrays)."""

    curve: tuple  # fill.curve_arguments: (q/pT samples, A, exact, extension, centre)
    thresholds: np.ndarray  # per slice
    neighbourhood: int
    plateau_clustering: bool
    qpt_centres: np.ndarray
    phi_centres: np.ndarray
    rz_enabled: bool
    rz_need: np.ndarray  # per slice: layers that must line up
    rz_z0_max: float
    rz_z0_bins: int
    rz_origin: np.ndarray  # per slice
    rz_fine_width: np.ndarray  # per slice
    rz_factors: np.ndarray
    rz_n_cots: np.ndarray  # (slice, pass)
    rz_tolerances: tuple  # (mm, coarse mm)
    ridges_enabled: bool
    ridge_rows: tuple  # (first, last) row of each row's q/pT window
    ridge_phi_bins: int
    ridge_min_shared: float
    ridge_mode: int
    seeds: tuple  # seeds.seed_params


def slice_params(config, derived) -> SliceParams:
    """SliceParams of a HoughConfig and its DerivedConfig."""
    binning = derived.binning
    n_slices = config.slices.n_slices
    rz = config.rz
    cells = [rz_cells(config.slices.eta_range(s), rz) for s in range(n_slices)]
    thresholds = np.asarray(derived.thresholds, np.int64)
    need = thresholds if rz.min_layers is None else np.full(n_slices, rz.min_layers, np.int64)
    return SliceParams(
        curve_arguments(binning.qpt_edges, config.accumulator),
        thresholds,
        int(config.peaks.neighbourhood),
        bool(config.peaks.plateau_clustering),
        np.ascontiguousarray(binning.qpt_centres),
        np.ascontiguousarray(binning.phi_centres),
        bool(rz.enabled),
        np.asarray(need, np.int64),
        float(config.slices.z0_max_mm) + rz.z0_margin_mm,
        int(rz.z0_bins),
        np.array([c[0] for c in cells], np.float64),
        np.array([c[1] for c in cells], np.float64),
        cells[0][2] if cells else np.ones(1, np.int64),
        np.array([c[3] for c in cells], np.int64).reshape(n_slices, -1),
        (float(rz.tolerance_mm), float(rz.coarse_tolerance_mm)),
        bool(config.ridges.enabled),
        config.ridges.qpt_rows(binning.qpt_edges),
        int(config.ridges.phi_bins),
        float(config.ridges.min_shared),
        ("union", "lower", "line").index(config.ridges.overlap),
        seed_params(binning, config.seeds),
    )


class SliceCache:
    """Buffers one thread reuses from event to event: the plane, the -1 filled map
    the plateau clustering and the ridge merging share (both leave it at -1) and the
    fill's buffer of the maxima's points (grown to the largest slice seen)."""

    def __init__(self, n_qpt: int, n_phi: int):
        self.plane = np.zeros((n_qpt, n_phi), np.uint8)
        self.cand_map = np.full((n_qpt, n_phi), -1, np.int32)
        self.rows = np.empty(1 << 16, np.int64)


class SliceInputs(NamedTuple):
    """The fill's input of every slice laid end to end (slice s: ``start[s]:start[s+1]``):
    points with their wrap copies, in layer order, as event rows (``source``)."""

    start: np.ndarray
    pad: np.ndarray
    phi: np.ndarray
    r: np.ndarray
    bit: np.ndarray
    spread_bit: np.ndarray  # the bit in every lane of a 64-bit word (fill.word_lanes)
    lane_masks: np.ndarray
    source: np.ndarray


def slice_inputs(phi, r, layer, members, accumulator) -> SliceInputs:
    """SliceInputs of an event: ``members[s]`` are the event rows of slice s."""
    member_start = np.zeros(len(members) + 1, np.int64)
    member_start[1:] = np.cumsum([len(m) for m in members])
    member_rows = np.concatenate(members).astype(np.int64, copy=False) if members else np.zeros(0, np.int64)
    n_values = int(layer[member_rows].max()) + 1 if len(member_rows) else 1
    # per point of the event, not per slice: one call to arcsin, the same values
    reach = wrap_reach(np.asarray(r, np.float64), accumulator)
    start, phi_s, r_s, rank, source, n_layers = _slice_inputs_kernel(
        member_start, member_rows, np.asarray(phi, np.float64), np.asarray(r, np.float64),
        np.asarray(layer, np.int64), reach, n_values)
    pads = np.array([_wrap_padding(accumulator, float(r[m].max()))[0] if len(m) else 0 for m in members], np.int64)
    dtype = mask_dtype(max(int(n_layers.max()) if len(n_layers) else 1, 1))  # one mask width for the event
    bit = np.ascontiguousarray((np.uint64(1) << rank.astype(np.uint64)).astype(dtype))
    spread, lane_masks = word_lanes(dtype)
    return SliceInputs(start, pads, phi_s, r_s, bit, bit.astype(np.uint64) * spread, lane_masks, source)


@numba.njit(cache=True)
def _slice_inputs_kernel(member_start, member_rows, phi, r, layer, reach, n_values):
    """Each slice's points with their copies across +-pi (_with_wrap_copies: the points,
    then the copies of those near +pi, then of those near -pi), stably by layer (the
    points of a maximum come out grouped by layer, in row order): (start, phi, r, the
    layer's rank among the slice's layers, event row, the slice's number of layers)."""
    n_slices = len(member_start) - 1
    total = 0
    for t in range(len(member_rows)):
        p = member_rows[t]
        total += 1 + (phi[p] > math.pi - reach[p]) + (phi[p] < -math.pi + reach[p])
    start = np.zeros(n_slices + 1, np.int64)
    out_phi = np.empty(total)
    out_r = np.empty(total)
    out_rank = np.empty(total, np.uint8)
    out_source = np.empty(total, np.int64)
    n_layers = np.zeros(n_slices, np.int64)
    entry_row = np.empty(total, np.int64)
    entry_shift = np.empty(total)
    first = np.zeros(n_values + 1, np.int64)
    rank_of = np.zeros(n_values, np.uint8)
    for s in range(n_slices):
        a, b = member_start[s], member_start[s + 1]
        m = 0
        for t in range(a, b):
            entry_row[m] = member_rows[t]
            entry_shift[m] = 0.0
            m += 1
        for t in range(a, b):
            p = member_rows[t]
            if phi[p] > math.pi - reach[p]:
                entry_row[m] = p
                entry_shift[m] = -2.0 * math.pi
                m += 1
        for t in range(a, b):
            p = member_rows[t]
            if phi[p] < -math.pi + reach[p]:
                entry_row[m] = p
                entry_shift[m] = 2.0 * math.pi
                m += 1
        # a counting sort by layer: stable, as np.argsort(kind="stable")
        for v in range(n_values + 1):
            first[v] = 0
        for e in range(m):
            first[layer[entry_row[e]] + 1] += 1
        k = 0
        for v in range(n_values):
            if first[v + 1] > 0:
                rank_of[v] = min(k, 63)  # past 64 layers mask_dtype names the problem
                k += 1
            first[v + 1] += first[v]
        n_layers[s] = k
        base = start[s]
        for e in range(m):
            p = entry_row[e]
            at = base + first[layer[p]]
            first[layer[p]] += 1
            out_phi[at] = phi[p] + entry_shift[e]
            out_r[at] = r[p]
            out_rank[at] = rank_of[layer[p]]
            out_source[at] = p
        start[s + 1] = base + m
    return start, out_phi, out_r, out_rank, out_source, n_layers


def run_slices(slices, inputs: SliceInputs, columns, params: SliceParams, cache: SliceCache, window_size: int,
               windows_for: int) -> SliceOutputs:
    """The stages of the given slices, in one compiled call."""
    out, cache.rows = _slices_kernel(np.asarray(slices, np.int64), *inputs, *columns, *params, cache.plane,
                                     cache.cand_map, cache.rows, window_size, windows_for)
    return SliceOutputs(*out)


@numba.njit(inline="always")
def _csr_take(offsets, rows, idx):
    """The CSR sub-table of the groups ``idx`` (in that order)."""
    new_offsets = np.zeros(len(idx) + 1, dtype=np.int64)
    for k in range(len(idx)):
        new_offsets[k + 1] = new_offsets[k] + offsets[idx[k] + 1] - offsets[idx[k]]
    out = np.empty(new_offsets[-1], dtype=rows.dtype)
    for k in range(len(idx)):
        a = offsets[idx[k]]
        b = new_offsets[k]
        # a loop, not a slice assignment (which numba writes element by element with
        # index arithmetic); unsigned: no negative-index wrap-around
        for t in range(new_offsets[k + 1] - b):
            out[np.uint64(b + t)] = rows[np.uint64(a + t)]
    return new_offsets, out


@numba.njit(nogil=True, cache=True)
def _slices_kernel(slices, start, pad, phi, r, bit, spread_bit, lane_masks, source, c_layer, c_r, c_z, c_phi, c_coarse,
                   curve, thresholds, neighbourhood, plateau_clustering, qpt_centres, phi_centres, rz_enabled,
                   rz_need, rz_z0_max, rz_z0_bins, rz_origin, rz_fine_width, rz_factors, rz_n_cots, rz_tolerances,
                   ridges_enabled, ridge_rows, ridge_phi_bins, ridge_min_shared, ridge_mode, seed_par,
                   plane, cand_map, cache_rows, window_size, windows_for):
    qpt_samples, curvature, exact, ext, centre = curve
    columns = (c_layer, c_r, c_z, c_phi, c_coarse)
    n_out = 0  # peaks so far
    peaks = (np.empty(1024, np.int16), np.empty(1024, np.int32), np.empty(1024, np.int32),
             np.empty(1024, np.uint8), np.empty(1024, np.int32), np.zeros(1025, np.int64), np.empty(8192, np.int64))
    n_seeds = 0
    seeds = (np.zeros(1025, np.int64), np.empty(8192, np.int64), np.empty(1024, np.int64),
             np.empty(1024, np.bool_))
    n_win = 0
    windows = np.empty((64, window_size, window_size), np.uint8)
    window_peak = np.empty(64, np.int64)
    oversized = 0
    largest = 0
    ticks = np.zeros(6, np.int64)
    point_buffer = cache_rows
    rz_local = np.full(len(c_r), -1, np.int32)  # the r-z test's scratch (left at -1)
    for s in slices:
        a, b = start[s], start[s + 1]
        if a == b:
            continue
        t0 = cycles()
        cand_q, cand_p, c_off, point_buffer = _fill_kernel(phi[a:b], r[a:b], bit[a:b], spread_bit[a:b],
                                                            lane_masks, source[a:b], qpt_samples, curvature,
                                                            exact, ext, centre, pad[s], thresholds[s],
                                                            neighbourhood, plane, point_buffer)
        t1 = cycles()
        qi, pj, size, offsets, rows = _representatives(cand_q, cand_p, c_off, point_buffer[: c_off[-1]], plane,
                                                       cand_map, neighbourhood, plateau_clustering)
        t2 = cycles()
        on_line = np.zeros(len(qi), np.uint8)
        if rz_enabled and len(qi):
            on_line = _rz_kernel(offsets, rows, c_layer, c_r, c_z, c_coarse, qpt_centres[qi], curvature, rz_z0_max,
                                 rz_z0_bins, rz_origin[s], rz_fine_width[s], rz_factors, rz_n_cots[s],
                                 rz_tolerances[0], rz_tolerances[1], rz_need[s], rz_local)
            ok = np.flatnonzero(on_line >= rz_need[s])
            if len(ok) < len(qi):
                qi, pj, size, on_line = qi[ok], pj[ok], size[ok], on_line[ok]
                offsets, rows = _csr_take(offsets, rows, ok)
        t3 = cycles()
        height, into = _ridge_owners(qi, pj, on_line, offsets, rows, plane, cand_map, ridges_enabled, ridge_rows,
                                     ridge_phi_bins, ridge_min_shared, ridge_mode, c_layer)
        t4 = cycles()
        # every maximum gives a seed; those merged into a ridge are its fallbacks
        big, most = _oversized(offsets, seed_par[-1])
        oversized += big
        largest = max(largest, most)
        s_off, s_rows, s_peak = _build_seeds_kernel(offsets, rows, qpt_centres[qi], phi_centres[pj], columns,
                                                    seed_par)
        keep = np.flatnonzero(into < 0)
        if len(keep) < len(qi):
            offsets, rows = _csr_take(offsets, rows, keep)
        peaks = _append_peaks(peaks, n_out, s, keep, qi, pj, height, size, offsets, rows)
        seeds = _append_seeds(seeds, n_seeds, n_out, into, s_off, s_rows, s_peak)
        t5 = cycles()
        if windows_for != 0:
            which = _window_peaks(windows_for, len(keep), seeds[2][n_seeds: n_seeds + len(s_peak)] - n_out)
            windows = room3(windows, n_win, n_win + len(which))
            window_peak = room(window_peak, n_win, n_win + len(which))
            window_peak[n_win: n_win + len(which)] = n_out + which
            _crop_kernel(plane, qi[keep[which]], pj[keep[which]], window_size, windows[n_win: n_win + len(which)])
            n_win += len(which)
        n_out += len(keep)
        n_seeds += len(s_peak)
        t6 = cycles()
        for k, (t_a, t_b) in enumerate(((t0, t1), (t1, t2), (t2, t3), (t3, t4), (t4, t5), (t5, t6))):
            ticks[k] += t_b - t_a
    peak_slice, out_q, out_p, out_layers, out_size, peak_offsets, peak_rows = peaks
    seed_offsets, seed_rows, seed_peak, seed_fallback = seeds
    return (peak_slice[:n_out].copy(), out_q[:n_out].copy(), out_p[:n_out].copy(), out_layers[:n_out].copy(),
            out_size[:n_out].copy(), peak_offsets[: n_out + 1].copy(), peak_rows[: peak_offsets[n_out]].copy(),
            seed_offsets[: n_seeds + 1].copy(), seed_rows[: seed_offsets[n_seeds]].copy(),
            seed_peak[:n_seeds].copy(), seed_fallback[:n_seeds].copy(), windows[:n_win].copy(),
            window_peak[:n_win].copy(), oversized, largest, ticks), point_buffer


@numba.njit(cache=True)
def _representatives(cand_q, cand_p, c_off, c_rows, plane, cand_map, neighbourhood, plateau_clustering):
    """The plateaux' representatives of one slice's maxima: (q/pT bin, phi bin, plateau
    size, and their points as CSR)."""
    if plateau_clustering and len(cand_q):
        rep, size = _cluster_plateaux(plane, cand_q, cand_p, cand_map, neighbourhood)
    else:
        rep = np.arange(len(cand_q))
        size = np.ones(len(cand_q), np.int32)
    offsets, rows = _csr_take(c_off, c_rows, rep)
    return cand_q[rep].astype(np.int64), cand_p[rep].astype(np.int64), size, offsets, rows


@numba.njit(cache=True)
def _ridge_owners(qi, pj, on_line, offsets, rows, plane, cand_map, enabled, ridge_rows, phi_bins, min_shared,
                  mode, point_layer):
    """(each peak's height, the peak it merges into: -1 for a ridge's own)."""
    n = len(qi)
    # the ridge's representative: most layers on an r-z line, then the highest
    height = np.empty(n, np.uint8)
    rank = np.empty(n, np.int64)
    for k in range(n):
        height[k] = plane[qi[k], pj[k]]
        rank[k] = np.int64(on_line[k]) * 256 + height[k]
    if not enabled or n < 2:
        return height, np.full(n, -1, np.int64)
    return height, _merge_kernel(qi, pj, rank, offsets, rows, cand_map, ridge_rows[0], ridge_rows[1], phi_bins,
                                 min_shared, mode, on_line, point_layer)


@numba.njit(cache=True)
def _oversized(offsets, max_peak_points):
    """(peaks with more points than the seed stage takes, the most points of one)."""
    count = 0
    most = 0
    for k in range(len(offsets) - 1):
        m = offsets[k + 1] - offsets[k]
        if m > max_peak_points:
            count += 1
            most = max(most, m)
    return count, most


