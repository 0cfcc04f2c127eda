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

from acts_hough.edm import PeakPoints, PointColumns, csr_take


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
def popcount(v):
    """Set bits of a uint64 (layer masks)."""
    v = v - ((v >> np.uint64(1)) & np.uint64(0x5555555555555555))
    v = (v & np.uint64(0x3333333333333333)) + ((v >> np.uint64(2)) & np.uint64(0x3333333333333333))
    v = (v + (v >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return (v * np.uint64(0x0101010101010101)) >> np.uint64(56)


@numba.njit(nogil=True, cache=True)
def _rz_kernel(offsets, layer, r, z, coarse, qpt, curvature, z0_max, n_z0, cot_lo, cot_w,
               n_cot, tol, coarse_tol, threshold):
    """``layer``, ``r``, ``z``, ``coarse``: the columns of each peak's points, in CSR order."""
    n_peaks = len(offsets) - 1
    best = np.zeros(n_peaks, dtype=np.uint8)
    cells = np.zeros(n_cot, dtype=np.uint64)
    dz0 = 2.0 * z0_max / n_z0
    inv_w = 1.0 / cot_w
    cap = 1
    for k in range(n_peaks):
        cap = max(cap, offsets[k + 1] - offsets[k])
    # sized once: arrays reallocated inside the loop would cost numba reference
    # counting on every iteration
    u_hi = np.empty(cap)  # (z - z0) / s - cot_lo at z0 = -z0_max, in bins, plus the tolerance
    u_step = np.empty(cap)  # bins per z0 range
    u_tol = np.empty(cap)
    bits = np.empty(cap, dtype=np.uint64)
    for k in range(n_peaks):
        a = offsets[k]
        b = offsets[k + 1]
        m = b - a
        if m < threshold:
            continue
        aq = curvature * qpt[k]
        all_bits = np.uint64(0)
        for t in range(m):
            p = a + t
            x = r[p] * aq
            s = r[p]
            if abs(x) > 1e-6:
                s = math.asin(min(max(x, -1.0), 1.0)) / aq
            inv_s = inv_w / s
            u_hi[t] = (z[p] + z0_max - cot_lo * s) * inv_s
            u_step[t] = dz0 * inv_s
            u_tol[t] = (coarse_tol if coarse[p] else tol) * inv_s
            bits[t] = np.uint64(1) << np.uint64(layer[p] & 63)
            all_bits |= bits[t]
        n_layers = popcount(all_bits)
        if n_layers < threshold:
            continue
        top = 0
        for iz in range(n_z0):
            lo = n_cot
            hi = -1
            for t in range(m):
                # over z0 in [z0a, z0a + dz0] the point covers (z - z0a - dz0)/s ... (z - z0a)/s
                c2 = u_hi[t] - iz * u_step[t] + u_tol[t]
                c1 = c2 - u_step[t] - 2.0 * u_tol[t]
                j1 = int(math.floor(c1))
                j2 = int(math.floor(c2))
                if j2 < 0 or j1 >= n_cot:
                    continue
                j1 = max(j1, 0)
                j2 = min(j2, n_cot - 1)
                lo = min(lo, j1)
                hi = max(hi, j2)
                for j in range(j1, j2 + 1):
                    cells[j] |= bits[t]
            for j in range(lo, hi + 1):
                top = max(top, popcount(cells[j]))
                cells[j] = 0
            if top == n_layers:  # every layer lines up: no cell can hold more
                break
        best[k] = top
    return best


def rz_layers(peaks: PeakPoints, points: PointColumns, eta_range: tuple[float, float], z0_max_mm: float,
              curvature: float, threshold: int, config: RzCheckConfig = RzCheckConfig()) -> np.ndarray:
    """The most distinct layers of each peak on one r-z line from a vertex within
    +-``z0_max_mm`` pointing into the slice's ``eta_range`` (0 for peaks with fewer than
    ``threshold`` layers in all). Distinct layers are told apart modulo 64.
    """
    offsets, rows, qpt = peaks.offsets, peaks.rows, peaks.qpt
    lo, hi = eta_range[0] - config.eta_margin, eta_range[1] + config.eta_margin
    # the points' columns gathered once in CSR order: the kernel then streams them
    # instead of jumping through the event's arrays
    columns = [points.layer[rows], points.r[rows], points.z[rows], points.coarse[rows].astype(np.bool_)]

    # cells of every pass share one origin, so that each coarse cell holds whole
    # finer ones and its count bounds theirs
    fine_width = config.cot_bin * math.cosh(0.5 * (lo + hi))
    origin = math.sinh(lo) - 2 * config.coarse_factor * fine_width

    def scan(offs, cols, q, factor):
        width = fine_width * factor
        n_cot = int(math.ceil((math.sinh(hi) + 2 * width - origin) / width)) + 1
        return _rz_kernel(offs, *cols, q, float(curvature), float(z0_max_mm) + config.z0_margin_mm,
                          config.z0_bins // factor, origin, width, n_cot, config.tolerance_mm,
                          config.coarse_tolerance_mm, int(threshold))

    # coarse to fine: each pass sees only the maxima the one before let through
    factors = [f for f in (config.coarse_factor, config.coarse_factor // 2) if f > 1] + [1]
    todo = np.arange(len(offsets) - 1)
    best = np.zeros(len(todo), dtype=np.uint8)
    sub_offsets, sub_columns = offsets, columns
    for i, factor in enumerate(factors):
        if i:
            todo = todo[best[todo] >= threshold]
            if not len(todo):
                break
            sub_offsets, take = csr_take(offsets, np.arange(len(rows)), todo)
            sub_columns = [c[take] for c in columns]
        best[todo] = scan(sub_offsets, sub_columns, qpt[todo], factor)
    return best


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
