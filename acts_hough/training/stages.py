"""Peak metrics and pure-seed counts summed over events, stage by stage: peak finding,
the cascade's input (the peaks with a seed), the filtering at a working point and a
scan of thresholds (``evaluate`` and ``working-point``)."""

from __future__ import annotations

import numpy as np

from acts_hough.hough.metrics import PeakPerformance, evaluate_peak_selections, pure_seed_counts
from acts_hough.hough.selection import SecondChanceConfig, seeded_peaks, select_peaks

PEAK_METRICS = ("technical_efficiency", "fake_rate", "duplicate_rate", "peaks_per_particle",
                "peaks_per_event", "true_peaks_per_event", "reconstructable_particles", "events")


class Stage:
    """Peak metrics and pure-seed counts of one selection, summed over events."""

    def __init__(self):
        self.perf, self.found, self.total = [], 0, 0

    def add(self, perf, counts):
        self.perf.append(perf)
        self.found += counts[0]
        self.total += counts[1]

    def summary(self) -> dict:
        s = PeakPerformance.concatenate(self.perf).summary()
        out = {k: s[k] for k in PEAK_METRICS}
        out["pure_seed_efficiency"] = self.found / self.total if self.total else float("nan")
        return out


def add_finding(finding: Stage, seeded: Stage, result, seeds, points, particles, profile) -> None:
    """One event into the peak-finding stage and the cascade's input (the peaks with one
    of ``seeds``); both count the pure seeds of every peak."""
    every = pure_seed_counts(seeds, np.ones(len(result.peaks), bool), points, particles, profile)
    m = evaluate_peak_selections(result.peaks, points, particles, profile,
                                 {"finding": slice(None), "seeded": np.unique(seeds.peak)})
    finding.add(m["finding"], every)
    seeded.add(m["seeded"], every)


def threshold_scan(result, points, particles, profile, thresholds, second_chance=None) -> dict:
    """{threshold: (PeakPerformance, pure-seed counts)} of the peaks the selection keeps
    at each threshold (the filtering stage at that working point, with the seeder's
    second chance; peaks the cascade left without a window score 0)."""
    second_chance = second_chance or SecondChanceConfig()
    score = result.peaks.score
    seeds = result.candidate_seeds
    has_seed = seeded_peaks(seeds, len(score))
    kept = {t: select_peaks(score, t, seeds, len(points), second_chance) & has_seed & (score > 0)
            for t in thresholds}
    perf = evaluate_peak_selections(result.peaks, points, particles, profile, kept)
    return {t: (perf[t], pure_seed_counts(seeds, kept[t], points, particles, profile)) for t in thresholds}
