"""One peak per track across the overlapping eta slices (and within a slice, where
the r-z line says two maxima are one track).

The slices overlap in their points: a point belongs to every slice whose eta
interval its eta range over the luminous region (z0 within +-150 mm) meets, so a
track's points make a peak in its own slice and, with some of them, one in each
neighbour (the plane's (q/pT, phi) is the same in every slice: the peaks sit in the
same bins). The ridge merge (acts_hough.hough.ridges) sees one slice at a time.
This stage runs on the event's peaks after every slice's stages.

Each peak's r-z line is its own seed's (acts_hough.hough.seeds: the points that
passed the cot(theta) cleaning, one per layer): z = z0 + cot(theta) s, s the
transverse arc length at the peak's q/pT, fitted to the seed's points (those with a
coarse z weigh little). Its eta says which slice the track belongs to. The peaks are
taken best first: those whose line lies in their own slice's eta interval
(within ``eta_margin``) before those whose line points elsewhere, then the longest
seed, then the fewer points (the purer bin). A peak merges into a kept one when

- the other is in the same slice or one within ``max_slice_distance``, within
  +-``qpt_window`` x +-``phi_bins`` of it in the plane,
- their lines agree (cot theta within ``cot_tolerance`` x cosh(eta), z0 within
  ``z0_tolerance_mm``),
- at least ``min_shared`` of its seed's points are points of the other peak,
- and (across slices) its own line's eta lies no nearer its own slice's centre than
  the other's (within ``eta_margin``): the line says the track belongs there.

A merged peak leaves the event's peaks; its seeds stay as fallbacks of the peak it
merged into, tried by the CKF after every other seed (as the ridge merge's). A peak
without a seed of its own has no line: it neither merges nor takes others.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.edm import Peaks, PointColumns, Seeds, WindowBatch, csr_take


@dataclass(frozen=True)
class OverlapMergeConfig:
    enabled: bool = True
    #: Slices apart that may hold one track's peaks (0: within a slice only).
    max_slice_distance: int = 1
    #: Half-width of the search window in q/pT (e/GeV) and in phi bins.
    qpt_window: float = 0.09
    phi_bins: int = 12
    #: Lines agree: cot theta within this x cosh(eta), z0 within this (mm).
    cot_tolerance: float = 0.02
    z0_tolerance_mm: float = 10.0
    #: Share of the merged peak's seed points that the other peak must hold.
    min_shared: float = 0.75
    #: Tolerance (in eta) on a line lying in its slice / nearer the other slice.
    eta_margin: float = 0.05
    #: Merge within a slice too (the ridge merge's maxima that one r-z line joins).
    within_slice: bool = True
    #: The peak merged into must hold at least this share of points on the merged
    #: one's line, or as large a share as the merged one holds on it: a track's peak
    #: is not traded for a bin its points share with strays (the truth association
    #: wants more than half of a bin's points from one particle).
    min_purity: float = 0.55
    #: Distance in z (mm) from a line of a point on it; of points with a coarse z.
    line_tolerance_mm: float = 5.0
    coarse_tolerance_mm: float = 54.0

    def __post_init__(self):
        if not 0 <= self.max_slice_distance <= 64:
            raise ValueError(f"max_slice_distance must be between 0 and 64, got {self.max_slice_distance}")
        if self.qpt_window < 0 or self.phi_bins < 0 or self.eta_margin < 0:
            raise ValueError("qpt_window, phi_bins and eta_margin must be >= 0")
        if not self.cot_tolerance >= 0 or not self.z0_tolerance_mm >= 0:
            raise ValueError("cot_tolerance and z0_tolerance_mm must be >= 0")
        if not 0.0 < self.min_shared <= 1.0:
            raise ValueError("min_shared must lie in (0, 1]")
        if not 0.0 <= self.min_purity <= 1.0:
            raise ValueError("min_purity must lie in [0, 1]")
        if not self.line_tolerance_mm >= 0 or not self.coarse_tolerance_mm >= 0:
            raise ValueError("line_tolerance_mm and coarse_tolerance_mm must be >= 0")


@numba.njit(inline="always")
def _arc(r, aq):
    """The transverse arc length at radius r of a curve of curvature aq (= A |q/pT|)."""
    x = r * aq
    return math.asin(min(x, 1.0)) / aq if x > 1e-6 else r


@numba.njit(cache=True)
def _seed_lines(n_peaks, seed_offsets, seed_rows, seed_peak, seed_fallback, r, z, coarse, qpt, curvature):
    """Per peak: (has a seed of its own, z0, cot theta, its seed's index) from a
    weighted straight-line fit of z against the arc length s of its own seed's points."""
    own = np.full(n_peaks, -1, np.int64)
    for k in range(len(seed_peak)):
        if not seed_fallback[k] and own[seed_peak[k]] < 0:
            own[seed_peak[k]] = k
    z0 = np.zeros(n_peaks)
    cot = np.zeros(n_peaks)
    has = np.zeros(n_peaks, np.bool_)
    for p in range(n_peaks):
        k = own[p]
        if k < 0:
            continue
        aq = abs(curvature * qpt[p])
        sw = swx = swy = swxx = swxy = 0.0
        for j in range(seed_offsets[k], seed_offsets[k + 1]):
            q = seed_rows[j]
            s = _arc(r[q], aq)
            w = 1e-3 if coarse[q] else 1.0  # a strip's centre: (54 mm / 3 mm)^-2 or so
            sw += w
            swx += w * s
            swy += w * z[q]
            swxx += w * s * s
            swxy += w * s * z[q]
        det = sw * swxx - swx * swx
        if det <= 1e-9 * sw * swxx:
            continue
        cot[p] = (sw * swxy - swx * swy) / det
        z0[p] = (swy - cot[p] * swx) / sw
        has[p] = True
    return has, z0, cot, own


@numba.njit(inline="always")
def _on_line(rows, a0, a1, z0, cot, r, z, coarse, aq, tol, coarse_tol):
    """How many of the points rows[a0:a1] lie on the line z = z0 + cot s."""
    n = 0
    for j in range(a0, a1):
        q = rows[j]
        if abs(z[q] - z0 - cot * _arc(r[q], aq)) <= (coarse_tol if coarse[q] else tol):
            n += 1
    return n


@numba.njit(inline="always")
def _shared_count(sorted_rows, a0, a1, seed_rows, b0, b1):
    """How many of seed_rows[b0:b1] lie in the sorted run sorted_rows[a0:a1]."""
    n = 0
    for j in range(b0, b1):
        x = seed_rows[j]
        lo, hi = a0, a1
        while lo < hi:
            mid = (lo + hi) >> 1
            if sorted_rows[mid] < x:
                lo = mid + 1
            else:
                hi = mid
        if lo < a1 and sorted_rows[lo] == x:
            n += 1
    return n


@numba.njit(cache=True)
def _merge_order(peak_slice, has, cot, own, seed_offsets, purity, centres, half_width, margin):
    """(the peaks best first, each one's line eta, its distance from its slice's centre):
    a line in its slice's interval first, then the longer seed, then the purer bin."""
    n = len(peak_slice)
    eta = np.zeros(n)
    off_centre = np.zeros(n)
    key = np.empty(n, np.int64)
    for k in range(n):
        if has[k]:
            eta[k] = math.asinh(cot[k])
            off_centre[k] = abs(eta[k] - centres[peak_slice[k]])
        outside = 1 if (not has[k]) or off_centre[k] > half_width + margin else 0
        seed_len = 0 if own[k] < 0 else seed_offsets[own[k] + 1] - seed_offsets[own[k]]
        impure = 1023 - int(purity[k] * 1023.0)
        key[k] = (np.int64(outside) << 40) | (np.int64(255 - min(seed_len, 255)) << 32) | (np.int64(impure) << 16)
    return np.argsort(key, kind="mergesort"), eta, off_centre


@numba.njit(cache=True)
def _phi_index(pj, n_phi):
    """(the peaks by phi bin, where each bin's run starts in it)."""
    by_phi = np.argsort(pj, kind="mergesort")
    first_at = np.zeros(n_phi + 1, np.int64)
    for k in range(len(pj)):
        first_at[pj[k] + 1] += 1
    for j in range(n_phi):
        first_at[j + 1] += first_at[j]
    return by_phi, first_at


@numba.njit(cache=True)
def _overlap_kernel(peak_slice, qi, pj, offsets, rows, has, z0, cot, own, seed_offsets, seed_rows, centres,
                    half_width, row_lo, row_hi, n_phi, max_dist, phi_bins, cot_tol, z0_tol, min_shared, margin,
                    within, r, z, coarse, abs_aq, min_purity, tol, coarse_tol):
    n = len(qi)
    into = np.full(n, -1, np.int64)
    if n < 2:
        return into
    purity = np.zeros(n)  # the share of a peak's points on its own line
    for k in range(n):
        if has[k]:
            purity[k] = _on_line(rows, offsets[k], offsets[k + 1], z0[k], cot[k], r, z, coarse, abs_aq[k], tol,
                                 coarse_tol) / max(offsets[k + 1] - offsets[k], 1)
    order, eta, off_centre = _merge_order(peak_slice, has, cot, own, seed_offsets, purity, centres, half_width,
                                          margin)
    srt = rows.copy()
    for k in range(n):
        srt[offsets[k]:offsets[k + 1]] = np.sort(rows[offsets[k]:offsets[k + 1]])
    by_phi, first_at = _phi_index(pj, n_phi)
    kept = np.zeros(n, np.bool_)
    position = np.empty(n, np.int64)  # a kept peak's place in the order
    for t in range(n):
        k = order[t]
        position[k] = t
        if not has[k]:
            kept[k] = True
            continue
        best = -1
        best_t = n
        b0 = seed_offsets[own[k]]
        b1 = seed_offsets[own[k] + 1]
        tol_cot = cot_tol * math.cosh(eta[k])
        for dj in range(-phi_bins, phi_bins + 1):
            j = pj[k] + dj
            if j < 0:
                j += n_phi
            elif j >= n_phi:
                j -= n_phi
            for u in range(first_at[j], first_at[j + 1]):
                o = by_phi[u]
                if not kept[o] or not has[o] or position[o] >= best_t:
                    continue
                ds = abs(np.int64(peak_slice[o]) - np.int64(peak_slice[k]))
                if ds > max_dist or (ds == 0 and not within):
                    continue
                if qi[o] < row_lo[qi[k]] or qi[o] > row_hi[qi[k]]:
                    continue
                if abs(cot[o] - cot[k]) > tol_cot or abs(z0[o] - z0[k]) > z0_tol:
                    continue
                if ds > 0 and abs(eta[k] - centres[peak_slice[o]]) > off_centre[k] + margin:
                    continue
                common = _shared_count(srt, offsets[o], offsets[o + 1], seed_rows, b0, b1)
                if common < min_shared * (b1 - b0):
                    continue
                size_o = max(offsets[o + 1] - offsets[o], 1)
                held = _on_line(rows, offsets[o], offsets[o + 1], z0[k], cot[k], r, z, coarse, abs_aq[o], tol,
                                coarse_tol) / size_o
                if held < min(purity[k], min_purity):
                    continue
                best = o
                best_t = position[o]
        if best >= 0:
            into[k] = best
        else:
            kept[k] = True
    return into


def overlap_owners(peaks: Peaks, seeds: Seeds, columns: PointColumns, curvature: float, centres, half_width: float,
                   qpt_edges, n_phi: int, config: OverlapMergeConfig = OverlapMergeConfig()) -> np.ndarray:
    """The peak each of an event's peaks merges into (-1: it stays).

    ``curvature``: the plane's A (phi = phi_s + asin(r A q/pT)); ``centres`` and
    ``half_width``: the slices' eta intervals; ``qpt_edges``, ``n_phi``: the plane's
    binning."""
    n = len(peaks)
    if not config.enabled or n < 2 or len(seeds) == 0:
        return np.full(n, -1, np.int64)
    fallback = np.zeros(len(seeds), np.bool_) if seeds.fallback is None else np.asarray(seeds.fallback, np.bool_)
    seed_offsets = np.asarray(seeds.offsets, np.int64)
    seed_rows = np.asarray(seeds.rows, np.int64)
    has, z0, cot, own = _seed_lines(n, seed_offsets, seed_rows, np.asarray(seeds.peak, np.int64), fallback,
                                    columns.r, columns.z, columns.coarse, np.asarray(peaks.qpt, np.float64),
                                    float(curvature))
    edges = np.asarray(qpt_edges, np.float64)
    mids = 0.5 * (edges[1:] + edges[:-1])
    row_lo = np.searchsorted(mids, mids - config.qpt_window - 1e-12, side="left").astype(np.int64)
    row_hi = (np.searchsorted(mids, mids + config.qpt_window + 1e-12, side="right") - 1).astype(np.int64)
    return _overlap_kernel(np.asarray(peaks.slice, np.int64), np.asarray(peaks.qpt_bin, np.int64),
                           np.asarray(peaks.phi_bin, np.int64), np.asarray(peaks.offsets, np.int64),
                           np.asarray(peaks.rows, np.int64), has, z0, cot, own, seed_offsets, seed_rows,
                           np.asarray(centres, np.float64), float(half_width), row_lo, row_hi, int(n_phi),
                           int(config.max_slice_distance), int(config.phi_bins), float(config.cot_tolerance),
                           float(config.z0_tolerance_mm), float(config.min_shared), float(config.eta_margin),
                           bool(config.within_slice), columns.r, columns.z, columns.coarse,
                           np.abs(float(curvature) * np.asarray(peaks.qpt, np.float64)), float(config.min_purity),
                           float(config.line_tolerance_mm), float(config.coarse_tolerance_mm))


def apply_merge(into: np.ndarray, peaks: Peaks, seeds: Seeds, windows: WindowBatch | None):
    """(peaks, seeds, windows) with the merged peaks (``into >= 0``) left out: their
    seeds become fallbacks of the peak they merged into, their windows go."""
    into = np.asarray(into, np.int64)
    n = len(into)
    if n == 0 or not np.any(into >= 0):
        return peaks, seeds, windows
    stays = into < 0
    owner = np.where(stays, np.arange(n), into)
    if np.any(~stays[owner]):
        raise ValueError("a peak merged into a peak that merged itself")
    new_index = np.cumsum(stays) - 1
    keep = np.flatnonzero(stays)
    offsets, rows = csr_take(peaks.offsets, peaks.rows, keep)
    merged_peaks = Peaks(
        slice=peaks.slice[keep], qpt_bin=peaks.qpt_bin[keep], phi_bin=peaks.phi_bin[keep], qpt=peaks.qpt[keep],
        phi=peaks.phi[keep], n_layers=peaks.n_layers[keep], plateau_size=peaks.plateau_size[keep],
        offsets=offsets, rows=rows, score=peaks.score[keep], kept=peaks.kept[keep])
    fallback = np.zeros(len(seeds), bool) if seeds.fallback is None else np.asarray(seeds.fallback, bool)
    seed_peak = np.asarray(seeds.peak, np.int64)
    new_seeds = Seeds(seeds.offsets, seeds.rows, new_index[owner[seed_peak]], fallback | ~stays[seed_peak])
    if windows is not None and windows.peak is not None:
        w = np.flatnonzero(stays[windows.peak])
        windows = WindowBatch(windows.images[w], windows.qpt[w], new_index[windows.peak[w]],
                              None if windows.features is None else windows.features[w])
    return merged_peaks, new_seeds, windows
