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

from typing import NamedTuple

import numba
import numpy as np

from acts_hough.hough.bits import cycles, mask_dtype
from acts_hough.hough.fill import (
    _fill_kernel,
    _with_wrap_copies,
    curve_arguments,
    layer_bits,
    word_lanes,
)
from acts_hough.hough.plateaux import _cluster_plateaux
from acts_hough.hough.ridges import _merge_kernel
from acts_hough.hough.rzcheck import _rz_kernel, rz_cells
from acts_hough.hough.seeds import _build_seeds_kernel, seed_params
from acts_hough.hough.windows import _crop_kernel

#: windows: of no peak, of the peaks with a seed, of every peak
WINDOWS_NONE, WINDOWS_SEEDED, WINDOWS_ALL = 0, 1, 2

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
    parts = []
    n_layers = 1
    for rows in members:
        if len(rows) == 0:
            parts.append(None)
            continue
        p, rr, lay, source, pad = _with_wrap_copies(phi[rows], r[rows], layer[rows], accumulator)
        # by layer (stable): the points of a maximum come out grouped by layer, in row order
        order = np.argsort(lay, kind="stable")
        lay = lay[order]
        n_layers = max(n_layers, len(np.unique(lay)))
        parts.append((p[order], rr[order], lay, rows[source[order]], pad))
    dtype = mask_dtype(n_layers)  # one mask width for the event: one compiled variant
    start = np.zeros(len(members) + 1, np.int64)
    start[1:] = np.cumsum([0 if q is None else len(q[0]) for q in parts])
    pads = np.array([0 if q is None else q[4] for q in parts], np.int64)

    def joined(i, dt):
        chunks = [q[i] for q in parts if q is not None]
        return np.ascontiguousarray(np.concatenate(chunks).astype(dt, copy=False) if chunks else np.zeros(0, dt))

    bits = [layer_bits(q[2]).astype(dtype) for q in parts if q is not None]
    bit = np.ascontiguousarray(np.concatenate(bits) if bits else np.zeros(0, dtype))
    spread, lane_masks = word_lanes(dtype)
    return SliceInputs(start, pads, joined(0, np.float64), joined(1, np.float64), bit,
                       bit.astype(np.uint64) * spread, lane_masks, joined(3, np.int64))


class SliceOutputs(NamedTuple):
    """The peaks, seeds and windows of a set of slices, in slice order (numpy arrays)."""

    peak_slice: np.ndarray
    qpt_bin: np.ndarray
    phi_bin: np.ndarray
    n_layers: np.ndarray
    plateau_size: np.ndarray
    peak_offsets: np.ndarray
    peak_rows: np.ndarray
    seed_offsets: np.ndarray
    seed_rows: np.ndarray
    seed_peak: np.ndarray
    seed_fallback: np.ndarray
    windows: np.ndarray
    window_peak: np.ndarray
    oversized: int  # peaks with more points than the seed stage takes
    largest: int  # the most points of one of them
    ticks: np.ndarray  # time stamp counter ticks per TIMED_STAGES entry


def run_slices(slices, inputs: SliceInputs, columns, params: SliceParams, cache: SliceCache, window_size: int,
               windows_for: int) -> SliceOutputs:
    """The stages of the given slices, in one compiled call."""
    out, cache.rows = _slices_kernel(np.asarray(slices, np.int64), *inputs, *columns, *params, cache.plane,
                                     cache.cand_map, cache.rows, window_size, windows_for)
    return SliceOutputs(*out)


@numba.njit(inline="always")
def _room(a, n, need):
    """``a`` with room for ``need`` entries, its first ``n`` kept."""
    if need <= len(a):
        return a
    b = np.empty(max(need, 2 * len(a)), dtype=a.dtype)
    b[:n] = a[:n]
    return b


@numba.njit(inline="always")
def _csr_take(offsets, rows, idx):
    """The CSR sub-table of the groups ``idx`` (in that order)."""
    new_offsets = np.zeros(len(idx) + 1, dtype=np.int64)
    for k in range(len(idx)):
        new_offsets[k + 1] = new_offsets[k] + offsets[idx[k] + 1] - offsets[idx[k]]
    out = np.empty(new_offsets[-1], dtype=rows.dtype)
    for k in range(len(idx)):
        a = offsets[idx[k]]
        out[new_offsets[k]: new_offsets[k + 1]] = rows[a: offsets[idx[k] + 1]]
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
    peak_slice = np.empty(1024, np.int16)
    out_q = np.empty(1024, np.int32)
    out_p = np.empty(1024, np.int32)
    out_layers = np.empty(1024, np.uint8)
    out_size = np.empty(1024, np.int32)
    peak_offsets = np.zeros(1025, np.int64)
    peak_rows = np.empty(8192, np.int64)
    n_seeds = 0
    seed_offsets = np.zeros(1025, np.int64)
    seed_rows = np.empty(8192, np.int64)
    seed_peak = np.empty(1024, np.int64)
    seed_fallback = np.empty(1024, np.bool_)
    n_win = 0
    windows = np.empty((64, window_size, window_size), np.uint8)
    window_peak = np.empty(64, np.int64)
    oversized = 0
    largest = 0
    max_peak_points = seed_par[-1]
    ticks = np.zeros(6, np.int64)
    point_buffer = cache_rows
    for s in slices:
        a, b = start[s], start[s + 1]
        if a == b:
            continue
        t0 = cycles()
        cand_q, cand_p, c_off, point_buffer = _fill_kernel(phi[a:b], r[a:b], bit[a:b], spread_bit[a:b],
                                                            lane_masks, source[a:b], qpt_samples, curvature,
                                                            exact, ext, centre, pad[s], thresholds[s],
                                                            neighbourhood, plane, point_buffer)
        c_rows = point_buffer[: c_off[-1]]
        t1 = cycles()
        if plateau_clustering and len(cand_q):
            rep, size = _cluster_plateaux(plane, cand_q, cand_p, cand_map, neighbourhood)
        else:
            rep = np.arange(len(cand_q))
            size = np.ones(len(cand_q), np.int32)
        qi = cand_q[rep].astype(np.int64)
        pj = cand_p[rep].astype(np.int64)
        offsets, rows = _csr_take(c_off, c_rows, rep)
        n = len(qi)
        t2 = cycles()
        on_line = np.zeros(n, np.uint8)
        if rz_enabled and n:
            on_line = _rz_kernel(offsets, rows, c_layer, c_r, c_z, c_coarse, qpt_centres[qi], curvature, rz_z0_max,
                                 rz_z0_bins, rz_origin[s], rz_fine_width[s], rz_factors, rz_n_cots[s],
                                 rz_tolerances[0], rz_tolerances[1], rz_need[s])
            ok = np.flatnonzero(on_line >= rz_need[s])
            if len(ok) < n:
                qi, pj, size, on_line = qi[ok], pj[ok], size[ok], on_line[ok]
                offsets, rows = _csr_take(offsets, rows, ok)
                n = len(qi)
        t3 = cycles()
        # the ridge's representative: most layers on an r-z line, then the highest
        height = np.empty(n, np.uint8)
        rank = np.empty(n, np.int64)
        for k in range(n):
            height[k] = plane[qi[k], pj[k]]
            rank[k] = np.int64(on_line[k]) * 256 + height[k]
        into = np.full(n, -1, np.int64)
        if ridges_enabled and n >= 2:
            into = _merge_kernel(qi, pj, rank, offsets, rows, cand_map, ridge_rows[0], ridge_rows[1],
                                 ridge_phi_bins, ridge_min_shared, ridge_mode, on_line, c_layer)
        t4 = cycles()
        # every maximum gives a seed; those merged into a ridge are its fallbacks
        for k in range(n):
            m = offsets[k + 1] - offsets[k]
            if m > max_peak_points:
                oversized += 1
                largest = max(largest, m)
        s_off, s_rows, s_peak = _build_seeds_kernel(offsets, rows, qpt_centres[qi], phi_centres[pj], columns,
                                                    seed_par)
        new_index = np.empty(n, np.int64)
        kept = 0
        for k in range(n):
            new_index[k] = kept
            kept += into[k] < 0
        keep = np.flatnonzero(into < 0)
        if len(keep) < n:
            offsets, rows = _csr_take(offsets, rows, keep)
        # append the slice's peaks
        peak_slice = _room(peak_slice, n_out, n_out + kept)
        out_q = _room(out_q, n_out, n_out + kept)
        out_p = _room(out_p, n_out, n_out + kept)
        out_layers = _room(out_layers, n_out, n_out + kept)
        out_size = _room(out_size, n_out, n_out + kept)
        peak_offsets = _room(peak_offsets, n_out + 1, n_out + kept + 1)
        base = peak_offsets[n_out]
        peak_rows = _room(peak_rows, base, base + len(rows))
        for t in range(kept):
            k = keep[t]
            peak_slice[n_out + t] = s
            out_q[n_out + t] = qi[k]
            out_p[n_out + t] = pj[k]
            out_layers[n_out + t] = height[k]
            out_size[n_out + t] = size[k]
            peak_offsets[n_out + t + 1] = base + offsets[t + 1]
        peak_rows[base: base + len(rows)] = rows
        # append its seeds, each pointing at its ridge's peak
        ns = len(s_peak)
        seed_offsets = _room(seed_offsets, n_seeds + 1, n_seeds + ns + 1)
        seed_peak = _room(seed_peak, n_seeds, n_seeds + ns)
        seed_fallback = _room(seed_fallback, n_seeds, n_seeds + ns)
        sbase = seed_offsets[n_seeds]
        seed_rows = _room(seed_rows, sbase, sbase + len(s_rows))
        for t in range(ns):
            k = s_peak[t]
            owner = k if into[k] < 0 else into[k]
            seed_peak[n_seeds + t] = n_out + new_index[owner]
            seed_fallback[n_seeds + t] = into[k] >= 0
            seed_offsets[n_seeds + t + 1] = sbase + s_off[t + 1]
        seed_rows[sbase: sbase + len(s_rows)] = s_rows
        t5 = cycles()
        # the windows of the peaks that need one
        if windows_for != 0:
            want = np.zeros(kept, np.bool_)
            if windows_for == 2:
                want[:] = True
            else:
                for t in range(ns):
                    want[seed_peak[n_seeds + t] - n_out] = True
            which = np.flatnonzero(want)
            windows = _room3(windows, n_win, n_win + len(which))
            window_peak = _room(window_peak, n_win, n_win + len(which))
            wq = np.empty(len(which), np.int64)
            wp = np.empty(len(which), np.int64)
            for t in range(len(which)):
                wq[t] = qi[keep[which[t]]]
                wp[t] = pj[keep[which[t]]]
                window_peak[n_win + t] = n_out + which[t]
            _crop_kernel(plane, wq, wp, window_size, windows[n_win: n_win + len(which)])
            n_win += len(which)
        n_out += kept
        n_seeds += ns
        t6 = cycles()
        ticks[0] += t1 - t0
        ticks[1] += t2 - t1
        ticks[2] += t3 - t2
        ticks[3] += t4 - t3
        ticks[4] += t5 - t4
        ticks[5] += t6 - t5
    return (peak_slice[:n_out].copy(), out_q[:n_out].copy(), out_p[:n_out].copy(), out_layers[:n_out].copy(),
            out_size[:n_out].copy(), peak_offsets[: n_out + 1].copy(), peak_rows[: peak_offsets[n_out]].copy(),
            seed_offsets[: n_seeds + 1].copy(), seed_rows[: seed_offsets[n_seeds]].copy(),
            seed_peak[:n_seeds].copy(), seed_fallback[:n_seeds].copy(), windows[:n_win].copy(),
            window_peak[:n_win].copy(), oversized, largest, ticks), point_buffer


@numba.njit(inline="always")
def _room3(a, n, need):
    if need <= a.shape[0]:
        return a
    b = np.empty((max(need, 2 * a.shape[0]), a.shape[1], a.shape[2]), dtype=a.dtype)
    b[:n] = a[:n]
    return b


def empty_outputs(window_size: int) -> SliceOutputs:
    """SliceOutputs of no slice."""
    z = np.zeros(0, np.int64)
    return SliceOutputs(np.zeros(0, np.int16), np.zeros(0, np.int32), np.zeros(0, np.int32), np.zeros(0, np.uint8),
                        np.zeros(0, np.int32), np.zeros(1, np.int64), z, np.zeros(1, np.int64), z, z,
                        np.zeros(0, bool), np.zeros((0, window_size, window_size), np.uint8), z, 0, 0,
                        np.zeros(len(TIMED_STAGES), np.int64))


def join_outputs(parts) -> SliceOutputs:
    """SliceOutputs of consecutive groups of slices, end to end."""
    first_peak = np.cumsum([0] + [len(p.qpt_bin) for p in parts[:-1]])

    def offsets(name):
        ends = [getattr(p, name)[1:] + base for p, base in
                zip(parts, np.cumsum([0] + [getattr(q, name)[-1] for q in parts[:-1]]), strict=True)]
        return np.concatenate([np.zeros(1, np.int64)] + ends)

    def cat(name):
        return np.concatenate([getattr(p, name) for p in parts])

    return SliceOutputs(
        cat("peak_slice"), cat("qpt_bin"), cat("phi_bin"), cat("n_layers"), cat("plateau_size"),
        offsets("peak_offsets"), cat("peak_rows"), offsets("seed_offsets"), cat("seed_rows"),
        np.concatenate([p.seed_peak + f for p, f in zip(parts, first_peak, strict=True)]), cat("seed_fallback"),
        cat("windows"), np.concatenate([p.window_peak + f for p, f in zip(parts, first_peak, strict=True)]),
        sum(p.oversized for p in parts), max(p.largest for p in parts), sum(p.ticks for p in parts))
