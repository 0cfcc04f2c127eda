"""A cheap r-z test on each maximum: do enough of its layers line up from the beam line?

The (q/pT, phi) plane knows nothing of z, so at pile-up 200 most of its maxima are
points of different tracks that happen to share a curve (NOTES.md has the fake
fractions). A track's points also share one straight line in (s, z), s the
transverse arc length at the peak's curvature, through a vertex z0 on the beam
line within the luminous region. This stage is a small Hough transform per
maximum in (z0, cot theta): the luminous region is cut into ``z0_bins`` ranges;
over one range a point (s, z) covers the cot theta interval
[(z - z0_hi) / s, (z - z0_lo) / s], widened by ``tolerance_mm / s``, and it marks
its layer in every cot bin of that interval. A maximum passes when some cell holds
at least the slice's threshold of distinct layers. The intervals are exact for
any z0 of the range, so a track with its vertex inside never fails for the
binning; only points off the line by more than the tolerance (scattering, coarse
strips) can cost it a layer.

Cost is O(points x z0_bins x a few bins) per maximum, a fraction of the seed
builder's pairwise cleaning, which then runs on the maxima that pass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.edm import COARSE_Z, PeakPoints, PointColumns
from acts_hough.hough.bits import bits_between, max_bit_count, popcount
from acts_hough.hough.rzcells import draw_cell_masks, drawn_levels, drawn_passes, series_arc_ratio


@dataclass(frozen=True)
class RzCheckConfig:
    enabled: bool = True
    #: Vertex ranges the luminous region (the slices' z0_max) is cut into.
    z0_bins: int = 12
    #: cot(theta) bin width at eta = 0; it grows as cosh(eta) of the slice centre.
    cot_bin: float = 0.02
    #: Distance in z (mm) a point may lie off the line.
    tolerance_mm: float = 3.0
    #: Tolerance of the points flagged coarse in z (strips measured at their centre).
    coarse_tolerance_mm: float = 54.0
    #: Layers that must line up; None: the slice's peak threshold. A seed needs 4
    #: points, and a true peak (more than half of its points from one particle) may
    #: hold a stray layer.
    min_layers: int | None = 4
    #: First passes on cells this many times (then half as many times) larger in z0
    #: and in cot theta: a cell's count bounds those of the cells it holds, so the
    #: maxima a pass rejects would fail the fine one too, at a fraction of the cost
    #: (most maxima are rejected in the first).
    coarse_factor: int = 4
    #: Vertex range beyond the slices' z0_max: tracks from vertices a little further
    #: out still fill the slices' planes (their neighbours' z0 ranges overlap).
    z0_margin_mm: float = 0.0
    #: eta beyond the slice's interval where the line may point: a slice's points
    #: also make peaks of tracks just outside it, which count as found there.
    eta_margin: float = 0.25

    def __post_init__(self):
        if not 1 <= self.z0_bins <= 256:
            raise ValueError("z0_bins must be between 1 and 256")
        if self.coarse_factor not in (1, 2, 4, 8) or self.z0_bins % self.coarse_factor:
            raise ValueError("coarse_factor must be 1, 2, 4 or 8 and divide z0_bins")
        if not self.cot_bin > 0 or not self.tolerance_mm >= 0 or not self.coarse_tolerance_mm >= 0:
            raise ValueError("cot_bin must be > 0 and the tolerances >= 0")


@numba.njit(inline="always")
def _cells_of(u_hi, u_step, u_tol, iz, n_cot):
    """The cot cells (j1, j2; j1 > j2: none) a point covers over z0 range iz: over z0
    in [z0a, z0a + dz0] it covers (z - z0a - dz0) / s ... (z - z0a) / s, widened by the
    tolerance."""
    c2 = u_hi - iz * u_step + u_tol
    c1 = c2 - u_step - 2.0 * u_tol
    if c2 < 0.0 or c1 >= n_cot:
        return 1, 0
    return max(int(math.floor(c1)), 0), min(int(math.floor(c2)), n_cot - 1)


@numba.njit(inline="always")
def _mark_cells(u_hi, u_step, u_tol, slot, m, iz, n_cot, cells):
    """Each point's layer bit in the cot cells it covers over z0 range iz: (the lowest
    and highest cell marked; lo > hi: none)."""
    lo = n_cot
    hi = -1
    for t in range(m):
        j1, j2 = _cells_of(u_hi[t], u_step[t], u_tol[t], iz, n_cot)
        if j1 > j2:
            continue
        lo = min(lo, j1)
        hi = max(hi, j2)
        b = np.uint64(1) << np.uint64(slot[t])
        for j in range(j1, j2 + 1):
            cells[np.uint64(j)] |= b  # unsigned: no negative-index wrap-around
    return lo, hi


@numba.njit(inline="always")
def _cells_top(u_hi, u_step, u_tol, slot, m, n_z0, n_cot, cells, enough):
    """The most distinct layers in one (z0 range, cot theta) cell, or the first count of
    at least ``enough``: point t covers, over z0 range iz, the cot bins from
    u_hi - (iz + 1) u_step - u_tol to u_hi - iz u_step + u_tol (in bins), and marks its
    layer's bit there (slots of more than 128 cells)."""
    top = 0
    for iz in range(n_z0):
        lo, hi = _mark_cells(u_hi, u_step, u_tol, slot, m, iz, n_cot, cells)
        for j in range(lo, hi + 1):
            top = max(top, popcount(cells[np.uint64(j)]))
            cells[np.uint64(j)] = 0
        if top >= enough:  # no need to look further (see _rz_kernel)
            break
    return top


@numba.njit(inline="always")
def _cells_top_words(u_hi, u_step, u_tol, slot, m, n_slots, n_z0, n_cot, low, high, enough, z0_ranges, per_range):
    """_cells_top (up to ``enough``) for at most 128 cot cells: each layer's cells are a
    bit mask of two words (``low``, ``high``: cells 0-63, 64-127, per layer slot), so
    that a point costs one mask whatever its width, and the layers per cell are counted
    bit-sliced (max_bit_count) instead of cell by cell. Only the z0 ranges iz whose bit
    iz // ``per_range`` is set in ``z0_ranges`` are looked at."""
    top = 0
    for iz in range(n_z0):
        if not (z0_ranges >> np.uint64(iz // per_range)) & np.uint64(1):
            continue
        for q in range(n_slots):
            low[q] = 0
            high[q] = 0
        for t in range(m):
            j1, j2 = _cells_of(u_hi[t], u_step[t], u_tol[t], iz, n_cot)
            if j1 > j2:
                continue
            q = np.uint64(slot[t])  # unsigned: no negative-index wrap-around
            if j1 < 64:
                low[q] |= bits_between(j1, min(j2, 63))
            if j2 >= 64:
                high[q] |= bits_between(max(j1, 64) - 64, j2 - 64)
        top = max(top, max_bit_count(low, n_slots))
        if n_cot > 64:
            top = max(top, max_bit_count(high, n_slots))
        if top >= enough:  # no need to look further (see _rz_kernel)
            break
    return top


@numba.njit(inline="always")
def _number_slots(layer, rows, a, m, slot, slot_of):
    """Number the peak's layers (modulo 64) 0, 1, ... in ``slot``; returns how many.
    ``slot_of`` is a 64-entry table of -1, left so."""
    n = 0
    for t in range(m):
        key = np.uint64(layer[np.uint64(rows[a + t])] & 63)  # unsigned: no wrap-around
        if slot_of[key] < 0:
            slot_of[key] = n
            n += 1
        slot[t] = slot_of[key]
    for t in range(m):
        slot_of[np.uint64(layer[np.uint64(rows[a + t])] & 63)] = -1
    return n


@numba.njit(inline="always")
def _series_arc_lengths(rows, a, m, r, z, coarse, aq, z0_max, tol, coarse_tol, inv_s, excess):
    """1 / s of a peak's points from the asin series (``inv_s``), and how far off
    (z - z0) / s and the tolerance, in cot theta, its error may put them (``excess``)."""
    for t in range(m):
        p = rows[a + t]
        x = r[p] * aq
        ratio, err = series_arc_ratio(min(abs(x), 0.59))
        if abs(x) >= 0.59:  # beyond the series: no saving, take asin with no error
            ratio = math.asin(min(abs(x), 1.0)) / abs(x)
            err = 1.0e-12
        inv_s[t] = 1.0 / (r[p] * ratio)
        tol_p = coarse_tol if coarse[p] == COARSE_Z else tol
        excess[t] = (abs(z[p]) + z0_max + tol_p) * err * inv_s[t] + 1.0e-9


@numba.njit(inline="always")
def _pass_intervals(exact, rows, a, m, r, z, coarse, aq, z0_max, n_z0, cot_lo, width, tol, coarse_tol, inv_s,
                    excess, u_hi, u_step, u_tol):
    """Each point's cot interval over the first z0 range of a pass, and its step per
    range, in cells of ``width``: from the series, widened by its error, or (``exact``,
    the fine pass) with math.asin."""
    inv_w = 1.0 / width
    dz0 = 2.0 * z0_max / n_z0
    for t in range(m):
        p = np.uint64(rows[a + t])  # unsigned: no negative-index wrap-around
        tol_p = coarse_tol if coarse[p] == COARSE_Z else tol
        if exact:  # exactly the arithmetic of the fine pass
            x = r[p] * aq
            s = r[p]
            if abs(x) > 1e-6:
                s = math.asin(min(max(x, -1.0), 1.0)) / aq
            exact_inv = inv_w / s
            u_hi[t] = (z[p] + z0_max - cot_lo * s) * exact_inv
            u_step[t] = dz0 * exact_inv
            u_tol[t] = tol_p * exact_inv
        else:
            u_hi[t] = ((z[p] + z0_max) * inv_s[t] - cot_lo) * inv_w
            u_step[t] = dz0 * inv_s[t] * inv_w
            u_tol[t] = (tol_p * inv_s[t] + excess[t]) * inv_w


@numba.njit(nogil=True, cache=True)
def _rz_kernel(offsets, rows, layer, r, z, coarse, qpt, curvature, z0_max, n_z0, cot_lo, fine_width, factors,
               n_cots, tol, coarse_tol, threshold, local):
    """The most layers on one line of each peak (0: fewer than ``threshold`` layers).

    Passes from coarse to fine cells (``factors``, the last 1): a coarse cell holds
    whole fine ones and its count bounds theirs, so a peak below the threshold in a
    pass would fail the fine one too, and only the peaks that reach it go on. The
    coarse passes take the arc length s from the series of asin, its error bound
    added to every interval: they may let through a peak the exact arithmetic
    would have stopped there, never stop one it lets through, and the fine pass
    is the exact one (math.asin), so the peaks that pass and their counts are
    those of the exact passes alone. The count of a peak that fails is below the
    threshold.

    The coarse passes of up to 32 cot cells go first on cells drawn once per point
    (acts_hough.hough.rzcells), wider than the pass's own by the spread of s over the peaks'
    q/pT: a peak they stop would fail the pass too. ``local``: -1 per point of the
    columns, left so.
    """
    n_peaks = len(offsets) - 1
    best = np.zeros(n_peaks, dtype=np.uint8)
    drawn, last_drawn, series = drawn_levels(factors, n_cots)
    aq_top = 1e-300
    cap = 1
    for k in range(n_peaks):
        aq_top = max(aq_top, abs(curvature * qpt[k]))
        cap = max(cap, offsets[k + 1] - offsets[k])
    touched = np.empty(max(offsets[-1], 1), dtype=np.int64)
    masks, n_local = draw_cell_masks(offsets, rows, r, z, coarse, tol, coarse_tol, aq_top * (1.0 + 1e-9), z0_max,
                                     n_z0, cot_lo, fine_width, factors, n_cots, drawn, local, touched)
    n_cot_max = 1
    for f in range(len(n_cots)):
        n_cot_max = max(n_cot_max, n_cots[f])
    # sized once: arrays reallocated inside the loop would cost numba reference
    # counting on every iteration
    scratch = (np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap),
               np.empty(cap, dtype=np.int64), np.full(64, -1, dtype=np.int64), np.zeros(64, dtype=np.uint64),
               np.zeros(64, dtype=np.uint64), np.zeros(n_cot_max, dtype=np.uint64))
    lidx = np.empty(cap, dtype=np.int64)  # the point's row of the drawn masks
    run_of = np.empty(cap, dtype=np.int64)  # its run of one layer
    runs = np.empty(cap, dtype=np.uint64)
    for k in range(n_peaks):
        a = offsets[k]
        m = offsets[k + 1] - a
        if m < threshold:
            continue
        top, z0_ranges, per_range = drawn_passes(rows, a, m, layer, local, masks, drawn, last_drawn, factors, n_z0,
                                                 threshold, lidx, run_of, runs)
        if top >= threshold:
            top = _computed_passes(rows, a, m, layer, r, z, coarse, curvature * qpt[k], z0_max, n_z0, cot_lo,
                                   fine_width, factors, n_cots, drawn, series, tol, coarse_tol, threshold,
                                   z0_ranges, per_range, scratch)
        best[k] = top
    for i in range(n_local):
        local[touched[i]] = -1
    return best


@numba.njit(inline="always")
def _computed_passes(rows, a, m, layer, r, z, coarse, aq, z0_max, n_z0, cot_lo, fine_width, factors, n_cots, drawn,
                     series, tol, coarse_tol, threshold, z0_ranges, per_range, scratch):
    """The passes that compute each point's interval for the peak (those not drawn, and
    the fine, exact one, only in ``z0_ranges``): the most layers on one line, or a
    count below ``threshold`` (0 for a peak of fewer layers)."""
    inv_s, excess, u_hi, u_step, u_tol, slot, slot_of, low, high, cells = scratch
    last = len(factors) - 1
    n_layers = _number_slots(layer, rows, a, m, slot, slot_of)  # layers told apart modulo 64
    if n_layers < threshold:
        return 0
    if series:
        _series_arc_lengths(rows, a, m, r, z, coarse, aq, z0_max, tol, coarse_tol, inv_s, excess)
    top = 0
    for f in range(len(factors)):
        if drawn[f]:
            continue
        n_z0_f = n_z0 // factors[f]
        _pass_intervals(f == last, rows, a, m, r, z, coarse, aq, z0_max, n_z0_f, cot_lo, fine_width * factors[f],
                        tol, coarse_tol, inv_s, excess, u_hi, u_step, u_tol)
        # a coarse pass only decides whether the peak goes on: it may stop at the
        # threshold; the fine pass counts on until every layer lines up
        enough = n_layers if f == last else threshold
        if n_cots[f] <= 128:
            top = _cells_top_words(u_hi, u_step, u_tol, slot, m, n_layers, n_z0_f, n_cots[f], low, high, enough,
                                   z0_ranges if f == last else ~np.uint64(0), per_range if f == last else 1)
        else:
            top = _cells_top(u_hi, u_step, u_tol, slot, m, n_z0_f, n_cots[f], cells, enough)
        if top < threshold:
            break
    return top


def rz_layers(peaks: PeakPoints, points: PointColumns, eta_range: tuple[float, float], z0_max_mm: float,
              curvature: float, threshold: int, config: RzCheckConfig = RzCheckConfig()) -> np.ndarray:
    """The most distinct layers of each peak on one r-z line from a vertex within
    +-``z0_max_mm`` pointing into the slice's ``eta_range`` where it reaches ``threshold``
    (below it: some count under ``threshold``; 0 for peaks with fewer layers in all).
    Distinct layers are told apart modulo 64.
    """
    origin, fine_width, factors, n_cots = rz_cells(eta_range, config)
    return _rz_kernel(peaks.offsets, peaks.rows, points.layer, points.r, points.z, points.coarse, peaks.qpt,
                      float(curvature), float(z0_max_mm) + config.z0_margin_mm, config.z0_bins, origin,
                      fine_width, factors, n_cots, config.tolerance_mm, config.coarse_tolerance_mm, int(threshold),
                      np.full(len(points.r), -1, np.int32))


def rz_cells(eta_range: tuple[float, float], config: RzCheckConfig = RzCheckConfig()):
    """The cells of a slice's test: (cot theta origin, fine cell width, the passes'
    coarsening factors, the passes' numbers of cot cells)."""
    lo, hi = eta_range[0] - config.eta_margin, eta_range[1] + config.eta_margin
    # cells of every pass share one origin, so that each coarse cell holds whole
    # finer ones and its count bounds theirs
    fine_width = config.cot_bin * math.cosh(0.5 * (lo + hi))
    origin = math.sinh(lo) - 2 * config.coarse_factor * fine_width
    factors = np.array([f for f in (config.coarse_factor, config.coarse_factor // 2) if f > 1] + [1], np.int64)
    n_cots = np.array([int(math.ceil((math.sinh(hi) + 2 * fine_width * f - origin) / (fine_width * f))) + 1
                       for f in factors], np.int64)
    return origin, fine_width, factors, n_cots


def rz_consistent(peaks: PeakPoints, points: PointColumns, eta_range, z0_max_mm, curvature, threshold,
                  config: RzCheckConfig = RzCheckConfig()):
    """(passed, layers on the line) of each peak: passed when ``config.min_layers`` (or
    ``threshold``) of its layers line up; without the check every peak passes, with
    its layer count unknown (0)."""
    n = len(peaks)
    if not config.enabled or n == 0:
        return np.ones(n, dtype=bool), np.zeros(n, dtype=np.uint8)
    need = int(threshold if config.min_layers is None else config.min_layers)
    best = rz_layers(peaks, points, eta_range, z0_max_mm, curvature, need, config)
    return best >= need, best
