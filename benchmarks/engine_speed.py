"""Per-stage time of the Hough engine per event, on chain events or a synthetic one.

    python benchmarks/engine_speed.py --dataset OUT/dataset/tracker_hits.parquet   # every event (>= 5 wanted)
    python benchmarks/engine_speed.py --dataset ... --threads 2      # also slices in parallel, same job
    python benchmarks/engine_speed.py [--particles 11000] [--noise 15000]   # a toy event instead

Events come from a dataset written by the chain (real ACTS simulation: ttbar PU200 for
the engine's figures), or from acts_hough.detectors.toy (exact helices, a soft
pile-up-like spectrum, uniform noise). Each event runs once to warm up (numba compiles
once per process), then --repeat times; its time is the median. Printed per event and
as mean and maximum over the events: every stage, the total, the fill's time per
point-column update (point-slice entries x q/pT columns), the r-z test plus the ridge
merge, and the ratio to one streaming pass over the 13 x 256 x 7000 bins measured in
the same process (the floor of any plane-based method). With --threads N > 1 the same
events also run with N threads, and the ratio of the two is printed. JSON with --json.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from dataclasses import replace

import numpy as np

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors.toy import make_event, pileup_like
from acts_hough.hough.seeder import STAGES


def cpu_name() -> str:
    try:
        with open("/proc/cpuinfo") as f:  # closed: a benchmark run under pytest warns of a leaked file
            for line in f:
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


def load_chain_events(path, first: int, count: int | None):
    """SpacePoints of the events of a chain dataset (tracker_hits.parquet), from row
    ``first`` on (``count``: how many; None: all)."""
    from itertools import islice

    from acts_hough.io.shards import discover_shards, read_shard

    (shard,) = discover_shards([path])
    stop = None if count is None else first + count
    events = [ev.space_points() for ev in islice(read_shard(shard), first, stop)]
    if not events:
        raise SystemExit(f"{path} has no event from row {first} on")
    return events


def time_events(events, config, repeat):
    """Per event: (median total, median stage times, the last result)."""
    seeder = HoughSeeder(config)
    seeder.run(events[0])  # compile
    out = []
    for points in events:
        seeder.run(points)  # first touch of this event's buffers
        runs = []
        for _ in range(repeat):
            t0 = time.perf_counter()
            res = seeder.run(points)
            runs.append((time.perf_counter() - t0, res.timings))
        out.append((statistics.median(t for t, _ in runs),
                     {s: statistics.median(t[s] for _, t in runs) for s in STAGES}, res))
    return out


def summarize(timed, n_qpt):
    """Mean and maximum over the events of the totals and stages, and the derived figures."""
    totals = np.array([t for t, _, _ in timed])
    stages = {s: np.array([st[s] for _, st, _ in timed]) for s in STAGES}
    updates = np.array([res.n_slice_entries * n_qpt for _, _, res in timed], np.float64)
    return dict(
        mean_s=float(totals.mean()), max_s=float(totals.max()),
        stages_mean_s={s: float(v.mean()) for s, v in stages.items()},
        stages_max_s={s: float(v.max()) for s, v in stages.items()},
        fill_ns_per_update=float(1e9 * stages["fill"].sum() / updates.sum()),
        rz_ridges_mean_s=float((stages["rz"] + stages["ridges"]).mean()),
        events=[dict(total_s=float(t), stages_s=st, points=int(res.n_points_used), peaks=len(res.peaks),
                     seeds=len(res.seeds), updates=int(res.n_slice_entries * n_qpt)) for t, st, res in timed],
    )


def print_summary(name, fig, floor):
    print(f"{name}: mean {fig['mean_s'] * 1e3:.1f} ms per event, busiest {fig['max_s'] * 1e3:.1f} ms "
          f"({fig['mean_s'] / floor:.0f} bin passes)")
    print(f"  {'stage':<11s} {'mean ms':>8s} {'max ms':>8s}")
    for s in STAGES:
        print(f"  {s:<11s} {fig['stages_mean_s'][s] * 1e3:8.1f} {fig['stages_max_s'][s] * 1e3:8.1f}")
    print(f"  fill: {fig['fill_ns_per_update']:.2f} ns per point-column update; "
          f"r-z test + ridges: {fig['rz_ridges_mean_s'] * 1e3:.1f} ms per event")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--particles", type=int, default=11000)
    ap.add_argument("--noise", type=int, default=15000)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1, help="also run with this many threads (slices in parallel)")
    ap.add_argument("--windows", action="store_true", help="also cut the 32x32 windows of every peak")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", help="write the figures to this file")
    ap.add_argument("--dataset", help="tracker_hits.parquet of the chain instead of a toy event")
    ap.add_argument("--event", type=int, default=0, help="first row of --dataset to use")
    ap.add_argument("--events", type=int, help="rows of --dataset to use (default: all)")
    ap.add_argument("--detector", default="odd", help="detector profile (generic for the chain's Generic detector)")
    args = ap.parse_args(argv)

    if args.dataset:
        events = load_chain_events(args.dataset, args.event, args.events)
        source = f"{args.dataset}, {len(events)} events from row {args.event}"
    else:
        rng = np.random.default_rng(args.seed)
        events = [make_event(pileup_like(args.particles, rng), rng, n_noise=args.noise).points]
        source = f"toy: {args.particles} pile-up-like particles + {args.noise} noise points"
    config = HoughConfig(detector=args.detector, keep_windows=args.windows)
    acc = config.accumulator
    floor = bin_pass_floor(config.slices.n_slices, acc.n_qpt, acc.n_phi)
    print(f"machine: {cpu_name()}; {source}")
    one = summarize(time_events(events, config, args.repeat), acc.n_qpt)
    for k, ev in enumerate(one["events"]):
        print(f"  event {k}: {ev['points']} points on Hough layers, {ev['updates'] / 1e6:.1f} M point-column "
              f"updates, {ev['peaks']} peaks, {ev['seeds']} seeds: {ev['total_s'] * 1e3:.1f} ms")
    print_summary("1 thread", one, floor)
    figures = dict(machine=cpu_name(), source=source, bin_pass_s=floor, one_thread=one)
    if args.threads > 1:
        many = summarize(time_events(events, replace(config, n_threads=args.threads), args.repeat), acc.n_qpt)
        print_summary(f"{args.threads} threads", many, floor)
        figures["threads"] = args.threads
        figures["many_threads"] = many
        figures["thread_speedup"] = one["mean_s"] / many["mean_s"]
        print(f"{args.threads} threads / 1 thread: {figures['thread_speedup']:.2f}x the events per second")
    print(f"one bin pass (13 planes zeroed and scanned): {floor * 1e3:.2f} ms")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(figures, f, indent=2)


if __name__ == "__main__":
    main()
