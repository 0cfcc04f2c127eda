"""The ACTS adapter's conversion of an ``acts.SpacePointContainer`` into columns: the
bisection over the layer runs against the per-point loop, on a real container.

    python benchmarks/conversion_speed.py                         # 55k points in 48 layer runs
    python benchmarks/conversion_speed.py --points 60000 --runs 68 --repeat 9

The container is built with the real pyacts bindings: points carrying index source
links, in runs of one (volume, layer) of random sizes (a Dirichlet split, seeded), with
measurement indices counting up, as ``SpacePointMaker`` writes them for a sorted
geometry selection. Printed, both methods in one process: the time of each (the
bisection's minimum over --repeat runs, the loop's single run), the source-link reads
each makes, their ratio, and whether the columns agree. JSON with --json.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from acts_hough.atomic import write_json

sys.path.insert(0, str(Path(__file__).resolve().parent))
from engine_speed import cpu_name  # noqa: E402


def random_runs(n_points: int, n_runs: int, seed: int) -> list:
    """((volume, layer), size) of ``n_runs`` runs of random sizes (a seeded Dirichlet split)."""
    rng = np.random.default_rng(seed)
    sizes = rng.multinomial(n_points, rng.dirichlet(np.full(n_runs, 0.7)))
    return [((8 + k // 10, 2 * (k % 10 + 1)), int(size)) for k, size in enumerate(sizes)]


def timed(method: str, container) -> tuple[tuple, int, float]:
    """(columns, source-link reads, seconds) of one conversion by ``method``."""
    from acts_hough.acts.convert import SpacePointConverter

    converter = SpacePointConverter(method)
    t0 = time.perf_counter()
    out = converter.convert(container)
    return out, converter.reads, time.perf_counter() - t0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=55000)
    ap.add_argument("--runs", type=int, default=48, help="layer runs (a ttbar event on the ODD has ~50)")
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    if not 1 <= args.runs <= args.points:
        ap.error("need 1 <= --runs <= --points")
    from acts_hough.acts.convert import SpacePointConverter, layer_run_container

    container = layer_run_container(random_runs(args.points, args.runs, args.seed))
    loop, loop_reads, loop_s = timed("loop", container)
    fast, fast_reads, _ = timed("bisect", container)
    agree = all(np.array_equal(a, b) for a, b in zip(fast, loop, strict=True))
    times = []
    for _ in range(args.repeat):
        converter = SpacePointConverter()
        t0 = time.perf_counter()
        converter.convert(container)
        times.append(time.perf_counter() - t0)
    fast_s = min(times)
    print(f"machine: {cpu_name()}")
    print(f"{args.points} space points in {args.runs} layer runs (seed {args.seed})")
    print(f"  bisection {1e3 * fast_s:8.2f} ms  {fast_reads:6d} reads ({fast_reads / args.runs:.1f} a run)")
    print(f"  loop      {1e3 * loop_s:8.2f} ms  {loop_reads:6d} reads")
    print(f"  loop / bisection: {loop_s / fast_s:.0f}x; columns agree: {agree}")
    if args.json:
        write_json(args.json, {"points": args.points, "runs": args.runs, "bisect_s": fast_s,
                               "bisect_reads": fast_reads, "loop_s": loop_s, "loop_reads": loop_reads, "agree": agree})
    return 0 if agree else 1


if __name__ == "__main__":
    raise SystemExit(main())
