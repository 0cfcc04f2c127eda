"""One event of a shard: seeded, and its rows of the seeds and peaks tables, its truth
metrics and counts."""

from __future__ import annotations

import time

import numpy as np

from acts_hough.dataset.options import ProcessOptions
from acts_hough.hough.metrics import associate, evaluate_peaks
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.io.events import event_space_points

_SEEDERS: dict = {}


def cached_seeder(options: ProcessOptions) -> HoughSeeder:
    """One seeder per options in each process (workers process many shards)."""
    key = options.fingerprint()
    s = _SEEDERS.get(key)
    if s is None:
        s = _SEEDERS[key] = HoughSeeder(options.config)
    return s


def process_event(ev, seeder: HoughSeeder, options: ProcessOptions):
    """({"seeds": row, "peaks": row}, {stage: PeakPerformance} or None, counts) of an
    EventData; ValueError when its hits are unusable."""
    profile = seeder.profile
    points, n_pair, n_single = event_space_points(ev, profile, options.long_strips, options.coarse_z)
    t0 = time.perf_counter()
    res = seeder.run(points)
    dt = time.perf_counter() - t0
    peaks, seeds = res.peaks, res.seeds
    src = points.source_index
    seed_rows = src[seeds.rows]
    peak_rows = src[peaks.rows]
    sp = seeds.peak
    seeds_row = {
        "event_id": ev.event_id,
        "seed_hits": (seeds.offsets, seed_rows.astype(np.int64)),
        "seed_qpt": peaks.qpt[sp].astype(np.float32),
        "seed_phi": peaks.phi[sp].astype(np.float32),
        "seed_slice": peaks.slice[sp].astype(np.int16),
        "seed_score": peaks.score[sp].astype(np.float32),
        "seed_peak": sp.astype(np.int32),
    }
    peaks_row = {
        "event_id": ev.event_id,
        "peak_slice": peaks.slice.astype(np.int16),
        "peak_qpt": peaks.qpt.astype(np.float32),
        "peak_phi": peaks.phi.astype(np.float32),
        "peak_n_layers": peaks.n_layers.astype(np.uint8),
        "peak_score": peaks.score.astype(np.float32),
        "peak_kept": peaks.kept.astype(bool),
        "peak_hits": (peaks.offsets, peak_rows.astype(np.int64)),
    }
    perf = None
    if points.has_truth:
        peaks_row["peak_particle"] = associate(peaks.offsets, peaks.rows, points.particle_id)
        if ev.particles is not None:
            perf = evaluate_peaks(res.peaks, points, ev.particles, profile)
    st = dict(hits=ev.n_hits, hits_used=res.n_points_used, hits_dropped=int(ev.n_hits - len(points)),
              seeds=len(seeds), peaks=len(peaks), strips_paired=n_pair, strips_unpaired=n_single,
              seed_s=dt)
    return {"seeds": seeds_row, "peaks": peaks_row}, perf, st
