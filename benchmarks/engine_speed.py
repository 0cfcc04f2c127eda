"""Per-stage time of the Hough engine on a synthetic event the size of ttbar at pile-up 200.

    python benchmarks/engine_speed.py [--particles 11000] [--noise 15000] [--repeat 3] [--threads 1]
    python benchmarks/engine_speed.py --dataset OUT/dataset/tracker_hits.parquet --detector generic

The event comes from acts_hough.detectors.toy (exact helices through the ODD layers, a soft
pile-up-like spectrum, uniform noise), or is the first event of a dataset written
by scripts/full_chain_odd.py (real ACTS simulation). Times are the median over --repeat runs
after one warm-up run (numba compilation); the floor printed beside them is one
pass over the 13 x 256 x 7000 bins measured in the same process, and the ACTS
triplet seeder's 0.57 s per ttbar PU200 event (../shared/reference/anchors.md,
measured on this kind of machine) is quoted for scale. Output also as JSON (--json).
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time

import numpy as np

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors.toy import make_event, pileup_like
from acts_hough.hough.seeder import STAGES

TRIPLET_SEEDING_S = 0.57  # anchors.md: GridTriplet, ttbar PU200, one thread, 2-core machine


def cpu_name() -> str:
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def bin_pass_floor(n_slices, n_qpt, n_phi, repeat=3) -> float:
    """Time of zeroing and scanning every bin once (what any plane-based method pays)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(n_slices):
            plane = np.empty((n_qpt, n_phi), np.uint8)
            plane.fill(0)  # np.zeros maps lazy zero pages that cost nothing to read
            int(plane.max())
        times.append(time.perf_counter() - t0)
    return min(times)


def load_chain_event(path, row):
    """SpacePoints of one event of a chain dataset (tracker_hits.parquet)."""
    from itertools import islice

    from acts_hough.io.shards import discover_shards, read_shard

    (shard,) = discover_shards([path])
    ev = next(islice(read_shard(shard), row, None), None)
    if ev is None:
        raise SystemExit(f"{path} has no row {row}")
    return ev.space_points()


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=11000)
    ap.add_argument("--noise", type=int, default=15000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--windows", action="store_true", help="also cut the 32x32 windows")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--dataset", help="tracker_hits.parquet of the chain instead of a toy event")
    ap.add_argument("--event", type=int, default=0, help="row of --dataset to use")
    ap.add_argument("--detector", default="odd", help="detector profile (generic for the chain's Generic detector)")
    args = ap.parse_args(argv)

    if args.dataset:
        points = load_chain_event(args.dataset, args.event)
        source = f"{args.dataset} row {args.event}"
    else:
        rng = np.random.default_rng(args.seed)
        points = make_event(pileup_like(args.particles, rng), rng, n_noise=args.noise).points
        source = f"toy: {args.particles} pile-up-like particles + {args.noise} noise points"
    config = HoughConfig(detector=args.detector, keep_windows=args.windows, n_threads=args.threads)
    seeder = HoughSeeder(config)
    seeder.run(points)  # compile
    runs = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        res = seeder.run(points)
        total = time.perf_counter() - t0
        runs.append((total, res.timings))
    total = statistics.median(t for t, _ in runs)
    stages = {s: statistics.median(t[s] for _, t in runs) for s in STAGES}
    acc = config.accumulator
    n_bins = config.slices.n_slices * acc.n_qpt * acc.n_phi
    floor = bin_pass_floor(config.slices.n_slices, acc.n_qpt, acc.n_phi)

    print(f"machine: {cpu_name()}, {args.threads} thread(s)")
    print(f"event ({source}): {len(points)} space points, {res.n_points_used} on Hough layers, "
          f"{res.n_slice_entries} point-slice entries; {n_bins / 1e6:.1f} M bins "
          f"({config.slices.n_slices} x {acc.n_qpt} x {acc.n_phi}); "
          f"{res.n_slice_entries * acc.n_qpt / 1e6:.1f} M point-column updates")
    print(f"peaks: {len(res.peaks)}, seeds: {len(res.seeds)}")
    for s in STAGES:
        print(f"  {s:<11s} {stages[s] * 1e3:8.1f} ms")
    print(f"  {'total':<11s} {total * 1e3:8.1f} ms  (one bin pass: {floor * 1e3:.1f} ms, "
          f"total / bin pass = {total / floor:.1f})")
    print(f"total / triplet seeder's {TRIPLET_SEEDING_S} s (anchors.md) = {total / TRIPLET_SEEDING_S:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(dict(machine=cpu_name(), threads=args.threads, total_s=total, stages_s=stages,
                           bin_pass_s=floor, peaks=len(res.peaks), seeds=len(res.seeds),
                           points=len(points), points_used=res.n_points_used, source=source,
                           slice_entries=res.n_slice_entries), f, indent=2)


if __name__ == "__main__":
    main()
