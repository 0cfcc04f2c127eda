"""The (q/pT, phi) plane: its binning and the curve a space point draws on it.

A space point at (r_s, phi_s) maps to the curve of tracks through it,
phi(q/pT) = phi_s + asin(r_s * A * q/pT) (exact, d0 = 0), or its small-curvature
form phi_s + r_s * A * q/pT (the paper's equation). A = 0.299792458 * B / 2 per
mm per (GeV/e).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

#: Speed of light in the units used here: A = C_MM_GEV * B[T] / 2.
C_GEV_PER_T_MM = 0.299792458e-3


@dataclass(frozen=True)
class AccumulatorConfig:
    n_phi: int = 7000
    n_qpt: int = 256
    #: |q/pT| range in e/GeV; 1/0.9 as in the authors' prototype (pT >= 0.9 GeV).
    qpt_max: float = 1.0 / 0.9
    #: Bins finer below this |q/pT| (0.05 e/GeV = pT > 20 GeV, as in the paper).
    qpt_fine_max: float = 0.05
    #: Number of the n_qpt bins that cover |q/pT| < qpt_fine_max.
    n_qpt_fine: int = 64
    bfield_tesla: float = 2.0
    #: Use phi_s + asin(r A q/pT) (True) or the linear phi_s + r A q/pT (False).
    exact: bool = True
    #: Extra phi bins filled on each side of a point's curve in every column.
    phi_extension: int = 0
    #: "span": a point fills every phi bin its curve crosses within the column;
    #: "centre": only the bin of the curve at the column's centre q/pT.
    line_mode: str = "span"

    def __post_init__(self):
        if self.n_phi < 32 or self.n_qpt < 4:
            raise ValueError("the plane needs at least 4 q/pT and 32 phi bins")
        if not 0 < self.qpt_fine_max < self.qpt_max:
            raise ValueError("need 0 < qpt_fine_max < qpt_max")
        coarse = self.n_qpt - self.n_qpt_fine
        if self.n_qpt_fine < 0 or self.n_qpt_fine % 2 or coarse <= 0 or coarse % 2:
            raise ValueError("n_qpt_fine and n_qpt - n_qpt_fine must be even and positive")
        if not (isinstance(self.bfield_tesla, (int, float)) and math.isfinite(self.bfield_tesla)
                and self.bfield_tesla > 0):
            raise ValueError(f"bfield_tesla must be a finite number > 0, got {self.bfield_tesla!r}")
        if self.phi_extension < 0:
            raise ValueError("phi_extension must be >= 0")
        if self.line_mode not in ("span", "centre"):
            raise ValueError("line_mode must be 'span' or 'centre'")

    @property
    def curvature_constant(self) -> float:
        """A in phi = phi_s + r A q/pT, per mm per (GeV/e)."""
        return C_GEV_PER_T_MM * self.bfield_tesla / 2.0

    @property
    def phi_bin_width(self) -> float:
        return 2.0 * math.pi / self.n_phi


def qpt_bin_edges(config: AccumulatorConfig = AccumulatorConfig()) -> np.ndarray:
    """Non-uniform q/pT edges, symmetric about 0.

    ``n_qpt_fine`` equal bins cover [-qpt_fine_max, qpt_fine_max] and the remaining
    bins split the two outer ranges equally. With the defaults: 64 bins of
    0.0016 e/GeV for pT > 20 GeV (7x finer than the rest) and 2 x 96 bins of
    0.0111 e/GeV down to pT = 0.9 GeV. High-pT tracks are squeezed near q/pT = 0;
    the finer bins keep close stiff tracks apart while the low-pT region, where
    tracks spread out anyway, keeps a bin width close to the uniform 0.0087.
    """
    half_coarse = (config.n_qpt - config.n_qpt_fine) // 2
    outer = np.linspace(config.qpt_fine_max, config.qpt_max, half_coarse + 1)
    inner = np.linspace(-config.qpt_fine_max, config.qpt_fine_max, config.n_qpt_fine + 1)
    return np.concatenate([-outer[::-1], inner[1:-1], outer])


def qpt_bin_centres(edges: np.ndarray) -> np.ndarray:
    return 0.5 * (edges[1:] + edges[:-1])


def _qpt_samples(edges, config):
    """Where the kernels evaluate the curves: column edges (span) or centres."""
    edges = np.asarray(edges, dtype=np.float64)
    return np.ascontiguousarray(qpt_bin_centres(edges) if config.line_mode == "centre" else edges)


def phi_bin_centres(n_phi: int) -> np.ndarray:
    return -math.pi + (np.arange(n_phi) + 0.5) * (2.0 * math.pi / n_phi)


def curve_phi(phi_s, r, qpt, config: AccumulatorConfig):
    """phi of the track with q/pT ``qpt`` through (r, phi_s) (numpy, for checks)."""
    x = np.asarray(r) * config.curvature_constant * np.asarray(qpt)
    return np.asarray(phi_s) + (np.arcsin(x) if config.exact else x)


#: An unreachable curve position (|r A q/pT| >= 1) as an integer bin.
NO_BIN = -(1 << 30)


@numba.njit(inline="always")
def asin_series(x):
    """The Taylor series of asin(x) to x^11 (the one expression every kernel uses, so
    that their curve positions agree bit for bit)."""
    x2 = x * x
    return x * (
        1.0
        + x2
        * (
            1.0 / 6.0
            + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))
        )
    )


@numba.njit(inline="always")
def _curve_offset(x, exact):
    """asin(x) (exact) or x; NaN-free: returns 2.0 (impossible) when |x| >= 1."""
    if not exact:
        return x
    ax = abs(x)
    if ax < 0.6:
        # Taylor series of asin to x^11: error < 3e-6 rad at |x| = 0.6, far below
        # a phi bin (9e-4 rad), and several times cheaper than asin itself.
        return asin_series(x)
    if ax < 1.0:
        return math.asin(x)
    return 2.0 * math.pi * 10.0


@numba.njit(inline="always")
def _curve_position(phi_s, r_a, qpt, exact, inv_dphi, pad):
    """Phi-bin coordinate of the curve at ``qpt`` in a plane padded by ``pad`` bins.

    Returns -1e9 where the curve cannot reach ``qpt`` (|r A q/pT| >= 1).
    """
    off = _curve_offset(r_a * qpt, exact)
    if off > 2.0 * math.pi:
        return -1.0e9
    return (phi_s + math.pi + off) * inv_dphi + pad


@dataclass(frozen=True)
class PlaneBinning:
    """What the stages derive from an AccumulatorConfig, once per seeder: the bin
    edges and centres, the curvature constant A and the curve's form."""

    qpt_edges: np.ndarray
    qpt_centres: np.ndarray
    phi_centres: np.ndarray
    curvature: float
    exact: bool
    phi_bin_width: float

    @classmethod
    def of(cls, config: AccumulatorConfig) -> PlaneBinning:
        edges = qpt_bin_edges(config)
        return cls(edges, qpt_bin_centres(edges), phi_bin_centres(config.n_phi),
                   config.curvature_constant, config.exact, config.phi_bin_width)
