"""``acts-hough process`` on the local pool and on Dask, side by side in one job.

    python benchmarks/dask_speed.py DATASET... [--workers 1 2] [--repeat 2] [-o OUT] [-- PROCESS_OPTION...]

For each repetition, and within it for each width N (``--workers``), it runs the same
command twice, back to back: ``acts-hough process DATASET... -j N`` and
``acts-hough process DATASET... --scheduler ADDRESS`` (both with the options after ``--``,
such as ``--preset none`` or ``--set ...``) on a fresh Dask LocalCluster of
N worker processes with one thread each (started before the command, as a batch
system's workers are; Dask's default configuration, its nanny included). Every other
repetition runs in the reverse order, so that a drift of the machine's speed during a
repetition cancels over two. Every run is a new process with a new output folder, so
each pays its own start-up: the pool's workers and the Dask workers start cold alike,
but ``-j 1`` seeds in the command's own process, which has read the model before its
clock starts (the Dask worker reads it after). The command is the Python of this
job with the ``PYTHONPATH`` it was given, so ``PYTHONPATH=/old/tree python
benchmarks/dask_speed.py ...`` measures another version of the package.

Printed: the median wall time of each (the run's own, from its summary.json), events
per second, the CPU seconds per event its workers spent (from the summary, where the
version records it) and that the whole command spent (its process and the workers,
by getrusage of the finished children: the pool's workers, the Dask workers and
their nannies), Dask / pool at each width in speed and in CPU, and N workers / 1
worker on both paths; the figures go to OUT/dask_speed.json. On a shared machine the
ratios, measured back to back, are the figures to read, and the CPU ratios most.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from engine_speed import cpu_name  # noqa: E402


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def process(inputs, out: Path, extra: list[str]) -> dict:
    shutil.rmtree(out, ignore_errors=True)
    out.parent.mkdir(parents=True, exist_ok=True)
    cmd = [sys.executable, "-m", "acts_hough.cli", "process", *(str(Path(i).resolve()) for i in inputs), "-o", str(out.resolve()), "-q", *extra]
    t0 = time.perf_counter()
    # not run from the repository: ``-m`` puts the working folder first on sys.path,
    # before the PYTHONPATH that picks the package's version
    proc = subprocess.run(cmd, capture_output=True, text=True, cwd=out.parent)
    command_s = time.perf_counter() - t0
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"process failed (exit {proc.returncode}): {' '.join(cmd)}")
    s = json.loads((out / "summary.json").read_text())
    tp = s["throughput"]
    return {"wall_s": tp["wall_s"], "command_s": command_s, "events": tp["events_processed_now"],
            "events_seeded": s["totals"]["events"],
            "cpu_s_per_event": tp.get("cpu_s_per_event"), "seeding_s_per_event": tp["seeding_s_per_event"]}


def pool_run(inputs, out: Path, n: int, options=()) -> dict:
    cpu = _children_cpu()
    res = process(inputs, out, ["-j", str(n), *options])
    res["command_cpu_s"] = _children_cpu() - cpu  # the command and its pool's workers
    return res


def dask_run(inputs, out: Path, n: int, options=()) -> dict:
    import distributed

    cpu = _children_cpu()
    with distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster:
        res = process(inputs, out, ["--scheduler", cluster.scheduler_address, *options])
    # the command, and the workers and their nannies once the cluster has ended them
    # (the scheduler, in this process, is left out)
    res["command_cpu_s"] = _children_cpu() - cpu
    return res


def _order(widths, rep: int) -> list[tuple[int, str]]:
    """The runs of one repetition: every width on both paths, reversed on every other
    repetition (pool 1, dask 1, pool 2, dask 2, then dask 2, pool 2, dask 1, pool 1), so
    that a machine whose speed drifts during a repetition favours neither path nor width
    over an even number of them."""
    runs = [(n, path) for n in widths for path in ("pool", "dask")]
    return runs if rep % 2 == 0 else runs[::-1]


def split_process_options(argv) -> tuple[list[str], list[str]]:
    """(this script's arguments, the options after ``--`` for ``acts-hough process``)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        return argv, []
    cut = argv.index("--")
    return argv[:cut], argv[cut + 1:]


def _fmt(x) -> str:
    return "n/a" if x is None else f"{x:.3f}"  # the CPU time: not in the summaries before issue 30


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("inputs", nargs="+", help="Parquet shards or folders of them (ttbar PU200)")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2], help="widths (default 1 2)")
    ap.add_argument("--repeat", type=int, default=2, help="repetitions (default 2)")
    ap.add_argument("-o", "--output", default="out/dask_speed", help="work folder")
    argv, process_options = split_process_options(argv)
    args = ap.parse_args(argv)
    out = Path(args.output)
    import acts_hough

    print(f"machine: {cpu_name()}, {os.cpu_count()} cores; package: {Path(acts_hough.__file__).parent}")
    runs: dict[str, list[dict]] = {}
    for r in range(args.repeat):
        for n, path in _order(args.workers, r):
            name = f"{path} {n}"
            res = pool_run(args.inputs, out / "run", n, process_options) if path == "pool" \
                else dask_run(args.inputs, out / "run", n, process_options)
            runs.setdefault(name, []).append(res)
            print(f"  rep {r + 1} {name:7s}: {res['wall_s']:6.1f} s, {res['events']} events, "
                  f"CPU s/event: workers {_fmt(res['cpu_s_per_event'])}, command "
                  f"{res['command_cpu_s'] / res['events']:.3f}", flush=True)
    shutil.rmtree(out / "run", ignore_errors=True)
    med = {k: statistics.median(x["wall_s"] for x in v) for k, v in runs.items()}
    events = next(iter(runs.values()))[0]["events"]
    print(f"\n{events} events; median of {args.repeat} (wall time of the run, from its summary)")
    print(f"{'run':8s} {'wall s':>8s} {'events/s':>9s} {'worker CPU s/ev':>16s} {'command CPU s/ev':>17s}")
    for k, v in runs.items():
        cpu = [x["cpu_s_per_event"] for x in v if x["cpu_s_per_event"] is not None]
        command = statistics.median(x["command_cpu_s"] for x in v) / events
        print(f"{k:8s} {med[k]:8.1f} {events / med[k]:9.2f} "
              f"{_fmt(statistics.median(cpu) if cpu else None):>16s} {command:17.3f}")
    ratios = {}
    for n in args.workers:
        # per repetition, back to back, then the median of the ratios
        r = statistics.median(p["wall_s"] / d["wall_s"] for p, d in zip(runs[f"pool {n}"], runs[f"dask {n}"], strict=True))
        ratios[f"dask/pool speed at {n}"] = r
    n1 = min(args.workers)
    for n in args.workers:
        if n == n1:
            continue
        for path in ("pool", "dask"):
            ratios[f"{path} {n}/{n1} speed-up"] = statistics.median(
                a["wall_s"] / b["wall_s"] for a, b in zip(runs[f"{path} {n1}"], runs[f"{path} {n}"], strict=True))
    for n in args.workers:  # what the CPU time says, which another user of the machine moves less
        ratios[f"dask/pool CPU per event at {n}"] = statistics.median(
            d["command_cpu_s"] / p["command_cpu_s"] for p, d in zip(runs[f"pool {n}"], runs[f"dask {n}"], strict=True))
    for k, v in ratios.items():
        print(f"{k}: {v:.3f}")
    out.mkdir(parents=True, exist_ok=True)
    (out / "dask_speed.json").write_text(json.dumps(
        {"machine": cpu_name(), "cores": os.cpu_count(), "events": events, "runs": runs,
         "median_wall_s": med, "ratios": ratios}, indent=2) + "\n")
    print(f"figures: {out / 'dask_speed.json'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
