"""Seeds from peaks: cot(theta) cleaning, one point per layer, innermost first.

The cleaning (acts_hough.hough.cleaning) comes first, on all the points of the peak
bin. Then one per layer: where a layer keeps several points, the one agreeing best
in r-z is kept, then the one whose curve passes closest to the peak's phi at the
peak's q/pT. Cleaning before choosing matters: choosing first by phi alone picks
the points of other tracks in busy bins. Seeds need ``min_points`` = 4 points: a
fourth consistent point removes most random three-point coincidences. NOTES.md
has the figures behind the tolerance and the four points.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.edm import PeakPoints, PointColumns, Seeds
from acts_hough.hough.cleaning import (
    arc_lengths,
    cleaning_scratch,
    insertion_sort_by,
    outliers_into,
    peak_outliers_kernel,
    seed_outliers,
)
from acts_hough.hough.plane import PlaneBinning, _curve_offset

#: acts.SeedContainer stores the number of points of a seed in 8 bits.
MAX_SEED_POINTS = 255


@dataclass(frozen=True)
class SeedConfig:
    one_per_layer: bool = True
    clean_cot_theta: bool = True
    theta_tolerance: float = 0.0015
    #: multiple scattering: the angular budget grows by this many rad per e/GeV of |q/pT|
    #: (soft tracks at the barrel / end-cap transition lose their scattered points to a
    #: flat budget; the value was chosen on validation samples, NOTES.md)
    scattering_tolerance: float = 0.002
    #: how far off the z of a point marked ``SpacePoints.coarse_z`` may be (a strip
    #: kept at its centre): such points do not set the direction and agree loosely
    coarse_z_mm: float = 50.0
    #: how far off the r of a point marked ``SpacePoints.coarse_r`` may be (an end-cap
    #: strip pair's crossing: the track's phi changes between the module's two sides,
    #: by |q/pT| A dz / |cot theta|, which the stereo angle turns into up to ~35 mm of r
    #: at 1 GeV and r = 1 m in 3 T)
    coarse_r_mm: float = 40.0
    position_uncertainty_mm: float = 2.0
    min_points: int = 4
    max_points: int = MAX_SEED_POINTS
    #: peaks with more points give no seed (and a warning): the cleaning's scratch
    #: and time grow as the square of a peak's points, and so many points in one
    #: bin are a hot spot or duplicated rows, not a track
    max_peak_points: int = 512

    def __post_init__(self):
        if not 3 <= self.min_points <= self.max_points <= MAX_SEED_POINTS:
            raise ValueError(f"need 3 <= min_points <= max_points <= {MAX_SEED_POINTS}")
        if self.max_peak_points < self.min_points:
            raise ValueError(f"max_peak_points must be >= min_points, got {self.max_peak_points}")

    def tolerances(self, qpt: float) -> tuple:
        """(angle, position sigma, coarse z, coarse r) of the cleaning of a peak at ``qpt``."""
        return (self.theta_tolerance + self.scattering_tolerance * abs(qpt), self.position_uncertainty_mm,
                float(self.coarse_z_mm), float(self.coarse_r_mm))


@numba.njit(inline="always")
def _clean_peak(buf, m, qpt, columns, curvature, exact, tolerances, min_layers, scratch, path):
    """Drop the cleaning's outliers from buf[:m] (innermost first after it) and keep
    each survivor's agreeing fraction in the scratch's quality; returns how many stay."""
    layer, r, z, _, coarse = columns
    insertion_sort_by(buf, m, r)
    arc_lengths(buf, m, r, curvature, abs(qpt), exact, path)
    outliers_into(path, z, layer, coarse, buf, m, tolerances, min_layers, scratch)
    bad, quality = scratch[0], scratch[1]
    kept = 0
    for a in range(m):
        if not bad[a]:
            buf[kept] = buf[a]
            quality[kept] = quality[a]
            kept += 1
    return kept


@numba.njit(inline="always")
def _one_per_layer(buf, m, quality, resid, sel, qpt, phi0, columns, curvature, exact):
    """sel[:c]: per layer the point that agrees best in r-z, then the one whose curve
    passes closest to the peak's phi at the peak's q/pT; returns c."""
    layer, r, _, phi, _ = columns
    for a in range(m):
        q = buf[a]
        d = phi[q] + _curve_offset(r[q] * curvature * qpt, exact) - phi0
        if d > math.pi:  # |d| < 3 pi: no fmod needed
            d -= 2.0 * math.pi
        elif d < -math.pi:
            d += 2.0 * math.pi
        resid[a] = abs(d)
    c = 0
    for a in range(m):
        best = True
        for b in range(m):
            if b != a and layer[buf[b]] == layer[buf[a]]:
                if quality[b] > quality[a] or (
                    quality[b] == quality[a] and (resid[b] < resid[a] or (resid[b] == resid[a] and b < a))
                ):
                    best = False
                    break
        if best:
            sel[c] = buf[a]
            c += 1
    return c


@numba.njit(cache=True)
def _build_seeds_kernel(peak_offsets, peak_rows, peak_qpt, peak_phi, columns, params):
    curvature, exact, one_per_layer, clean, theta_tol, scattering_tol, sigma, coarse_z, coarse_r, min_points, \
        max_points, max_peak_points = params
    layer, r = columns[0], columns[1]
    n_peaks = len(peak_offsets) - 1
    out_offsets = np.zeros(n_peaks + 1, dtype=np.int64)
    out_rows = np.empty(len(peak_rows), dtype=np.int64)
    out_peak = np.empty(n_peaks, dtype=np.int64)
    # scratch buffers sized once for the largest peak: no allocation per peak
    m_max = 1
    for k in range(n_peaks):
        m = peak_offsets[k + 1] - peak_offsets[k]
        if m <= max_peak_points:
            m_max = max(m_max, m)
    buf = np.empty(m_max, dtype=np.int64)
    resid = np.empty(m_max)
    sel = np.empty(m_max, dtype=np.int64)
    scratch = cleaning_scratch(m_max, (layer.max() if len(layer) else 0) + 2)
    quality = scratch[1]
    path = np.empty(len(r))  # transverse arc length of the current peak's points
    n_seeds = 0
    n_out = 0
    for k in range(n_peaks):
        start = peak_offsets[k]
        m = peak_offsets[k + 1] - start
        if m < min_points or m > max_peak_points:
            continue
        for a in range(m):
            buf[a] = peak_rows[start + a]
        if clean:
            tolerances = (theta_tol + scattering_tol * abs(peak_qpt[k]), sigma, coarse_z, coarse_r)
            m = _clean_peak(buf, m, peak_qpt[k], columns, curvature, exact, tolerances,
                            min_points if one_per_layer else 0, scratch, path)
        else:
            quality[:m] = 1.0
        if m < min_points:
            continue
        if one_per_layer:
            c = _one_per_layer(buf, m, quality, resid, sel, peak_qpt[k], peak_phi[k], columns, curvature, exact)
        else:
            sel[:m] = buf[:m]
            c = m
        if c < min_points:
            continue
        insertion_sort_by(sel, c, r)
        c = min(c, max_points)
        out_rows[n_out : n_out + c] = sel[:c]
        n_out += c
        out_peak[n_seeds] = k
        n_seeds += 1
        out_offsets[n_seeds] = n_out
    return out_offsets[: n_seeds + 1].copy(), out_rows[:n_out].copy(), out_peak[:n_seeds].copy()


def seed_params(binning: PlaneBinning, config: SeedConfig) -> tuple:
    """The seed kernel's parameters (max_peak_points last)."""
    return (float(binning.curvature), bool(binning.exact), config.one_per_layer, config.clean_cot_theta,
            float(config.theta_tolerance), float(config.scattering_tolerance),
            float(config.position_uncertainty_mm), float(config.coarse_z_mm), float(config.coarse_r_mm),
            int(config.min_points),
            int(config.max_points), int(config.max_peak_points))


def build_seeds(peaks: PeakPoints, points: PointColumns, binning: PlaneBinning,
                config: SeedConfig = SeedConfig()) -> Seeds:
    """Seeds of the given peaks (their points as event rows) from the event's columns;
    ``Seeds.peak`` indexes ``peaks``."""
    if len(peaks) <= 0:
        return Seeds.empty()
    offsets, rows, peak = _build_seeds_kernel(peaks.offsets, peaks.rows, peaks.qpt, peaks.phi,
                                              points.as_tuple(), seed_params(binning, config))
    sizes = np.diff(peaks.offsets)
    oversized = sizes > config.max_peak_points
    if oversized.any():
        warnings.warn(
            f"{int(oversized.sum())} peak(s) with more than {config.max_peak_points} points (up to "
            f"{int(sizes.max())}) gave no seed: duplicated rows or a hot spot in the "
            "input? (SeedConfig.max_peak_points)", UserWarning, stacklevel=2)
    return Seeds(offsets, rows, peak)


def peak_outliers(rows, qpt: float, points: PointColumns, binning: PlaneBinning,
                  config: SeedConfig = SeedConfig()):
    """(rows innermost first, removed by the cot(theta) cleaning) for one peak's points,
    exactly as the seed stage cleans them (for pictures and checks)."""
    rows = np.asarray(rows, np.int64)
    if len(rows) > config.max_peak_points:
        raise ValueError(f"peak has {len(rows)} points, more than max_peak_points={config.max_peak_points}")
    return peak_outliers_kernel(rows, points.layer, points.r, points.z, points.coarse, float(binning.curvature),
                                abs(float(qpt)), bool(binning.exact), config.tolerances(float(qpt)),
                                config.min_points if config.one_per_layer else 0)


def cot_theta_outliers(r, z, config: SeedConfig = SeedConfig(), layer=None) -> np.ndarray:
    """Outlier flags for the points (r, z) of one seed (see acts_hough.hough.cleaning).

    ``layer`` (optional): points on the same layer are not compared with each other.
    """
    # contiguous: a strided column (a table's z) would compile the kernels once more
    r = np.ascontiguousarray(r, np.float64)
    z = np.ascontiguousarray(z, np.float64)
    layer = np.arange(len(r)) if layer is None else np.ascontiguousarray(layer, np.int64)
    return seed_outliers(r, z, layer, (config.theta_tolerance, config.position_uncertainty_mm, 0.0, 0.0))
