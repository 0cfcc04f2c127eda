"""Merging the maxima of one ridge: one peak per track, not one per local maximum.

A track's layer-count peak is a ridge, not a point: module overlaps, multiple
scattering and the q/pT binning widen it, and it shows several local maxima that
the 3 x 3 test and the plateau clustering keep apart (up to ~10 q/pT and ~15 phi
bins from the highest one). Those maxima are made of the same points. So are the
fake maxima that a track's points make with a few random ones beside it.

Here the peaks of a slice are taken best first (most layers on an r-z line, then
the highest); a peak is merged into (dropped in favour of) a better one already
kept within +-``qpt_window`` (e/GeV) x +-``phi_bins`` bins when at least
``min_shared`` (90%) of its points are the other's: it brings almost nothing of its
own. Equal ranks are taken with the smaller point set first, the purer one. The
kept peaks keep their own points. Merging on the union of both point sets instead
(``overlap="union"``) merges more, and costs efficiency (NOTES.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.hough.bits import bit_window, lowest_bit, popcount
from acts_hough.hough.buffers import sort_run


@dataclass(frozen=True)
class RidgeMergeConfig:
    enabled: bool = True
    #: Half-width of the search window in q/pT (e/GeV): 8 of the coarse bins. A stiff
    #: track's ridge is as long in q/pT as a soft one's, so in the fine bins of the
    #: stiff tracks the window spans more bins.
    qpt_window: float = 0.09
    #: Half-width of the search window in phi bins.
    phi_bins: int = 12
    #: Shared points needed to merge, over the union of both peaks' points
    #: (``overlap="union"``) or over the points of the lower-ranked one ("lower":
    #: it is merged when it brings little of its own); "line": merged when the
    #: shared points hold as many layers as its r-z line (its strays aside).
    min_shared: float = 0.9
    overlap: str = "lower"

    def __post_init__(self):
        if self.qpt_window < 0 or self.phi_bins < 0:
            raise ValueError("qpt_window and phi_bins must be >= 0")
        if not 0.0 < self.min_shared <= 1.0:
            raise ValueError("min_shared must lie in (0, 1]")
        if self.overlap not in ("union", "lower", "line"):
            raise ValueError(f"overlap must be 'union', 'lower' or 'line', got {self.overlap!r}")

    def qpt_rows(self, qpt_edges) -> tuple[np.ndarray, np.ndarray]:
        """Per q/pT row, the first and last row whose centre lies within the window."""
        edges = np.asarray(qpt_edges, np.float64)
        centres = 0.5 * (edges[1:] + edges[:-1])
        lo = np.searchsorted(centres, centres - self.qpt_window - 1e-12, side="left")
        hi = np.searchsorted(centres, centres + self.qpt_window + 1e-12, side="right") - 1
        return lo.astype(np.int64), hi.astype(np.int64)


@numba.njit(inline="always")
def _shared(rows, point_layer, a0, a1, b0, b1, with_layers):
    """Common entries of the sorted runs rows[a0:a1] and rows[b0:b1], and (with_layers)
    the bit mask of their layers."""
    n = 0
    bits = np.uint64(0)
    while a0 < a1 and b0 < b1:
        x = rows[a0]
        y = rows[b0]
        if x == y:
            n += 1
            if with_layers:
                bits |= np.uint64(1) << np.uint64(point_layer[x] & 63)
            a0 += 1
            b0 += 1
        elif x < y:
            a0 += 1
        else:
            b0 += 1
    return n, bits


@numba.njit(nogil=True, cache=True)
def _merge_kernel(qi, pj, rank, offsets, rows, kept_map, row_lo, row_hi, wp, min_shared, mode,
                  on_line, point_layer):
    n = len(qi)
    n_qpt, n_phi = kept_map.shape
    size = offsets[1:] - offsets[:-1]
    srt = rows.copy()
    for k in range(n):
        sort_run(srt, offsets[k], offsets[k + 1])
    # highest first; then the smaller point set; then scan order
    key = np.empty(n, dtype=np.int64)
    for k in range(n):
        key[k] = ((65535 - np.int64(rank[k])) << 40) | (np.int64(min(size[k], 65535)) << 24) | k
    order = np.argsort(key)
    into = np.full(n, -1, dtype=np.int64)
    keep = np.zeros(n, dtype=np.bool_)
    # which bins of kept_map hold a kept peak, a bit each: a window's row is one or two
    # words to test, and only its kept peaks are looked up (they are sparse)
    kept_bits = np.zeros((n_qpt, (n_phi >> 6) + 2), dtype=np.uint64)
    for t in range(n):
        k = order[t]
        i = qi[k]
        j = pj[k]
        b0 = offsets[k]
        b1 = offsets[k + 1]
        merged = False
        # the window's bins in the order of dj = -wp .. wp: one run, or two where it wraps
        lo1, hi1, lo2, hi2 = j - wp, j + wp, 1, 0
        if lo1 < 0:
            lo1, hi1, lo2, hi2 = lo1 + n_phi, n_phi - 1, 0, j + wp
        elif hi1 >= n_phi:
            lo1, hi1, lo2, hi2 = lo1, n_phi - 1, 0, hi1 - n_phi
        for ii in range(row_lo[i], row_hi[i] + 1):
            o = _first_merge(kept_bits[ii], lo1, hi1, kept_map[ii], srt, point_layer, offsets, size, b0, b1,
                             k, min_shared, mode, on_line)
            if o < 0 and lo2 <= hi2:
                o = _first_merge(kept_bits[ii], lo2, hi2, kept_map[ii], srt, point_layer, offsets, size, b0, b1,
                                 k, min_shared, mode, on_line)
            if o >= 0:
                merged = True
                into[k] = o
                break
        if not merged:
            keep[k] = True
            kept_map[i, j] = k
            kept_bits[i, j >> 6] |= np.uint64(1) << np.uint64(j & 63)
    for k in range(n):
        if keep[k]:
            kept_map[qi[k], pj[k]] = -1  # leave the scratch map clean
    return into


@numba.njit(inline="always")
def _first_merge(row_bits, lo, hi, row_map, srt, point_layer, offsets, size, b0, b1, k, min_shared, mode,
                 on_line):
    """The first kept peak in bins lo..hi of one row (in bin order) that peak k merges
    into, or -1."""
    j0 = lo
    while j0 <= hi:
        hits = bit_window(row_bits, j0, min(j0 + 63, hi))
        while hits:
            jj = j0 + lowest_bit(hits)
            hits &= hits - np.uint64(1)
            o = row_map[jj]
            common, bits = _shared(srt, point_layer, offsets[o], offsets[o + 1], b0, b1, mode == 2)
            if mode == 2:  # every layer of its r-z line is shared
                ok = popcount(bits) >= on_line[k]
            else:
                base = size[o] + size[k] - common if mode == 0 else size[k]
                ok = common >= min_shared * base
            if ok:
                return o
        j0 += 64
    return -1


def merge_ridges(qi, pj, rank, offsets, rows, qpt_edges, n_phi: int,
                 config: RidgeMergeConfig = RidgeMergeConfig(), kept_map=None, on_line=None,
                 point_layer=None) -> np.ndarray:
    """The peak each peak of one slice merges into (-1: it stays, the ridge's own).

    ``rank`` orders the peaks, best first (the layer count, or better a count of
    consistent layers); equal ranks take the smaller point set first.
    ``offsets``/``rows``: the points of each peak (CSR); ``qpt_edges`` the plane's q/pT
    bin edges. ``kept_map`` is an optional
    int32 (n_qpt, n_phi) scratch plane filled with -1 (it is left that way).
    """
    n = len(qi)
    if not config.enabled or n < 2:
        return np.full(n, -1, dtype=np.int64)
    if kept_map is None:
        kept_map = np.full((len(qpt_edges) - 1, n_phi), -1, dtype=np.int32)
    return _merge_kernel(np.asarray(qi, np.int64), np.asarray(pj, np.int64), np.asarray(rank, np.int64),
                         np.asarray(offsets, np.int64), np.asarray(rows, np.int64), kept_map,
                         *config.qpt_rows(qpt_edges), config.phi_bins, config.min_shared,
                         ("union", "lower", "line").index(config.overlap),
                         np.zeros(n, np.uint8) if on_line is None else np.asarray(on_line, np.uint8),
                         np.zeros(1, np.int64) if point_layer is None else np.asarray(point_layer, np.int64))
