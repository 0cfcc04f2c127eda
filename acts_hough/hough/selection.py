"""Peak selection after the classifier: the working point, then a second chance.

A peak scoring at least the working point is kept. Below it, the score becomes an
order: the remaining peaks are taken best first, and one is kept when no more than
``max_shared`` (half, by default) of its seed's points already lie on a kept peak's
seeds. A fake peak
is most often made of the points of real tracks, whose peaks are kept; a true peak
the network doubts whose points nobody else claims is the only candidate for them,
and dropping it would lose its particle. Below ``min_score`` nothing is taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class SecondChanceConfig:
    #: peaks below the working point are considered down to this score (None: never)
    min_score: float | None = 0.05
    #: at most this fraction of the peak's seed points may lie on kept seeds
    max_shared: float = 0.5

    def __post_init__(self):
        if self.min_score is not None and not 0.0 <= self.min_score <= 1.0:
            raise ValueError(f"second_chance.min_score must lie in [0, 1] or be None, got {self.min_score}")
        if not 0.0 <= self.max_shared < 1.0:
            raise ValueError(f"second_chance.max_shared must lie in [0, 1), got {self.max_shared}")


@numba.njit(nogil=True, cache=True)
def _second_chance_kernel(kept, order, score, min_score, max_shared, seed_offsets, seed_rows,
                          seed_peak, first_seed, n_points):
    # the points on the kept peaks' seeds (fallbacks included); a peak taken on its
    # second chance claims the points of its own seed
    used = np.zeros(n_points, np.bool_)
    for k in range(len(seed_peak)):
        if kept[seed_peak[k]]:
            for j in range(seed_offsets[k], seed_offsets[k + 1]):
                used[seed_rows[j]] = True
    for i in range(len(order)):
        p = order[i]
        if kept[p] or score[p] < min_score:
            continue
        k = first_seed[p]
        if k < 0:
            continue
        a, b = seed_offsets[k], seed_offsets[k + 1]
        shared = 0
        for j in range(a, b):
            if used[seed_rows[j]]:
                shared += 1
        if shared <= max_shared * (b - a):
            kept[p] = True
            for j in range(a, b):
                used[seed_rows[j]] = True


def first_seeds(seeds, n_peaks: int) -> np.ndarray:
    """Per peak: the index of its own seed (else its first fallback), -1 without one."""
    first = np.full(n_peaks, -1, np.int64)
    if len(seeds):
        fallback = seeds.fallback if seeds.fallback is not None else np.zeros(len(seeds), bool)
        order = np.lexsort((np.arange(len(seeds)), fallback))[::-1]
        first[seeds.peak[order]] = order  # the last write wins: own seeds, lowest index
    return first


def seeded_peaks(seeds, n_peaks: int) -> np.ndarray:
    """Per peak: does it give a seed? (The cascade rejects the peaks that give none.)"""
    mask = np.zeros(n_peaks, dtype=bool)
    mask[seeds.peak] = True
    return mask


def select_peaks(score, threshold: float, seeds, n_points: int,
                 config: SecondChanceConfig = SecondChanceConfig()) -> np.ndarray:
    """Which peaks are kept (bool per peak): score >= ``threshold``, then the second
    chance in descending score order (stable: equal scores keep peak order)."""
    score = np.asarray(score, np.float32)
    kept = score >= threshold
    if config.min_score is None or len(seeds) == 0:
        return kept
    order = np.argsort(-score, kind="stable")
    _second_chance_kernel(kept, order, score, np.float32(config.min_score), float(config.max_shared),
                          np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                          np.asarray(seeds.peak, np.int64), first_seeds(seeds, len(score)), int(n_points))
    return kept
