"""Seeds from peaks: one point per layer, innermost first, cleaned by cot(theta).

One per layer: where a layer has several points in the peak bin, the point whose
curve passes closest to the peak's phi at the peak's q/pT is kept (the best
match to the candidate's transverse trajectory; ties go to the first point).

cot(theta) cleaning: for a track from the beam line all pairs of its points share
the polar angle, theta_ij = atan2(r_j - r_i, z_j - z_i). The majority angle is the
median over all pairs; a pair agrees when it lies within
``theta_tolerance + position_uncertainty_mm / distance_ij`` of it (a fixed angular
budget for scattering plus the angular error of two points ``distance_ij`` apart).
A point whose pairs mostly disagree (fewer than half agree) is an outlier and is
removed; the test is repeated until stable. Comparing angles rather than cot
values keeps one tolerance valid from the barrel (theta ~ pi/2) to the forward disks.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from .accumulator import _curve_offset

#: acts.SeedContainer stores the number of points of a seed in 8 bits.
MAX_SEED_POINTS = 255


@dataclass(frozen=True)
class SeedConfig:
    one_per_layer: bool = True
    clean_cot_theta: bool = True
    theta_tolerance: float = 0.01
    position_uncertainty_mm: float = 2.0
    min_points: int = 3
    max_points: int = MAX_SEED_POINTS

    def __post_init__(self):
        if not 3 <= self.min_points <= self.max_points <= MAX_SEED_POINTS:
            raise ValueError(f"need 3 <= min_points <= max_points <= {MAX_SEED_POINTS}")


@dataclass
class Seeds:
    """Seeds as CSR: the points of seed k are ``rows[offsets[k]:offsets[k+1]]``.

    ``rows`` index the event's SpacePoints (innermost first); ``peak`` is the index
    of the peak each seed came from.
    """

    offsets: np.ndarray
    rows: np.ndarray
    peak: np.ndarray

    def __len__(self) -> int:
        return len(self.peak)

    def points_of(self, k: int) -> np.ndarray:
        return self.rows[self.offsets[k] : self.offsets[k + 1]]

    def sizes(self) -> np.ndarray:
        return np.diff(self.offsets)

    @staticmethod
    def empty() -> Seeds:
        return Seeds(np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))


@numba.njit(cache=True)
def _outliers(r, z, theta_tol, sigma):
    """Boolean outlier flags of one seed's points by pairwise polar-angle consistency."""
    n = len(r)
    bad = np.zeros(n, dtype=np.bool_)
    for _ in range(n):
        alive = np.flatnonzero(~bad)
        m = len(alive)
        if m < 3:
            return bad
        npair = m * (m - 1) // 2
        theta = np.empty(npair)
        tol = np.empty(npair)
        k = 0
        for a in range(m):
            for b in range(a + 1, m):
                dr = r[alive[b]] - r[alive[a]]
                dz = z[alive[b]] - z[alive[a]]
                theta[k] = math.atan2(dr, dz)
                tol[k] = theta_tol + sigma / max(math.hypot(dr, dz), 1e-6)
                k += 1
        ref = np.median(theta)
        agree = np.zeros(m, dtype=np.int64)
        k = 0
        for a in range(m):
            for b in range(a + 1, m):
                d = theta[k] - ref
                # theta lies in (-pi, pi]; a pair taken the "wrong way" round is
                # the same line, so compare modulo pi
                if d > 0.5 * math.pi:
                    d -= math.pi
                elif d < -0.5 * math.pi:
                    d += math.pi
                if abs(d) <= tol[k]:
                    agree[a] += 1
                    agree[b] += 1
                k += 1
        changed = False
        for a in range(m):
            if 2 * agree[a] < m - 1:
                bad[alive[a]] = True
                changed = True
        if not changed:
            return bad
    return bad


@numba.njit(cache=True)
def _build_seeds_kernel(
    peak_offsets,
    peak_rows,
    layer,
    r,
    z,
    phi,
    peak_qpt,
    peak_phi,
    curvature,
    exact,
    one_per_layer,
    clean,
    theta_tol,
    sigma,
    min_points,
    max_points,
):
    n_peaks = len(peak_offsets) - 1
    out_offsets = np.zeros(n_peaks + 1, dtype=np.int64)
    out_rows = np.empty(len(peak_rows), dtype=np.int64)
    out_peak = np.empty(n_peaks, dtype=np.int64)
    n_seeds = 0
    n_out = 0
    for k in range(n_peaks):
        rows = peak_rows[peak_offsets[k] : peak_offsets[k + 1]]
        if one_per_layer:
            m = len(rows)
            resid = np.empty(m)
            for a in range(m):
                q = rows[a]
                d = phi[q] + _curve_offset(r[q] * curvature * peak_qpt[k], exact) - peak_phi[k]
                d = (d + math.pi) % (2.0 * math.pi) - math.pi
                resid[a] = abs(d)
            keep = np.zeros(m, dtype=np.bool_)
            order = np.argsort(layer[rows], kind="mergesort")
            a = 0
            while a < m:
                b = a
                best = a
                while b < m and layer[rows[order[b]]] == layer[rows[order[a]]]:
                    if resid[order[b]] < resid[order[best]]:
                        best = b
                    b += 1
                keep[order[best]] = True
                a = b
            rows = rows[keep]
        if len(rows) < min_points:
            continue
        rows = rows[np.argsort(r[rows], kind="mergesort")]
        if clean:
            bad = _outliers(r[rows], z[rows], theta_tol, sigma)
            rows = rows[~bad]
        if len(rows) < min_points:
            continue
        rows = rows[:max_points]
        out_rows[n_out : n_out + len(rows)] = rows
        n_out += len(rows)
        out_peak[n_seeds] = k
        n_seeds += 1
        out_offsets[n_seeds] = n_out
    return out_offsets[: n_seeds + 1].copy(), out_rows[:n_out].copy(), out_peak[:n_seeds].copy()


def build_seeds(
    peak_offsets,
    peak_rows,
    layer,
    r,
    z,
    phi,
    peak_qpt,
    peak_phi,
    curvature: float,
    exact: bool,
    config: SeedConfig = SeedConfig(),
) -> Seeds:
    """Seeds of the given peaks (CSR of event rows per peak) with the event's columns."""
    if len(peak_offsets) <= 1:
        return Seeds.empty()
    offsets, rows, peak = _build_seeds_kernel(
        np.asarray(peak_offsets, np.int64),
        np.asarray(peak_rows, np.int64),
        np.asarray(layer, np.int64),
        np.asarray(r, np.float64),
        np.asarray(z, np.float64),
        np.asarray(phi, np.float64),
        np.asarray(peak_qpt, np.float64),
        np.asarray(peak_phi, np.float64),
        float(curvature),
        bool(exact),
        config.one_per_layer,
        config.clean_cot_theta,
        config.theta_tolerance,
        config.position_uncertainty_mm,
        config.min_points,
        config.max_points,
    )
    return Seeds(offsets, rows, peak)


def cot_theta_outliers(r, z, config: SeedConfig = SeedConfig()) -> np.ndarray:
    """Outlier flags for the points (r, z) of one seed (see the module docstring)."""
    r = np.asarray(r, np.float64)
    z = np.asarray(z, np.float64)
    return _outliers(r, z, config.theta_tolerance, config.position_uncertainty_mm)
