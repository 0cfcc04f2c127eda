"""The slices' peaks, seeds and windows gathered into the event's arrays, inside the
compiled call (acts_hough.hough.pipeline) and, for slices run on several threads,
joined after it."""

from __future__ import annotations

from typing import NamedTuple

import numba
import numpy as np

from acts_hough.hough.buffers import room

#: windows: of no peak, of the peaks with a seed, of every peak
WINDOWS_NONE, WINDOWS_SEEDED, WINDOWS_ALL = 0, 1, 2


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


@numba.njit(cache=True)
def _append_peaks(peaks, n_out, s, keep, qi, pj, height, size, offsets, rows):
    """The event's peak arrays with slice s's kept peaks after the first ``n_out``."""
    peak_slice, out_q, out_p, out_layers, out_size, peak_offsets, peak_rows = peaks
    kept = len(keep)
    peak_slice = room(peak_slice, n_out, n_out + kept)
    out_q = room(out_q, n_out, n_out + kept)
    out_p = room(out_p, n_out, n_out + kept)
    out_layers = room(out_layers, n_out, n_out + kept)
    out_size = room(out_size, n_out, n_out + kept)
    peak_offsets = room(peak_offsets, n_out + 1, n_out + kept + 1)
    base = peak_offsets[n_out]
    peak_rows = room(peak_rows, base, base + len(rows))
    for t in range(kept):
        k = keep[t]
        peak_slice[n_out + t] = s
        out_q[n_out + t] = qi[k]
        out_p[n_out + t] = pj[k]
        out_layers[n_out + t] = height[k]
        out_size[n_out + t] = size[k]
        peak_offsets[n_out + t + 1] = base + offsets[t + 1]
    peak_rows[base: base + len(rows)] = rows
    return peak_slice, out_q, out_p, out_layers, out_size, peak_offsets, peak_rows


@numba.njit(cache=True)
def _append_seeds(seeds, n_seeds, n_out, into, s_off, s_rows, s_peak):
    """The event's seed arrays with a slice's seeds after the first ``n_seeds``, each
    pointing at its ridge's peak (the slice's peaks start at ``n_out``); those of a
    maximum merged into a ridge are its fallbacks."""
    seed_offsets, seed_rows, seed_peak, seed_fallback = seeds
    new_index = np.cumsum(into < 0) - 1  # a kept peak's index among the kept
    ns = len(s_peak)
    seed_offsets = room(seed_offsets, n_seeds + 1, n_seeds + ns + 1)
    seed_peak = room(seed_peak, n_seeds, n_seeds + ns)
    seed_fallback = room(seed_fallback, n_seeds, n_seeds + ns)
    sbase = seed_offsets[n_seeds]
    seed_rows = room(seed_rows, sbase, sbase + len(s_rows))
    for t in range(ns):
        k = s_peak[t]
        owner = k if into[k] < 0 else into[k]
        seed_peak[n_seeds + t] = n_out + new_index[owner]
        seed_fallback[n_seeds + t] = into[k] >= 0
        seed_offsets[n_seeds + t + 1] = sbase + s_off[t + 1]
    seed_rows[sbase: sbase + len(s_rows)] = s_rows
    return seed_offsets, seed_rows, seed_peak, seed_fallback


@numba.njit(cache=True)
def _window_peaks(windows_for, n_kept, seed_peak):
    """The kept peaks (of one slice) that get a window: all, or those with a seed."""
    want = np.zeros(n_kept, np.bool_)
    if windows_for == WINDOWS_ALL:
        want[:] = True
    else:
        for k in seed_peak:
            want[k] = True
    return np.flatnonzero(want)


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
