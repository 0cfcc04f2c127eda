"""ColliderML's "tracking_latency" task for the Hough seeder: events per second per core
on ttbar PU200, three ways, on the same events.

    python benchmarks/tracking_latency.py --run-chain 10 [--seed 9401] [-o OUT]
    python benchmarks/tracking_latency.py CHAIN_OUTPUT... [-o OUT] [--max-events N]

CHAIN_OUTPUT: folders written by ``scripts/full_chain_odd.py --ttbar --seeding hough
-j 1`` (each holds ``dataset/`` and the Sequencer's ``timing.csv``); ``--run-chain N``
runs that chain on N new events first, in this job. On their events:

* **engine alone**: ``HoughSeeder.run`` on each event's space points, one thread, the
  points read beforehand (as ``process`` builds them), timed per event; wall and CPU;
* **process end to end**: ``acts-hough process DATASETS -j 1`` (reading, seeding,
  writing its Parquet outputs), a fresh output folder; the rates of its summary's
  ``tracking_latency``;
* **the chain's Hough branch**: from each chain's ``timing.csv`` (-j 1: the
  Sequencer's time per algorithm per event), the seeding (space-point making and the
  Hough seeding algorithm) and the whole branch (seeding, parameter estimation, CKF,
  ambiguity resolution, the performance writers), weighted by the events.

The chain's figures are those of the run that made the events (with ``--run-chain``:
in this job, just before the other two; else the machine as it was then). The engine
alone and ``process`` seed the events as ``process`` does by default: as the data say
of themselves (a chain's dataset records its detector and field; an older one, which
does not, is taken for ColliderML's: the ``colliderml`` preset, 3 T). The figures go to
OUT/tracking_latency.json.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from engine_speed import cpu_name  # noqa: E402

#: the Hough branch's seeding in the chain's timing.csv (acts_hough/timing.py's names)
SEEDING_ALGORITHMS = ("Algorithm:SpacePointMaker", "Algorithm:HoughSeedingAlgorithm")


def engine_alone(datasets, max_events):
    from acts_hough.dataset.event import cached_seeder
    from acts_hough.dataset.options import ProcessOptions
    from acts_hough.io.description import shards_description
    from acts_hough.io.events import event_space_points
    from acts_hough.io.shards import discover_shards, read_shard
    from acts_hough.seeder_config import build_data_config, preset

    shards = discover_shards([d / "dataset" for d in datasets])
    config, name = build_data_config(shards_description(shards))  # as process's default
    options = ProcessOptions(config, preset=name, coarse_z=preset(name).coarse_z)
    seeder = cached_seeder(options)
    points = []
    for sh in shards:
        for ev in read_shard(sh, options.batch_events):
            p, _, _ = event_space_points(ev, seeder.profile, options.long_strips, options.coarse_z)
            points.append(p)
            if len(points) >= max_events:
                break
        if len(points) >= max_events:
            break
    seeder.run(points[0])  # the kernels loaded (numba's cache) before the timing
    wall, cpu = [], []
    for p in points:
        t, c = time.perf_counter(), time.thread_time()
        seeder.run(p)
        cpu.append(time.thread_time() - c)
        wall.append(time.perf_counter() - t)
    return {"events": len(points), "wall_s_per_event": statistics.mean(wall),
            "cpu_s_per_event": statistics.mean(cpu), "events_per_s_per_core": 1.0 / statistics.mean(wall),
            "events_per_cpu_s": 1.0 / statistics.mean(cpu)}


def process_end_to_end(datasets, out: Path):
    shutil.rmtree(out, ignore_errors=True)
    cmd = [sys.executable, "-m", "acts_hough.cli", "process", *(str((d / "dataset").resolve()) for d in datasets),
           "-o", str(out.resolve()), "-j", "1", "-q"]
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=out.parent)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"process failed (exit {proc.returncode})")
    s = json.loads((out / "summary.json").read_text())
    lat = s["tracking_latency"]
    return {"events": s["totals"]["events"], "wall_s": s["throughput"]["wall_s"],
            "events_per_s_per_core": lat["process_events_per_s_per_core"],
            "events_per_cpu_s": lat["process_events_per_cpu_s"],
            "engine_events_per_s_per_core": lat["engine_events_per_s_per_core"]}


def chain_branch(datasets):
    seeding = branch = 0.0
    events = 0
    for d in datasets:
        n = json.loads((d / "summary.json").read_text())["events"]
        rows = list(csv.DictReader(open(d / "timing.csv")))
        seeding += sum(float(r["time_total_s"]) for r in rows if r["identifier"] in SEEDING_ALGORITHMS)
        branch += sum(float(r["time_total_s"]) for r in rows if r.get("branch") == "hough")
        events += n
    return {"events": events, "seeding_s_per_event": seeding / events, "branch_s_per_event": branch / events,
            "seeding_events_per_s_per_core": events / seeding, "branch_events_per_s_per_core": events / branch}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("chains", nargs="*", type=Path, help="chain output folders (-j 1, --seeding hough)")
    ap.add_argument("--run-chain", type=int, default=0, metavar="N",
                    help="run the chain on N new ttbar PU200 events first (-j 1, --seeding hough)")
    ap.add_argument("--seed", type=int, default=9401, help="the chain's seed with --run-chain")
    ap.add_argument("-o", "--output", type=Path, default=Path("out/tracking_latency"))
    ap.add_argument("--max-events", type=int, default=50, help="events of the engine-alone timing")
    args = ap.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    if args.run_chain:
        chain_out = args.output / f"chain_{args.seed}"
        cmd = [sys.executable, str(REPO / "scripts" / "full_chain_odd.py"), "--ttbar", "-n", str(args.run_chain),
               "--seed", str(args.seed), "--seeding", "hough", "-j", "1", "-q", "-o", str(chain_out)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
            raise SystemExit(f"the chain failed (exit {proc.returncode})")
        args.chains = [*args.chains, chain_out]
    if not args.chains:
        ap.error("chain output folders, or --run-chain N")
    for d in args.chains:
        if not (d / "timing.csv").is_file() or not (d / "dataset").is_dir():
            raise SystemExit(f"{d}: no timing.csv and dataset/ (a full_chain_odd.py output folder?)")
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores")
    eng = engine_alone(args.chains, args.max_events)
    proc = process_end_to_end(args.chains, args.output / "process")
    chain = chain_branch(args.chains)
    print("\nttbar PU200, events per second per core (one thread / one worker / -j 1):")
    print(f"{'':32s} {'events/s/core':>14s} {'s/event':>8s} {'events':>7s}")
    print(f"{'engine alone (wall)':32s} {eng['events_per_s_per_core']:14.3f} {eng['wall_s_per_event']:8.3f} "
          f"{eng['events']:7d}")
    print(f"{'engine alone (CPU)':32s} {eng['events_per_cpu_s']:14.3f} {eng['cpu_s_per_event']:8.3f} "
          f"{eng['events']:7d}")
    print(f"{'process end to end (wall)':32s} {proc['events_per_s_per_core']:14.3f} "
          f"{1 / proc['events_per_s_per_core']:8.3f} {proc['events']:7d}")
    print(f"{'process end to end (CPU)':32s} {proc['events_per_cpu_s']:14.3f} {1 / proc['events_per_cpu_s']:8.3f} "
          f"{proc['events']:7d}")
    print(f"{'chain, Hough seeding':32s} {chain['seeding_events_per_s_per_core']:14.3f} "
          f"{chain['seeding_s_per_event']:8.3f} {chain['events']:7d}")
    print(f"{'chain, whole Hough branch':32s} {chain['branch_events_per_s_per_core']:14.3f} "
          f"{chain['branch_s_per_event']:8.3f} {chain['events']:7d}")
    print(f"process / engine alone: {proc['events_per_s_per_core'] / eng['events_per_s_per_core']:.3f}")
    (args.output / "tracking_latency.json").write_text(json.dumps(
        {"machine": cpu_name(), "cores": os.cpu_count(), "engine_alone": eng, "process": proc,
         "chain_hough_branch": chain}, indent=2) + "\n")
    print(f"figures: {args.output / 'tracking_latency.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
