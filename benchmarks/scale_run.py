"""A run of at least 1,000 ttbar PU200 events through one command, checked and costed
(docs/cluster.md, the million-event plan).

    python benchmarks/scale_run.py CHAIN_OUTPUT... --events 1000 -o OUT [--cores 2] [--via dask|pool]
        [-- PROCESS_OPTION...]

1. **The dataset**: the events of the chain outputs (``full_chain_odd.py --ttbar``
   folders, their ``dataset/``), one shard per chain run; when they hold fewer events
   than ``--events``, the shards are repeated as copies with their event ids moved
   by 10^6 per copy (hits and particles alike) until there are enough. A copy costs
   the seeder exactly what its original does (the seeder is deterministic), so the
   rates hold; the physics figures of such a run are not independent events, and the
   script says how many distinct events there are.
2. **One command**: ``scripts/process_on_cluster.py --system local --cores C -- DATA
   -o OUT/run`` (``--via dask``, the cluster path's stand-in) or ``acts-hough process
   DATA -o OUT/run -j C`` (``--via pool``), with the options after ``--`` (``--preset
   none``, ``--set ...``), timed; its peak memory per process.
3. **Checked**: every event of the inputs has exactly one row in the seeds and the
   peaks outputs (event ids of every shard, compared as sets and counted), the
   summary says every shard done and no event failed; a second run of the same
   command skips every shard (resume) and changes no output file.
4. **Costed**: events per second per core, CPU seconds per event, output bytes per
   event by kind, and the extrapolation to 10^6 events (core-hours, terabytes).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from dask_speed import split_process_options  # noqa: E402
from engine_speed import cpu_name  # noqa: E402

ID_STEP = 1_000_000


def build_dataset(chains, n_events: int, folder: Path) -> dict:
    """``folder/cNNN_rK/{tracker_hits,particles}.parquet``; {events, distinct, shards}."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.parquet as pq

    sources = []
    for d in chains:
        h = pq.read_table(d / "dataset" / "tracker_hits.parquet")
        p = pq.read_table(d / "dataset" / "particles.parquet")
        sources.append((d.name, h, p))
    distinct = sum(h.num_rows for _, h, _ in sources)
    if not distinct:
        raise SystemExit("no events in the chain outputs")
    folder.mkdir(parents=True, exist_ok=True)
    total, shards, copy = 0, 0, 0
    while total < n_events:
        for name, h, p in sources:
            if total >= n_events:
                break
            take = min(h.num_rows, n_events - total)
            hh = h.slice(0, take)
            ids = hh.column("event_id")
            pp = p.filter(pc.is_in(p.column("event_id"), ids))
            shift = pa.scalar(copy * ID_STEP, ids.type)
            hh = hh.set_column(hh.schema.get_field_index("event_id"), "event_id", pc.add(ids, shift))
            pp = pp.set_column(pp.schema.get_field_index("event_id"), "event_id",
                               pc.add(pp.column("event_id"), pa.scalar(copy * ID_STEP, pp.column("event_id").type)))
            out = folder / f"{name}_copy{copy}"
            out.mkdir(exist_ok=True)
            pq.write_table(hh, out / "tracker_hits.parquet")
            pq.write_table(pp, out / "particles.parquet")
            total += take
            shards += 1
        copy += 1
    return {"events": total, "distinct_events": min(distinct, total), "shards": shards, "copies": copy}


def run_once(data: Path, out: Path, cores: int, via: str, options=()) -> dict:
    if via == "dask":
        cmd = [sys.executable, str(REPO / "scripts" / "process_on_cluster.py"), "--system", "local",
               "--cores", str(cores), "--", str(data), "-o", str(out), "-q", *options]
    else:
        cmd = [sys.executable, "-m", "acts_hough.cli", "process", str(data), "-o", str(out), "-q", "-j", str(cores),
               *options]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=out.parent)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"the run failed (exit {proc.returncode}): {' '.join(cmd)}")
    return {"command": " ".join(cmd), "command_wall_s": wall,
            "command_cpu_s": (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime),
            # the largest process among the command's (the client, a pool or Dask worker)
            "peak_rss_gb": after.ru_maxrss / 1024**2, "stdout": proc.stdout}


def check_outputs(data: Path, out: Path) -> dict:
    """Every input event exactly once in the seeds and the peaks outputs."""
    import pyarrow.parquet as pq

    from acts_hough.dataset.outputs import shard_paths
    from acts_hough.io.shards import discover_shards

    n_in = n_seeds = n_peaks = 0
    problems = []
    for sh in discover_shards([data]):
        ids = pq.read_table(sh.hits, columns=["event_id"]).column("event_id").to_pylist()
        paths = shard_paths(out, sh.name)
        for kind in ("seeds", "peaks"):
            got = pq.read_table(paths[kind], columns=["event_id"]).column("event_id").to_pylist()
            if sorted(got) != sorted(ids) or len(set(got)) != len(got):
                problems.append(f"{sh.name}: {kind} has events {len(got)} ({len(set(got))} distinct), input {len(ids)}")
            if kind == "seeds":
                n_seeds += len(got)
            else:
                n_peaks += len(got)
        n_in += len(ids)
    return {"input_events": n_in, "seeded_events": n_seeds, "peak_events": n_peaks, "problems": problems}


def output_bytes(out: Path) -> dict:
    sizes = {}
    for p in (out / "shards").iterdir():
        kind = p.name.split(".")[-2]  # NAME.seeds.parquet, NAME.perf.npz, NAME.done.json
        sizes[kind] = sizes.get(kind, 0) + p.stat().st_size
    return sizes


def digests(out: Path) -> dict:
    return {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in sorted((out / "shards").iterdir())}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("chains", nargs="+", type=Path, help="chain output folders with dataset/")
    ap.add_argument("--events", type=int, default=1000)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--via", choices=("dask", "pool"), default="dask")
    ap.add_argument("-o", "--output", type=Path, required=True)
    argv, process_options = split_process_options(argv)
    args = ap.parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    data, out = args.output / "data", args.output / "run"
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores")
    ds = build_dataset(args.chains, args.events, data)
    print(f"dataset: {ds['events']} events in {ds['shards']} shards, {ds['distinct_events']} distinct "
          f"({ds['copies']} pass(es) over the chain outputs)", flush=True)
    first = run_once(data, out, args.cores, args.via, process_options)
    s = json.loads((out / "summary.json").read_text())
    check = check_outputs(data, out)
    before = digests(out)
    run_once(data, out, args.cores, args.via, process_options)  # the same command again: resume
    s2 = json.loads((out / "summary.json").read_text())
    unchanged = digests(out) == before
    sizes = output_bytes(out)
    ev = s["totals"]["events"]
    tp, lat = s["throughput"], s["tracking_latency"]
    per_event = {k: v / ev for k, v in sizes.items()}
    cpu_per_event = first["command_cpu_s"] / ev
    result = {
        "machine": cpu_name(), "cores": args.cores, "via": args.via, "dataset": ds,
        "command": first["command"], "wall_s": tp["wall_s"], "command_wall_s": first["command_wall_s"],
        "events": ev, "shards": s["shards"], "failed_events": len(s["failed_events"]), "check": check,
        "resume": {"shards": s2["shards"], "outputs_unchanged": unchanged, "wall_s": s2["throughput"]["wall_s"]},
        "events_per_s": ev / tp["wall_s"], "events_per_s_per_core": lat["process_events_per_s_per_core"],
        "worker_cpu_s_per_event": tp["cpu_s_per_event"], "command_cpu_s_per_event": cpu_per_event,
        "engine_events_per_s_per_core": lat["engine_events_per_s_per_core"],
        "peak_rss_gb": first["peak_rss_gb"], "output_bytes_per_event": per_event,
        "million": {"core_hours_wall": 1e6 / lat["process_events_per_s_per_core"] / 3600,
                    "core_hours_cpu": 1e6 * cpu_per_event / 3600,
                    "output_tb": 1e6 * sum(per_event.values()) / 1e12},
    }
    ok = (not check["problems"] and check["seeded_events"] == check["input_events"] == ev
          and s["shards"]["done"] == s["shards"]["total"] and not s["failed_events"]
          and s2["shards"]["skipped"] == s2["shards"]["total"] and unchanged)
    result["every_event_seeded_once"] = ok
    print(f"run: {first['command']}")
    print(f"  {ev} events, {s['shards']['done']}/{s['shards']['total']} shards done, "
          f"{len(s['failed_events'])} failed events, wall {tp['wall_s']:.0f} s on {tp['workers']} workers")
    print(f"  every event seeded exactly once: {ok} ({check['seeded_events']} of {check['input_events']}; "
          f"{'; '.join(check['problems'][:3]) or 'no problem'})")
    print(f"  resume: {s2['shards']}, outputs unchanged: {unchanged}, {s2['throughput']['wall_s']:.1f} s")
    print(f"  {result['events_per_s']:.3f} events/s = {result['events_per_s_per_core']:.3f} events/s/core; "
          f"CPU {tp['cpu_s_per_event']:.3f} s/event in the workers, {cpu_per_event:.3f} s/event for the command; "
          f"engine alone {lat['engine_events_per_s_per_core']:.3f} events/s/core")
    print(f"  peak memory of one process: {first['peak_rss_gb']:.2f} GB")
    print("  outputs per event: " + ", ".join(f"{k} {v / 1e3:.0f} kB" for k, v in sorted(per_event.items()))
          + f" (total {sum(per_event.values()) / 1e6:.2f} MB)")
    m = result["million"]
    print(f"10^6 events: {m['core_hours_wall']:.0f} core-hours (wall x cores of this run), "
          f"{m['core_hours_cpu']:.0f} core-hours (CPU time), {m['output_tb']:.2f} TB of outputs")
    (args.output / "scale_run.json").write_text(json.dumps(result, indent=2) + "\n")
    print(f"figures: {args.output / 'scale_run.json'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
