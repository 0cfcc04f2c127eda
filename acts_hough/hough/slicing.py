"""Eta slicing: which space points each of the 13 regions of interest sees.

A slice is an eta interval [centre - half_width, centre + half_width] for tracks
from any vertex z0 in [-z0_max, +z0_max]. A point at (r, z) seen from z0 has
eta = asinh((z - z0) / r), which decreases monotonically with z0, so the point's
eta range over the luminous region is [asinh((z - z0_max)/r), asinh((z + z0_max)/r)];
the point belongs to the slice when that range overlaps the slice's interval.
The z0 spread is what makes neighbouring slices overlap.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

#: Slice centres and half-width of the paper's table (printed there rounded to
#: -2.77 ... +2.77 and 0.23): 13 intervals that tile |eta| <= 3 exactly.
PAPER_SLICE_CENTRES = tuple(round(-2.769 + 0.4615 * i, 4) for i in range(13))
PAPER_SLICE_HALF_WIDTH = 0.2308


@dataclass(frozen=True)
class EtaSliceConfig:
    centres: tuple[float, ...] = PAPER_SLICE_CENTRES
    half_width: float = PAPER_SLICE_HALF_WIDTH
    z0_max_mm: float = 150.0
    #: Pixel barrel layers left out of the Hough transform, counted from the beam
    #: pipe (the paper drops the three innermost for their occupancy).
    excluded_pixel_barrel_layers: int = 3

    def __post_init__(self):
        if not 1 <= len(self.centres) <= 64:
            raise ValueError("between 1 and 64 eta slices are supported")
        if self.half_width <= 0 or self.z0_max_mm < 0:
            raise ValueError("half_width must be > 0 and z0_max_mm >= 0")

    @property
    def n_slices(self) -> int:
        return len(self.centres)

    def eta_range(self, s: int) -> tuple[float, float]:
        c = self.centres[s]
        return c - self.half_width, c + self.half_width


def point_eta_range(r, z, z0_max_mm):
    """(eta_min, eta_max) of each point over vertices z0 in [-z0_max, z0_max]."""
    r = np.asarray(r, dtype=np.float64)
    z = np.asarray(z, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):  # a point on the axis spans every eta
        return np.arcsinh((z - z0_max_mm) / r), np.arcsinh((z + z0_max_mm) / r)


def eta_slice_mask(r, z, config: EtaSliceConfig = EtaSliceConfig()) -> np.ndarray:
    """Bit mask per point: bit s set when the point belongs to slice s."""
    eta_lo, eta_hi = point_eta_range(r, z, config.z0_max_mm)
    mask = np.zeros(len(eta_lo), dtype=np.uint64)
    for s in range(config.n_slices):
        lo, hi = config.eta_range(s)
        inside = (eta_hi >= lo) & (eta_lo <= hi)
        mask |= inside.astype(np.uint64) << np.uint64(s)
    return mask


def slice_members(mask: np.ndarray, s: int) -> np.ndarray:
    """Row indices of the points whose mask has bit s."""
    return np.flatnonzero((mask >> np.uint64(s)) & np.uint64(1))


def slice_rows(rows, r, z, config: EtaSliceConfig = EtaSliceConfig()) -> list[np.ndarray]:
    """The rows of ``rows`` (event rows; ``r``, ``z``: the event's columns) in each slice,
    in row order: ``slice_members`` of ``eta_slice_mask`` for every slice, in one pass
    over the mask."""
    rows = np.asarray(rows, np.int64)
    mask = eta_slice_mask(np.asarray(r)[rows], np.asarray(z)[rows], config)
    start, members = _members_kernel(rows, mask, config.n_slices)
    return np.split(members, start[1:-1])


@numba.njit(cache=True)
def _members_kernel(rows, mask, n_slices):
    """(start of each slice, its rows) as CSR, from each row's slice bits."""
    start = np.zeros(n_slices + 1, np.int64)
    for t in range(len(rows)):
        for s in range(n_slices):
            start[s + 1] += (mask[t] >> np.uint64(s)) & np.uint64(1)
    for s in range(n_slices):
        start[s + 1] += start[s]
    members = np.empty(start[-1], np.int64)
    at = start[:-1].copy()
    for t in range(len(rows)):
        for s in range(n_slices):
            if (mask[t] >> np.uint64(s)) & np.uint64(1):
                members[at[s]] = rows[t]
                at[s] += 1
    return start, members
