"""Hough vs triplet seeding, side by side on the same events, through the whole ACTS chain.

    python benchmarks/chain_speed.py -n 10                      # ttbar PU200, both seeders, one thread
    python benchmarks/chain_speed.py -n 10 --model default      # with the shipped CNN
    python benchmarks/chain_speed.py -n 3 --sweep 0 50 100 200 300   # time vs pile-up, with a plot
    python benchmarks/chain_speed.py -n 5 --triplet-config default retuned   # one job per triplet setting
    python benchmarks/chain_speed.py -n 10 --jobs-scaling 2     # the Hough-only chain at -j 1 and -j 2

Each point runs ``scripts/full_chain_odd.py --seeding both -j 1`` once per triplet
setting (``--triplet-config``: generation, simulation and digitization shared by both
branches, so both seeders see the same events, and every Hough / triplet ratio comes
from one job) and reads its summary.json and the Sequencer's timing.csv.
``--jobs-scaling N`` also runs the Hough branch alone at -j 1 and -j N on the same
events and prints the ratio of their events per second (the whole chain's wall time). Printed per
event: every Hough stage, the conversion from the ACTS container, the triplet
seeder, parameter estimation and CKF of each branch, the totals, the Hough /
triplet ratios, seeds per event, seeding and tracking efficiency, and the job's
peak memory. The figures go to OUT/chain_speed.json (and chain_speed.png for a sweep).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "benchmarks"))
from engine_speed import cpu_name  # noqa: E402


def run_chain(out: Path, events: int, pileup: int, model: str | None, seed: int, detector: str,
              triplet_config: str = "default", seeding: str = "both", jobs: int = 1) -> dict:
    cmd = [
        sys.executable, str(REPO / "scripts" / "full_chain_odd.py"),
        "--ttbar", "--ttbar-pu", str(pileup), "-n", str(events), "--seeding", seeding,
        "-j", str(jobs), "--seed", str(seed), "--detector", detector, "-o", str(out),
        "--triplet-config", triplet_config, "--no-dataset", "--loglevel", "WARNING", "-q",
    ]
    if model:
        # the classifier sees only the peaks that gave a seed: the same seeds as
        # with every peak, at a fraction of the inference cost
        cmd += ["--model", model, "--classify", "seeded"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout[-3000:] + proc.stderr[-3000:])
        raise SystemExit(f"chain failed for pile-up {pileup} (exit {proc.returncode})")
    # ru_maxrss of children is the largest child so far (kB on Linux)
    peak_mb = max(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, before) / 1024.0
    summary = json.loads((out / "summary.json").read_text())
    if seeding != "both":
        return {"wall_s": summary["wall_time_s"], "events": summary["events"], "peak_memory_mb": peak_mb}
    return figures(summary, peak_mb)


def _branch(entry: dict) -> dict:
    seeding, tracking = entry["seeding"], entry["tracking"]
    return {
        "seeding_s": seeding["time_per_event_s"],
        "params_s": seeding.get("param_estimation_time_per_event_s", float("nan")),
        "ckf_s": tracking["time_per_event_s"],
        "seeds_per_event": seeding["seeds_per_event"],
        "seeding_efficiency": seeding["efficiency"],
        "tracking_efficiency": tracking["efficiency"],
    }


def figures(summary: dict, peak_mb: float) -> dict:
    h = summary["seeders"]["hough"]
    t = summary["seeders"]["triplet"]
    engine = h.get("engine", {})
    stages = dict(engine.get("stage_s_per_event", {}))
    stages["conversion"] = engine.get("conversion_s_per_event", float("nan"))
    rows = {"hough": _branch(h), "triplet": _branch(t)}
    rows["hough"]["stages_s"] = stages
    for r in rows.values():
        r["chain_s"] = r["seeding_s"] + r["params_s"] + r["ckf_s"]
    return {
        "events": summary["events"], "sample": summary["sample"], "detector": summary["detector"],
        "space_points_per_event": engine.get("space_points_per_event", float("nan")),
        "peak_memory_mb": peak_mb, "seeders": rows, "triplet_config": t.get("config", "default"),
        "ratios": {
            "seeding": rows["hough"]["seeding_s"] / rows["triplet"]["seeding_s"],
            "chain": rows["hough"]["chain_s"] / rows["triplet"]["chain_s"],
            "classifier_s": stages.get("classifier", float("nan")),
        },
    }


def print_figures(f: dict) -> None:
    h, t = f["seeders"]["hough"], f["seeders"]["triplet"]
    print(f"{f['sample']} on {f['detector']}, {f['events']} events, one thread, triplet settings "
          f"'{f['triplet_config']}', "
          f"{f['space_points_per_event']:.0f} space points per event; peak memory {f['peak_memory_mb']:.0f} MB")
    print("Hough stages per event:")
    for k, v in h["stages_s"].items():
        print(f"  {k:<12s} {v * 1e3:9.1f} ms")
    print(f"{'per event':<26s} {'hough':>10s} {'triplet':>10s} {'hough/triplet':>14s}")
    for key, label in (("seeding_s", "seeding [s]"), ("params_s", "parameter estimation [s]"),
                       ("ckf_s", "CKF [s]"), ("chain_s", "seeding+params+CKF [s]"),
                       ("seeds_per_event", "seeds"), ("seeding_efficiency", "seeding efficiency"),
                       ("tracking_efficiency", "tracking efficiency")):
        a, b = h[key], t[key]
        print(f"{label:<26s} {a:10.4g} {b:10.4g} {a / b if b else float('nan'):14.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("-n", "--events", type=int, default=10)
    ap.add_argument("--pileup", type=int, default=200)
    ap.add_argument("--sweep", type=int, nargs="+", help="pile-up values to sweep")
    ap.add_argument("--model", help="CNN model for the Hough seeder (a path, or 'default')")
    ap.add_argument("--seed", type=int, default=42)
    ap.add_argument("--detector", default="odd")
    ap.add_argument("--triplet-config", nargs="+", default=["default"],
                    help="triplet seed-finder settings, one job each (default, physmon, retuned)")
    ap.add_argument("--jobs-scaling", type=int, metavar="N",
                    help="also run the Hough branch alone at -j 1 and -j N and compare")
    ap.add_argument("-o", "--output", default="out/chain_speed")
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    print(f"machine: {cpu_name()}, {os.cpu_count()} cores")
    points = {}
    results = {}
    for config in args.triplet_config:
        for pu in args.sweep or [args.pileup]:
            f = run_chain(out / f"pu{pu}_{config}", args.events, pu, args.model, args.seed, args.detector,
                          triplet_config=config)
            results[f"pu{pu}_{config}"] = f
            if config == args.triplet_config[0]:
                points[pu] = f
            print_figures(f)
            print()
    if args.jobs_scaling:
        # one event first, so that no job of the comparison compiles the engine's kernels
        run_chain(out / "warm_up", 1, args.pileup, args.model, args.seed, args.detector, seeding="hough")
        wall = {j: run_chain(out / f"hough_j{j}", args.events, args.pileup, args.model, args.seed, args.detector,
                             seeding="hough", jobs=j) for j in (1, args.jobs_scaling)}
        ratio = wall[1]["wall_s"] / wall[args.jobs_scaling]["wall_s"]
        results["jobs_scaling"] = {"jobs": args.jobs_scaling, "runs": wall, "throughput_ratio": ratio}
        print(f"Hough-only chain, {args.events} events: -j 1 {wall[1]['wall_s']:.1f} s, -j {args.jobs_scaling} "
              f"{wall[args.jobs_scaling]['wall_s']:.1f} s: {ratio:.2f}x the events per second")
    tmp = out / ".chain_speed.json.tmp"
    tmp.write_text(json.dumps(results, indent=2))
    os.replace(tmp, out / "chain_speed.json")
    if args.sweep and len(points) > 1:
        exponents = scaling_exponents(points)
        print("seeding time ~ (space points)^k, fitted over the sweep: "
              + ", ".join(f"{name} k = {k:.2f}" for name, k in exponents.items()))
        results["scaling_exponents"] = exponents
        tmp.write_text(json.dumps(results, indent=2))
        os.replace(tmp, out / "chain_speed.json")
        plot_sweep({pu: f for pu, f in points.items() if pu != "scaling_exponents"}, out / "chain_speed.png")
        print(f"wrote {out / 'chain_speed.png'}")


def scaling_exponents(points: dict, min_pileup: int = 100) -> dict:
    """k of seeding time = c N^k per seeder, N the space points per event (log-log fit),
    over the whole sweep and over pile-up >= ``min_pileup`` (where the Hough seeder's
    fixed cost, a pass over every bin, no longer dominates)."""
    import numpy as np

    out = {}
    for label, pus in (("all", sorted(points)), (f"pu>={min_pileup}", [p for p in sorted(points) if p >= min_pileup])):
        n = np.array([points[p]["space_points_per_event"] for p in pus], float)
        for name in ("hough", "triplet"):
            t = np.array([points[p]["seeders"][name]["seeding_s"] for p in pus], float)
            ok = (n > 0) & (t > 0)
            out[f"{name} ({label})"] = (float(np.polyfit(np.log(n[ok]), np.log(t[ok]), 1)[0])
                                        if ok.sum() >= 2 else float("nan"))
    return out


def plot_sweep(points: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pus = sorted(points)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for name, colour in (("hough", "tab:red"), ("triplet", "tab:blue")):
        ax[0].plot(pus, [points[p]["seeders"][name]["seeding_s"] for p in pus], "o-", color=colour, label=name)
        ax[1].plot(pus, [points[p]["seeders"][name]["chain_s"] for p in pus], "o-", color=colour, label=name)
    ax[0].set_ylabel("seeding time per event [s]")
    ax[1].set_ylabel("seeding + parameters + CKF per event [s]")
    for a in ax:
        a.set_xlabel(r"pile-up $\langle\mu\rangle$")
        a.grid(alpha=0.3)
        a.legend()
    fig.suptitle("ttbar + pile-up, one thread: time per event vs pile-up")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
