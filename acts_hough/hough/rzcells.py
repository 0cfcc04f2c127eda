"""The r-z test's coarse cells, drawn once per point (acts_hough.hough.rzcheck).

A point lies in about seven of a slice's peaks at pile-up 200; the coarse passes of
the r-z test would compute its arc length and its cot theta cells anew in each. Here
every point of the slice's peaks gets its cells of each coarse pass (of up to 32 cot
cells) once, as one 32-bit mask per z0 range, valid for any of the peaks' q/pT: the
interval ends are taken at whichever arc length puts them furthest out. A peak's pass
is then an OR of its points' masks per run of one layer and a bit-sliced count. Each
point's drawn cells hold its cells at any q/pT, and a coarse cell holds whole fine
ones, so a peak these passes stop would fail the exact pass too.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from acts_hough.edm import COARSE_Z
from acts_hough.hough.bits import bits_between, bits_reaching, max_bit_count


@numba.njit(inline="always")
def series_arc_ratio(x):
    """(asin(x) / x from the series to x^11, a bound on its relative error) for
    |x| < 0.6; the series falls short of asin by less than
    (231 / 13312) x^13 / (1 - x^2), the first term left out over 1 - x^2."""
    x2 = x * x
    ratio = 1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0
                                                                             + x2 * (63.0 / 2816.0)))))
    x12 = x2 * x2 * x2
    x12 *= x12
    return ratio, 0.0174 * x12 / (1.0 - x2) + 1.0e-12


@numba.njit(inline="always")
def _arc_bounds(r, aq):
    """(a lower, an upper bound) of the fine pass's arc length asin(r A q) / (A q) at
    A |q| = ``aq``: the series of asin with its error bound where |r A q| < 0.59, else
    math.asin (s rises with |q| up to r A |q| = 1, then falls: beyond, s lies between
    2 / (A |q|) ... pi r / 2 and both are taken)."""
    x = r * aq
    if x < 0.59:
        ratio, err = series_arc_ratio(x)
        s = r * ratio
        return s * (1.0 - 1e-9), s * (1.0 + err) * (1.0 + 1e-9)
    if x < 1.0:
        s = math.asin(x) / aq
        return s * (1.0 - 1e-9), s * (1.0 + 1e-9)
    return 0.5 * math.pi / aq * (1.0 - 1e-9), 0.5 * math.pi * r * (1.0 + 1e-9)


@numba.njit(inline="always")
def _drawn_columns(z0_max, n_z0, factors, n_cots, drawn, cot_lo, fine_width):
    """The drawn passes' z0 ranges one after the other, each pass's padded to an even
    number (two ranges' 32-bit masks make one 64-bit word): each one's lower end,
    width, 1 / its pass's cot cell width, and its pass's number of cot cells (0 for
    the padding)."""
    n_columns = 0
    for f in range(len(factors)):
        if drawn[f]:
            n_columns += _words_of(n_z0 // factors[f]) * 2
    z0a = np.empty(n_columns)
    dz0 = np.empty(n_columns)
    inv_w = np.empty(n_columns)
    n_cot = np.empty(n_columns, dtype=np.int64)
    c = 0
    for f in range(len(factors)):
        if drawn[f]:
            n_z0_f = n_z0 // factors[f]
            for iz in range(_words_of(n_z0_f) * 2):
                dz0[c] = 2.0 * z0_max / n_z0_f
                z0a[c] = -z0_max + iz * dz0[c]
                inv_w[c] = 1.0 / (fine_width * factors[f])
                n_cot[c] = n_cots[f] if iz < n_z0_f else 0
                c += 1
    return z0a, dz0, inv_w, n_cot


@numba.njit(inline="always")
def _words_of(n_ranges):
    """64-bit words of a pass's masks: two z0 ranges a word."""
    return (n_ranges + 1) // 2


@numba.njit(inline="always")
def draw_cell_masks(offsets, rows, r, z, coarse, tol, coarse_tol, aq_top, z0_max, n_z0, cot_lo, fine_width,
                     factors, n_cots, drawn, local, touched):
    """Every point of the peaks gets its cells of each coarse pass drawn once, for any
    peak's |q/pT| up to the largest (``drawn``: which passes; row ``local[p]`` of the
    result), instead of once per peak it is in (seven peaks a point on average at
    pile-up 200). ``local`` is -1 for every point on entry; the caller resets the
    ``touched`` ones.

    Over a z0 range [z0a, z0a + dz0] a point covers cot theta from
    (z - z0a - dz0 - tol) / s to (z - z0a + tol) / s; each end is taken at whichever s
    puts it furthest out (s grows slowly with |q/pT|, far less than a coarse cell
    across the plane), and widened by 1e-6 cells (only letting more through). One
    32-bit mask of cot cells per z0 range.
    """
    n_local = 0
    for e in range(offsets[-1]):
        p = np.uint64(rows[np.uint64(e)])  # unsigned: no negative-index wrap-around
        if local[p] < 0:
            local[p] = n_local
            touched[n_local] = p
            n_local += 1
    z0a, dz0, inv_w, n_cot = _drawn_columns(z0_max, n_z0, factors, n_cots, drawn, cot_lo, fine_width)
    n_columns = len(z0a)
    masks = np.empty((max(n_local, 1), max(n_columns, 2)), dtype=np.uint32)
    for i in range(n_local):
        p = np.uint64(touched[i])
        tol_p = coarse_tol if coarse[p] == COARSE_Z else tol
        zp = z[p]
        # s between its values at q/pT = 0 and the largest |q/pT| (or pi r / 2 between)
        s_lo, s_hi = _arc_bounds(r[p], 0.0)
        top_lo, top_hi = _arc_bounds(r[p], aq_top)
        inv_lo = 1.0 / max(s_hi, top_hi)  # 1 / the largest s
        inv_hi = 1.0 / min(s_lo, top_lo)
        out = masks[i]
        for c in range(n_columns):
            lo_num = zp - z0a[c] - dz0[c] - tol_p
            hi_num = zp - z0a[c] + tol_p
            lo = lo_num * (inv_lo if lo_num >= 0.0 else inv_hi)
            hi = hi_num * (inv_hi if hi_num >= 0.0 else inv_lo)
            c1 = (lo - cot_lo) * inv_w[c] - 1e-6
            c2 = (hi - cot_lo) * inv_w[c] + 1e-6
            mask = np.uint64(0)
            if n_cot[c] > 0 and c2 >= 0.0 and c1 < n_cot[c]:
                mask = bits_between(max(int(math.floor(c1)), 0), min(int(math.floor(c2)), n_cot[c] - 1))
            out[np.uint64(c)] = np.uint32(mask)
    # two z0 ranges a 64-bit word (range 2k in the low half): a peak's pass ORs and
    # counts both at once
    return masks.view(np.uint64), n_local


@numba.njit(inline="always")
def _drawn_pass_top(runs, n_runs, run_of, lidx, m, words, at, n_z0_f, enough, every_range):
    """(the most layers in one cell of a drawn pass, or the first count of at least
    ``enough``; with ``every_range``, the z0 ranges where a cell reaches ``enough`` as
    bits): the peak's points OR-ed per run of one layer, the runs counted bit-sliced,
    two z0 ranges at a time. A layer in two runs counts twice, which only lets more
    through."""
    top = 0
    reached = np.uint64(0)
    low = np.uint64(0xFFFFFFFF)
    for k in range(_words_of(n_z0_f)):
        for q in range(n_runs):
            runs[q] = 0
        column = np.uint64(at + k)
        for t in range(m):
            runs[np.uint64(run_of[t])] |= words[np.uint64(lidx[t]), column]
        if every_range:
            cells = bits_reaching(runs, n_runs, enough)
            if cells == 0:
                top = max(top, max_bit_count(runs, n_runs))
                continue
            top = max(top, enough)
            if cells & low:
                reached |= np.uint64(1) << np.uint64(2 * k)
            if cells >> np.uint64(32):
                reached |= np.uint64(1) << np.uint64(2 * k + 1)
        else:
            top = max(top, max_bit_count(runs, n_runs))
            if top >= enough:
                break
    return top, reached


@numba.njit(inline="always")
def drawn_levels(factors, n_cots):
    """(which passes are drawn: all coarse ones of up to 32 cot cells, the last drawn,
    whether a coarse pass is left that takes s from the series)."""
    last = len(factors) - 1
    drawn = np.zeros(len(factors), dtype=np.bool_)
    series = False
    last_drawn = -1
    for f in range(last):
        drawn[f] = n_cots[f] <= 32  # a point's cells of the pass: one 32-bit mask
        series |= not drawn[f]
        if drawn[f]:
            last_drawn = f
    return drawn, last_drawn, series


@numba.njit(inline="always")
def drawn_passes(rows, a, m, layer, local, masks, drawn, last_drawn, factors, n_z0, threshold, lidx, run_of,
                 runs):
    """(the drawn passes' verdict on the peak of entries a .. a + m - 1: its last count,
    below ``threshold`` if stopped; the z0 ranges of the last drawn pass that reach the
    threshold, as bits; how many fine ranges one of them holds). A fine cell outside
    those ranges holds fewer layers than the threshold, so the fine pass need not look
    there for a count that reaches it."""
    n_runs = 0
    previous = -1
    for t in range(m):
        # unsigned: no negative-index wrap-around on the gathers
        p = np.uint64(rows[np.uint64(a + t)])
        lidx[t] = local[p]
        lay = layer[p]
        n_runs += lay != previous
        previous = lay
        run_of[t] = n_runs - 1
    top = threshold
    z0_ranges = ~np.uint64(0)
    per_range = 1
    if n_runs >= 128:  # the bit-sliced count holds 127
        return top, z0_ranges, per_range
    at = 0
    for f in range(len(factors) - 1):
        if drawn[f]:
            n_z0_f = n_z0 // factors[f]
            every = f == last_drawn and n_z0_f <= 64
            top, reached = _drawn_pass_top(runs, n_runs, run_of, lidx, m, masks, at, n_z0_f, threshold, every)
            if every:
                z0_ranges = reached
                per_range = factors[f]
            at += _words_of(n_z0_f)
            if top < threshold:
                break
    return top, z0_ranges, per_range
