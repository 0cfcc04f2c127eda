"""Seeds from peaks: one point per layer, innermost first, cleaned by cot(theta).

One per layer: where a layer has several points in the peak bin, the point whose
curve passes closest to the peak's phi at the peak's q/pT is kept (the best
match to the candidate's transverse trajectory; ties go to the first point).

cot(theta) cleaning: for a track from the beam line all pairs of its points share
the polar angle theta_ij of the segment (r_j - r_i, z_j - z_i), cot(theta_ij) =
dz/dr. The majority direction is the median over all pairs; a pair agrees when its
angle to it is within ``theta_tolerance + position_uncertainty_mm / distance_ij``
(a fixed angular budget for scattering plus the angular error of two points
``distance_ij`` apart), tested as |sin| through a cross product. A point whose
pairs mostly disagree (fewer than half agree) is an outlier and is removed; the
test is repeated until stable. Comparing directions rather than cot values keeps
one tolerance valid from the barrel (theta ~ pi/2, where dr ~ 0 never happens)
to the forward disks (where cot is large and dz is the precise coordinate).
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


@numba.njit(inline="always")
def _insertion_sort_by(idx, n, key):
    """Sort idx[:n] in place by key[idx] (stable); seeds are short, so this wins."""
    for a in range(1, n):
        v = idx[a]
        kv = key[v]
        b = a - 1
        while b >= 0 and key[idx[b]] > kv:
            idx[b + 1] = idx[b]
            b -= 1
        idx[b + 1] = v


@numba.njit(inline="always")
def _median_of(values, n, scratch):
    scratch[:n] = values[:n]
    scratch[:n].sort()
    if n % 2:
        return scratch[n // 2]
    return 0.5 * (scratch[n // 2 - 1] + scratch[n // 2])


@numba.njit(cache=True)
def _outliers_into(r, z, rows, n, theta_tol, sigma, bad, theta, tol, scratch, agree, alive):
    """Flag outliers among rows[:n] (sorted by r) in ``bad[:n]``; see the module docstring."""
    bad[:n] = False
    for _ in range(n):
        m = 0
        for a in range(n):
            if not bad[a]:
                alive[m] = a
                m += 1
        if m < 3:
            return
        # Pair directions as pseudo-angles t = dz / (|dr| + |dz|): monotonic in
        # theta, so their median is the median direction, and free of trig.
        k = 0
        for a in range(m):
            pa = rows[alive[a]]
            for b in range(a + 1, m):
                pb = rows[alive[b]]
                dr = abs(r[pb] - r[pa])
                dz = z[pb] - z[pa]
                theta[k] = dz / max(dr + abs(dz), 1e-12)
                # |sin(angle to the reference)| * distance must stay within
                # theta_tol * distance + sigma (see the module docstring)
                tol[k] = theta_tol * math.sqrt(dr * dr + dz * dz) + sigma
                k += 1
        t_ref = _median_of(theta, k, scratch)
        ref_r = 1.0 - abs(t_ref)
        norm = math.sqrt(ref_r * ref_r + t_ref * t_ref)
        ref_r /= norm
        ref_z = t_ref / norm
        agree[:m] = 0
        k = 0
        for a in range(m):
            pa = rows[alive[a]]
            for b in range(a + 1, m):
                pb = rows[alive[b]]
                cross = abs(r[pb] - r[pa]) * ref_z - (z[pb] - z[pa]) * ref_r
                if abs(cross) <= tol[k]:
                    agree[a] += 1
                    agree[b] += 1
                k += 1
        changed = False
        for a in range(m):
            if 2 * agree[a] < m - 1:
                bad[alive[a]] = True
                changed = True
        if not changed:
            return


@numba.njit(cache=True)
def _outliers(r, z, theta_tol, sigma):
    n = len(r)
    rows = np.arange(n)
    bad = np.zeros(n, dtype=np.bool_)
    npair = max(n * (n - 1) // 2, 1)
    _outliers_into(r, z, rows, n, theta_tol, sigma, bad, np.empty(npair), np.empty(npair),
                   np.empty(npair), np.empty(n, np.int64), np.empty(n, np.int64))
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
    # scratch buffers sized once for the largest peak: no allocation per peak
    m_max = 1
    for k in range(n_peaks):
        m_max = max(m_max, peak_offsets[k + 1] - peak_offsets[k])
    npair = max(m_max * (m_max - 1) // 2, 1)
    buf = np.empty(m_max, dtype=np.int64)
    resid = np.empty(m_max)
    sel = np.empty(m_max, dtype=np.int64)
    bad = np.empty(m_max, dtype=np.bool_)
    theta = np.empty(npair)
    tol = np.empty(npair)
    scratch = np.empty(npair)
    agree = np.empty(m_max, dtype=np.int64)
    alive = np.empty(m_max, dtype=np.int64)
    n_seeds = 0
    n_out = 0
    for k in range(n_peaks):
        start = peak_offsets[k]
        m = peak_offsets[k + 1] - start
        if m < min_points:
            continue
        for a in range(m):
            buf[a] = peak_rows[start + a]
        c = 0
        if one_per_layer:
            _insertion_sort_by(buf, m, layer)
            for a in range(m):
                q = buf[a]
                d = phi[q] + _curve_offset(r[q] * curvature * peak_qpt[k], exact) - peak_phi[k]
                if d > math.pi:  # |d| < 3 pi: no fmod needed
                    d -= 2.0 * math.pi
                elif d < -math.pi:
                    d += 2.0 * math.pi
                resid[a] = abs(d)
            a = 0
            while a < m:
                best = a
                b = a + 1
                while b < m and layer[buf[b]] == layer[buf[a]]:
                    if resid[b] < resid[best]:
                        best = b
                    b += 1
                sel[c] = buf[best]
                c += 1
                a = b
        else:
            sel[:m] = buf[:m]
            c = m
        if c < min_points:
            continue
        _insertion_sort_by(sel, c, r)
        if clean:
            _outliers_into(r, z, sel, c, theta_tol, sigma, bad, theta, tol, scratch, agree, alive)
            kept = 0
            for a in range(c):
                if not bad[a]:
                    sel[kept] = sel[a]
                    kept += 1
            c = kept
        if c < min_points:
            continue
        c = min(c, max_points)
        out_rows[n_out : n_out + c] = sel[:c]
        n_out += c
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
