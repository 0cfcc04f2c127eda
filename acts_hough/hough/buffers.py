"""Buffers the compiled stages grow as they go: arrays that outlive a loop, reallocated
rarely (each growth at least doubles), never inside the loop that fills them (numba
would count references on every iteration); and the in-place sort of a short run."""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(inline="always")
def room(a, n, need):
    """``a`` with room for ``need`` entries, its first ``n`` kept."""
    if need <= len(a):
        return a
    b = np.empty(max(need, 2 * len(a)), dtype=a.dtype)
    b[:n] = a[:n]
    return b


@numba.njit(inline="always")
def room3(a, n, need):
    """``room`` for an array of 2D items (the windows)."""
    if need <= a.shape[0]:
        return a
    b = np.empty((max(need, 2 * a.shape[0]), a.shape[1], a.shape[2]), dtype=a.dtype)
    b[:n] = a[:n]
    return b


@numba.njit(inline="always")
def sort_run(values, a, b):
    """Sort values[a:b] in place: an insertion sort, for the short and nearly sorted runs
    of one peak's points (np.sort would allocate an array per run)."""
    for s in range(a + 1, b):
        v = values[np.uint64(s)]
        q = s
        while q > a and values[np.uint64(q - 1)] > v:
            values[np.uint64(q)] = values[np.uint64(q - 1)]
            q -= 1
        values[np.uint64(q)] = v
