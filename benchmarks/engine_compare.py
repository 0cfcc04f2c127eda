"""Two versions of the engine on the same chain events: the before / after table.

    git worktree add ../before <commit>          # the version to compare with
    python benchmarks/engine_compare.py ../before . --dataset OUT_A/dataset/tracker_hits.parquet \
        --dataset OUT_B/dataset/tracker_hits.parquet --events 5 --rounds 2

Two versions cannot run in one process, so each run of ``engine_speed.py`` is its own
process, with that version's source tree first on ``PYTHONPATH``. The versions
alternate (before, after, before, ...) over ``--rounds`` rounds for every dataset. A
shared machine's speed drifts between rounds, so an event's figure is its minimum over
the rounds. The table gives, per dataset, each stage's mean for both versions, the totals
(mean and busiest event), and the speed-up: the mean over the events of the before /
after ratios, with its standard error. It names the machine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from engine_speed import cpu_name  # noqa: E402


def run_version(tree: Path, dataset: str, events: int, repeat: int, out: Path) -> dict:
    """engine_speed.py of source tree ``tree`` on ``dataset``, in a process of its own."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tree), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep)}
    cmd = [sys.executable, str(tree / "benchmarks" / "engine_speed.py"), "--dataset", dataset,
           "--events", str(events), "--repeat", str(repeat), "--json", str(out)]
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"engine_speed.py of {tree} failed on {dataset}:\n{done.stderr[-2000:]}")
    return json.loads(out.read_text())["one_thread"]


def per_event_minimum(runs: list[dict]) -> dict:
    """Each event's minimum over the rounds: total, stages, point-column updates."""
    n = len(runs[0]["events"])
    stages = list(runs[0]["events"][0]["stages_s"])
    total = np.array([[r["events"][e]["total_s"] for e in range(n)] for r in runs]).min(axis=0)
    by_stage = {s: np.array([[r["events"][e]["stages_s"][s] for e in range(n)] for r in runs]).min(axis=0)
                for s in stages}
    updates = np.array([runs[0]["events"][e]["updates"] for e in range(n)], np.float64)
    return {"total": total, "stages": by_stage, "updates": updates}


def table(name: str, before: dict, after: dict) -> tuple[str, np.ndarray]:
    """The rows of one dataset, and its events' before / after ratios."""
    ratio = before["total"] / after["total"]
    err = ratio.std(ddof=1) / math.sqrt(len(ratio)) if len(ratio) > 1 else float("nan")
    lines = [f"{name}: {len(ratio)} events", f"  {'ms per event':<26s} {'before':>9s} {'after':>9s}"]
    for s in before["stages"]:
        lines.append(f"  {s:<26s} {1e3 * before['stages'][s].mean():9.1f} {1e3 * after['stages'][s].mean():9.1f}")
    lines.append(f"  {'total (mean)':<26s} {1e3 * before['total'].mean():9.1f} {1e3 * after['total'].mean():9.1f}")
    lines.append(f"  {'total (busiest)':<26s} {1e3 * before['total'].max():9.1f} {1e3 * after['total'].max():9.1f}")
    ns = [1e9 * v["stages"]["fill"].sum() / v["updates"].sum() for v in (before, after)]
    lines.append(f"  {'fill, ns per update':<26s} {ns[0]:9.2f} {ns[1]:9.2f}")
    lines.append(f"  speed-up per event: {ratio.mean():.3f} +- {err:.3f}")
    return "\n".join(lines), ratio


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", type=Path, help="source tree of the version to compare with (a git worktree)")
    ap.add_argument("after", type=Path, help="source tree of the version under test")
    ap.add_argument("--dataset", action="append", required=True, help="a chain's tracker_hits.parquet (repeatable)")
    ap.add_argument("--events", type=int, default=5, help="events of each dataset (>= 5 wanted)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per event within a process (their median)")
    ap.add_argument("--rounds", type=int, default=2, help="alternating rounds (each event's minimum)")
    ap.add_argument("--json", type=Path, help="write the figures to this file")
    args = ap.parse_args(argv)
    for tree in (args.before, args.after):
        if not (tree / "benchmarks" / "engine_speed.py").is_file() or not (tree / "acts_hough").is_dir():
            raise SystemExit(f"{tree} is not an acts-hough source tree (no acts_hough/ and benchmarks/engine_speed.py)")
    for d in args.dataset:
        if not Path(d).is_file():
            raise SystemExit(f"dataset {d} does not exist")
    if args.rounds < 1 or args.events < 1:
        raise SystemExit("--rounds and --events must be >= 1")
    print(f"machine: {cpu_name()}; before {args.before}, after {args.after}; {args.rounds} alternating rounds")
    ratios = []
    figures = {}
    with tempfile.TemporaryDirectory() as tmp:
        for d in args.dataset:
            runs = {"before": [], "after": []}
            for k in range(args.rounds):
                for which, tree in (("before", args.before), ("after", args.after)):
                    out = Path(tmp) / f"{which}_{k}.json"
                    runs[which].append(run_version(tree.resolve(), d, args.events, args.repeat, out))
            before, after = per_event_minimum(runs["before"]), per_event_minimum(runs["after"])
            text, ratio = table(d, before, after)
            print(text)
            ratios.extend(ratio.tolist())
            figures[d] = {"speed_up": ratio.tolist(),
                          "before_ms": (1e3 * before["total"]).tolist(), "after_ms": (1e3 * after["total"]).tolist()}
    r = np.array(ratios)
    err = r.std(ddof=1) / math.sqrt(len(r)) if len(r) > 1 else float("nan")
    print(f"all {len(r)} events: speed-up {r.mean():.3f} +- {err:.3f}")
    if args.json:
        from acts_hough.atomic import write_json

        write_json(args.json, {"machine": cpu_name(), "datasets": figures, "speed_up_mean": float(r.mean()),
                               "speed_up_error": float(err)})


if __name__ == "__main__":
    main()
