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

from acts_hough.edm import COARSE_Z, Peaks, PointColumns, Seeds, WindowBatch, csr_take
from acts_hough.hough.rzcheck import RzCheckConfig
from acts_hough.hough.rzlines import rz_lines
from acts_hough.hough.slicing import EtaSliceConfig

#: Layers a line of the r-z test must hold to stand for a peak without a seed.
MIN_LINE_LAYERS = 4


@dataclass(frozen=True)
class OverlapMergeConfig:
    #: Off by default: on issue 29's three test samples it halves the peaks per
    #: particle but hands the CKF as many seeds (the merged peaks' stay, as fallbacks)
    #: and loses a few particles (NOTES.md, "Overlap merge (issue 29)").
    enabled: bool = False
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
    #: The peak merged into must hold more than half of its points on the merged
    #: one's line (the truth association's majority: a track's peak is not traded for
    #: a bin its points share with strays), and this share of them or no more points
    #: off it than the merged one ...
    min_purity: float = 0.5
    #: ... or a share of points on the line at least this much above the merged
    #: one's (a bin of strays merges into a purer one, and no particle is lost).
    purer_by: float = 0.0
    #: Share of the merged peak's seed points that must lie on the other's line.
    min_on_line: float = 0.0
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
        if not (0.0 <= self.min_purity <= 1.0 and 0.0 <= self.min_on_line <= 1.0 and 0.0 <= self.purer_by <= 1.0):
            raise ValueError("min_purity, min_on_line and purer_by must lie in [0, 1]")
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
    for k in range(len(seed_peak)):  # without one: its ridge's first fallback
        if own[seed_peak[k]] < 0:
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
            w = 1e-3 if coarse[q] == COARSE_Z else 1.0  # a strip's centre: (54 mm / 3 mm)^-2 or so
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
def _near_line(q, z0, cot, r, z, coarse, aq, tol, coarse_tol):
    """Point q lies on the line z = z0 + cot s (within its tolerance)."""
    return abs(z[q] - z0 - cot * _arc(r[q], aq)) <= (coarse_tol if coarse[q] == COARSE_Z else tol)


@numba.njit(inline="always")
def _on_line(rows, a0, a1, z0, cot, r, z, coarse, aq, tol, coarse_tol):
    """How many of the points rows[a0:a1] lie on the line z = z0 + cot s."""
    n = 0
    for j in range(a0, a1):
        if _near_line(rows[j], z0, cot, r, z, coarse, aq, tol, coarse_tol):
            n += 1
    return n


@numba.njit(cache=True)
def _line_points(offsets, rows, seed_offsets, seed_rows, own, z0, cot, r, z, coarse, abs_aq, tol, coarse_tol):
    """Per peak, the points of its line (CSR): its seed's, or, for a peak without a seed,
    its points on its r-z test's line."""
    n = len(offsets) - 1
    out_offsets = np.zeros(n + 1, np.int64)
    out = np.empty(len(rows) + len(seed_rows), np.int64)
    c = 0
    for k in range(n):
        if own[k] >= 0:
            for j in range(seed_offsets[own[k]], seed_offsets[own[k] + 1]):
                out[c] = seed_rows[j]
                c += 1
        else:
            for j in range(offsets[k], offsets[k + 1]):
                q = rows[j]
                if _near_line(q, z0[k], cot[k], r, z, coarse, abs_aq[k], tol, coarse_tol):
                    out[c] = q
                    c += 1
        out_offsets[k + 1] = c
    return out_offsets, out[:c]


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
def _merge_order(peak_slice, has, cot, line_offsets, purity, centres, half_width, margin):
    """(the peaks best first, each one's line eta, its distance from its slice's centre):
    a line in its slice's interval first, then the more points on it, then the purer bin."""
    n = len(peak_slice)
    eta = np.zeros(n)
    off_centre = np.zeros(n)
    key = np.empty(n, np.int64)
    for k in range(n):
        if has[k]:
            eta[k] = math.asinh(cot[k])
            off_centre[k] = abs(eta[k] - centres[peak_slice[k]])
        outside = 1 if (not has[k]) or off_centre[k] > half_width + margin else 0
        seed_len = line_offsets[k + 1] - line_offsets[k]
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
def _overlap_kernel(peak_slice, qi, pj, offsets, rows, has, z0, cot, line_offsets, line_rows, centres,
                    half_width, row_lo, row_hi, n_phi, max_dist, phi_bins, cot_tol, z0_tol, min_shared, margin,
                    within, r, z, coarse, abs_aq, min_purity, tol, coarse_tol, min_on_line, purer_by):
    n = len(qi)
    into = np.full(n, -1, np.int64)
    if n < 2:
        return into
    purity = np.zeros(n)  # the share of a peak's points on its own line
    off_line = np.zeros(n, np.int64)  # and how many lie off it
    for k in range(n):
        if has[k]:
            m = offsets[k + 1] - offsets[k]
            on = _on_line(rows, offsets[k], offsets[k + 1], z0[k], cot[k], r, z, coarse, abs_aq[k], tol, coarse_tol)
            purity[k] = on / max(m, 1)
            off_line[k] = m - on
    order, eta, off_centre = _merge_order(peak_slice, has, cot, line_offsets, purity, centres, half_width, margin)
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
        b0 = line_offsets[k]
        b1 = line_offsets[k + 1]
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
                # one line: this seed's points lie on the other's
                if _on_line(line_rows, b0, b1, z0[o], cot[o], r, z, coarse, abs_aq[k], tol,
                            coarse_tol) < min_on_line * (b1 - b0):
                    continue
                if ds > 0 and abs(eta[k] - centres[peak_slice[o]]) > off_centre[k] + margin:
                    continue
                common = _shared_count(srt, offsets[o], offsets[o + 1], line_rows, b0, b1)
                if common < min_shared * (b1 - b0):
                    continue
                size_o = offsets[o + 1] - offsets[o]
                held = _on_line(rows, offsets[o], offsets[o + 1], z0[k], cot[k], r, z, coarse, abs_aq[o], tol,
                                coarse_tol)
                # the other bin holds more than half its points on the line (the truth
                # association's majority), and min_purity of them or no more off it than
                # this one
                majority = 2 * held > size_o and (held >= min_purity * size_o or size_o - held <= off_line[k])
                if not majority and held < (purity[k] + purer_by) * size_o:
                    continue
                best = o
                best_t = position[o]
        if best >= 0:
            into[k] = best
        else:
            kept[k] = True
    return into


def peak_lines(peaks: Peaks, seeds: Seeds, columns: PointColumns, curvature: float, slices: EtaSliceConfig,
               rz: RzCheckConfig = RzCheckConfig()):
    """Per peak: (has a line, z0, cot theta, the seed it comes from or -1): its own
    seed's line, else its ridge's first fallback's, else the best cell of the r-z test
    on its points (when that holds MIN_LINE_LAYERS layers)."""
    n = len(peaks)
    fallback = np.zeros(len(seeds), np.bool_) if seeds.fallback is None else np.asarray(seeds.fallback, np.bool_)
    qpt = np.asarray(peaks.qpt, np.float64)
    has, z0, cot, own = _seed_lines(n, np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                                    np.asarray(seeds.peak, np.int64), fallback, columns.r, columns.z, columns.coarse,
                                    qpt, float(curvature))
    seedless = np.flatnonzero(own < 0)
    if len(seedless):  # the r-z test's line
        sub_offsets, sub_rows = csr_take(np.asarray(peaks.offsets, np.int64), np.asarray(peaks.rows, np.int64),
                                         seedless)
        count, line_z0, line_cot = rz_lines(sub_offsets, sub_rows, peaks.slice[seedless], columns, qpt[seedless],
                                            curvature, slices, rz)
        has[seedless] = count >= MIN_LINE_LAYERS
        z0[seedless] = line_z0
        cot[seedless] = line_cot
    return has, z0, cot, own


def overlap_owners(peaks: Peaks, seeds: Seeds, columns: PointColumns, curvature: float, slices: EtaSliceConfig,
                   qpt_edges, n_phi: int, config: OverlapMergeConfig = OverlapMergeConfig(),
                   rz: RzCheckConfig = RzCheckConfig()) -> np.ndarray:
    """The peak each of an event's peaks merges into (-1: it stays).

    ``curvature``: the plane's A (phi = phi_s + asin(r A q/pT)); ``slices``: the eta
    slices; ``qpt_edges``, ``n_phi``: the plane's binning; ``rz``: the r-z test whose
    best cell gives the line of a peak without a seed."""
    n = len(peaks)
    if not config.enabled or n < 2:
        return np.full(n, -1, np.int64)
    qpt = np.asarray(peaks.qpt, np.float64)
    offsets = np.asarray(peaks.offsets, np.int64)
    rows = np.asarray(peaks.rows, np.int64)
    seed_offsets = np.asarray(seeds.offsets, np.int64)
    seed_rows = np.asarray(seeds.rows, np.int64)
    has, z0, cot, own = peak_lines(peaks, seeds, columns, curvature, slices, rz)
    abs_aq = np.abs(float(curvature) * qpt)
    tol, coarse_tol = float(config.line_tolerance_mm), float(config.coarse_tolerance_mm)
    line_offsets, line_rows = _line_points(offsets, rows, seed_offsets, seed_rows, own, z0, cot, columns.r,
                                           columns.z, columns.coarse, abs_aq, tol, coarse_tol)
    edges = np.asarray(qpt_edges, np.float64)
    mids = 0.5 * (edges[1:] + edges[:-1])
    row_lo = np.searchsorted(mids, mids - config.qpt_window - 1e-12, side="left").astype(np.int64)
    row_hi = (np.searchsorted(mids, mids + config.qpt_window + 1e-12, side="right") - 1).astype(np.int64)
    return _overlap_kernel(np.asarray(peaks.slice, np.int64), np.asarray(peaks.qpt_bin, np.int64),
                           np.asarray(peaks.phi_bin, np.int64), offsets, rows, has, z0, cot, line_offsets, line_rows,
                           np.asarray(slices.centres, np.float64), float(slices.half_width), row_lo, row_hi,
                           int(n_phi), int(config.max_slice_distance), int(config.phi_bins),
                           float(config.cot_tolerance), float(config.z0_tolerance_mm), float(config.min_shared),
                           float(config.eta_margin), bool(config.within_slice), columns.r, columns.z, columns.coarse,
                           abs_aq, float(config.min_purity), tol, coarse_tol, float(config.min_on_line),
                           float(config.purer_by))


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
