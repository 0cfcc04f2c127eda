"""Peak finding in a layer-count plane: local maxima with plateau clustering.

A bin is a candidate when it holds at least ``threshold`` layers and no 8-neighbour
is higher (phi wraps around; beyond the q/pT edges counts are 0). Candidates that
touch (8-connectivity) and have the same count form one plateau; each plateau gives
one peak at the member nearest to the plateau's centroid, so a flat top yields a
single candidate and nothing depends on the scan order.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class PeakFinderConfig:
    #: Minimum number of distinct layers in a peak bin where no table per slice
    #: applies. 5, not the authors' prototype's 6: a track crosses only 5-6 Hough
    #: layers at |eta| ~ 1-1.5 in the ODD.
    threshold: int = 5
    #: Merge touching equal-height maxima into one peak (the paper's plateau clustering).
    plateau_clustering: bool = True
    #: Half-width of the neighbourhood a maximum must dominate: 1 is the 3 x 3
    #: local maximum; larger values suppress the side maxima that surround
    #: dense regions (the authors' prototype uses a 16 x 16 sliding window).
    neighbourhood: int = 1
    #: Threshold per eta slice (one entry per slice), replacing ``threshold``;
    #: "detector": the detector profile's table where it has one for this number of
    #: slices; None: ``threshold`` everywhere. The ODD table (6 where tracks cross 7
    #: layers or more) cuts the maxima but costs CKF efficiency where a track's only
    #: peaks hold 5 layers, so it is not the default (NOTES.md).
    slice_thresholds: tuple[int, ...] | str | None = None

    def __post_init__(self):
        if not 1 <= self.threshold <= 255:
            raise ValueError("threshold must be between 1 and 255 layers")
        if not 1 <= self.neighbourhood <= 16:
            raise ValueError("neighbourhood must be between 1 and 16 bins")
        if isinstance(self.slice_thresholds, str):
            if self.slice_thresholds != "detector":
                raise ValueError(f"slice_thresholds: a tuple, 'detector' or None, got {self.slice_thresholds!r}")
        elif self.slice_thresholds is not None:
            if not all(isinstance(t, (int, np.integer)) and 1 <= t <= 255 for t in self.slice_thresholds):
                raise ValueError(f"slice_thresholds must be integers between 1 and 255, got {self.slice_thresholds}")

    def thresholds(self, n_slices: int, detector_table=None) -> np.ndarray:
        """The threshold of each of ``n_slices`` slices (``detector_table``: the profile's)."""
        table = self.slice_thresholds
        if table == "detector":
            table = detector_table if detector_table is not None and len(detector_table) == n_slices else None
        if table is None:
            return np.full(n_slices, self.threshold, dtype=np.int64)
        if len(table) != n_slices:
            raise ValueError(f"slice_thresholds has {len(self.slice_thresholds)} entries for "
                             f"{n_slices} eta slices")
        return np.asarray(table, dtype=np.int64)


@numba.njit(inline="always")
def is_local_max(plane, i, j, w, col0, n_cols):
    """No bin within +-w of (i, j) is higher; columns col0..col0+n_cols-1 wrap around.

    ``col0`` lets the accumulator test its padded plane (whose central n_cols
    columns are the real phi range) without copying it.
    """
    n_rows = plane.shape[0]
    v = plane[i, j]
    jc = j - col0
    for di in range(-w, w + 1):
        ii = i + di
        if ii < 0 or ii >= n_rows:
            continue
        for dj in range(-w, w + 1):
            if di == 0 and dj == 0:
                continue
            jj = jc + dj
            if jj < 0:
                jj += n_cols
            elif jj >= n_cols:
                jj -= n_cols
            if plane[ii, col0 + jj] > v:
                return False
    return True




@numba.njit(inline="always")
def _find_root(parent, a):
    while parent[a] != a:
        parent[a] = parent[parent[a]]
        a = parent[a]
    return a


@numba.njit(inline="always")
def _union(parent, a, b):
    """Join the sets of a and b (the root: the lower index, the first in scan order)."""
    ra = _find_root(parent, a)
    rb = _find_root(parent, b)
    if ra != rb:
        if ra < rb:
            parent[rb] = ra
        else:
            parent[ra] = rb


@numba.njit(inline="always")
def wrap_phi_bin(j, n_phi):
    """A phi bin index one window away from the plane, back into 0..n_phi-1 (phi is periodic)."""
    if j < 0:
        return j + n_phi
    if j >= n_phi:
        return j - n_phi
    return j


@numba.njit(nogil=True, cache=True)
def _cluster_plateaux(plane, qi, pj, cand_map, w):
    """Union touching equal-height candidates; return representatives and sizes."""
    return _plateau_representatives(_union_touching(plane, qi, pj, cand_map, w), qi, pj, plane.shape[1])


@numba.njit(inline="always")
def _union_touching(plane, qi, pj, cand_map, w):
    """The union-find parents of the candidates, equal-height neighbours joined (a
    set's root is its first member in scan order).

    The candidates come in scan order (by row, then phi bin). A candidate only joins
    later ones, which lie in its own row or the w rows after it: ``cand_map``'s first
    w + 1 rows serve as a ring of those rows' candidate ids, so that the lookups stay
    within a few rows of cache instead of spanning the plane (the ring is left at -1).
    """
    n_qpt, n_phi = plane.shape
    n = len(qi)
    ring = min(w + 1, n_qpt)  # rows i .. i + w, or all of a plane of fewer rows
    parent = np.arange(n)
    # first candidate of each row (rows without candidates: the next one's)
    row_start = np.full(n_qpt + 1, n, dtype=np.int64)
    for c in range(n - 1, -1, -1):
        row_start[qi[c]] = c
    for i in range(n_qpt - 1, -1, -1):
        row_start[i] = min(row_start[i], row_start[i + 1])
    for i in range(min(w, n_qpt)):  # the rows after row 0 that the ring holds at first
        for c in range(row_start[i], row_start[i + 1]):
            cand_map[i % ring, pj[c]] = c
    for i in range(n_qpt):
        if i + w < n_qpt:  # bring row i + w into the ring
            for c in range(row_start[i + w], row_start[i + w + 1]):
                cand_map[(i + w) % ring, pj[c]] = c
        for c in range(row_start[i], row_start[i + 1]):
            j = pj[c]
            v = plane[i, j]
            for di in range(0, w + 1):
                ii = i + di
                if ii >= n_qpt:
                    break
                r = ii % ring
                # in its own row a candidate joins only those after it: on its right
                # here, across -pi below
                for dj in range(-w if di else 1, w + 1):
                    # unsigned: no negative-index wrap-around on the two reads
                    jj = np.uint64(wrap_phi_bin(j + dj, n_phi))
                    # the height first: a maximum's neighbours are mostly lower, and the
                    # plane's row is in cache where the map's is not
                    if plane[np.uint64(ii), jj] != v:
                        continue
                    o = cand_map[np.uint64(r), jj]
                    if o > c:
                        _union(parent, c, o)
        # the row's first candidates join the last ones of the same row across -pi
        for c in range(row_start[i], row_start[i + 1]):
            j = pj[c]
            if j >= w:
                break
            for jj in range(j - w + n_phi, n_phi):
                o = cand_map[i % ring, jj]
                if o > c and plane[i, jj] == plane[i, j]:
                    _union(parent, c, o)
        for c in range(row_start[i], row_start[i + 1]):  # row i leaves the ring
            cand_map[i % ring, pj[c]] = -1
    return parent


@numba.njit(inline="always")
def _plateau_representatives(parent, qi, pj, n_phi):
    """Per plateau (in scan order of its first member): the member nearest to its
    centroid, and its size."""
    n = len(qi)
    # centroid per root, phi unwrapped relative to the root member
    root = np.empty(n, dtype=np.int64)
    size = np.zeros(n, dtype=np.int64)
    sum_i = np.zeros(n, dtype=np.float64)
    sum_j = np.zeros(n, dtype=np.float64)
    for c in range(n):
        rt = np.uint64(_find_root(parent, c))  # unsigned: no negative-index wrap-around
        root[c] = rt
        dj = pj[c] - pj[rt]
        if dj > n_phi // 2:
            dj -= n_phi
        elif dj < -(n_phi // 2):
            dj += n_phi
        size[rt] += 1
        sum_i[rt] += qi[c]
        sum_j[rt] += dj
    best = np.full(n, -1, dtype=np.int64)
    best_d = np.full(n, np.inf)
    for c in range(n):
        rt = np.uint64(root[c])
        ci = sum_i[rt] / size[rt]
        cj = sum_j[rt] / size[rt]
        dj = pj[c] - pj[rt]
        if dj > n_phi // 2:
            dj -= n_phi
        elif dj < -(n_phi // 2):
            dj += n_phi
        d = (qi[c] - ci) ** 2 + (dj - cj) ** 2
        if d < best_d[rt]:
            best_d[rt] = d
            best[rt] = c
    n_out = 0
    for c in range(n):
        if root[c] == c:
            n_out += 1
    out_rep = np.empty(n_out, dtype=np.int64)
    out_size = np.empty(n_out, dtype=np.int32)
    k = 0
    for c in range(n):  # roots are the lowest-index members: scan order is kept
        if root[c] == c:
            out_rep[k] = best[c]
            out_size[k] = size[c]
            k += 1
    return out_rep, out_size


def cluster_plateaux(plane, qi, pj, config: PeakFinderConfig = PeakFinderConfig(), cand_map=None):
    """One representative per plateau of the candidate maxima (qi, pj).

    Returns (index of each representative in the candidates, plateau size).
    ``cand_map`` is an optional int32 scratch plane shaped like ``plane`` and
    filled with -1 (it is left that way).
    """
    if not config.plateau_clustering or len(qi) == 0:
        return np.arange(len(qi)), np.ones(len(qi), dtype=np.int32)
    if cand_map is None:
        cand_map = np.full(plane.shape, -1, dtype=np.int32)
    return _cluster_plateaux(plane, qi, pj, cand_map, config.neighbourhood)


