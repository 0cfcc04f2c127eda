"""Is the engine's output unchanged? Dump every array of its result on chain events,
then compare two dumps bit for bit (for work on the engine that must not change it).

    python benchmarks/engine_identity.py dump before.npz --dataset OUT/dataset/tracker_hits.parquet [...]
    (change the engine, or check out another commit)
    python benchmarks/engine_identity.py dump after.npz --dataset OUT/dataset/tracker_hits.parquet [...]
    python benchmarks/engine_identity.py compare before.npz after.npz

A dump holds, per event of each dataset, the peaks (slice, bins, heights, plateau
sizes, points, scores, kept), the seeds passed on and the candidate seeds (points,
peak, fallback flags) and the windows (images, peaks, features), with the default
configuration (``--threads N`` to run the slices on N threads). ``compare`` lists
every array that differs and exits 1 if any does.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from engine_speed import load_chain_events  # noqa: E402

PEAK_FIELDS = ("slice", "qpt_bin", "phi_bin", "n_layers", "plateau_size", "offsets", "rows", "score", "kept")
SEED_FIELDS = ("offsets", "rows", "peak", "fallback")


def result_arrays(result) -> dict:
    """Every array of an EventResult, by name."""
    out = {f"peaks.{k}": getattr(result.peaks, k) for k in PEAK_FIELDS}
    for name, seeds in (("seeds", result.seeds), ("candidates", result.candidate_seeds)):
        out.update({f"{name}.{k}": np.asarray(getattr(seeds, k)) for k in SEED_FIELDS})
    if result.windows is not None:
        out.update({"windows.images": result.windows.images, "windows.peak": result.windows.peak,
                    "windows.features": result.windows.features})
    return out


def dump(path: str, datasets, threads: int) -> None:
    from acts_hough import HoughConfig, HoughSeeder

    seeder = HoughSeeder(HoughConfig(n_threads=threads))
    arrays = {}
    for d, dataset in enumerate(datasets):
        for e, points in enumerate(load_chain_events(dataset, 0, None)):
            for name, a in result_arrays(seeder.run(points)).items():
                arrays[f"{d}/{e}/{name}"] = a
    np.savez_compressed(path, **arrays)
    print(f"{path}: {len(arrays)} arrays of {len(datasets)} dataset(s)")


def compare(a_path: str, b_path: str) -> int:
    a, b = np.load(a_path), np.load(b_path)
    differ = sorted(k for k in set(a.files) | set(b.files)
                    if k not in a.files or k not in b.files or a[k].shape != b[k].shape
                    or not np.array_equal(a[k], b[k]))
    for k in differ:
        print(f"differs: {k}")
    print(f"{len(a.files)} arrays: {'bit-identical' if not differ else f'{len(differ)} differ'}")
    return 1 if differ else 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="command", required=True)
    d = sub.add_parser("dump", help="run the engine on every event and save its arrays")
    d.add_argument("output", help=".npz to write")
    d.add_argument("--dataset", action="append", required=True, help="a chain's tracker_hits.parquet (repeatable)")
    d.add_argument("--threads", type=int, default=1)
    c = sub.add_parser("compare", help="compare two dumps bit for bit")
    c.add_argument("a")
    c.add_argument("b")
    args = ap.parse_args(argv)
    if args.command == "dump":
        dump(args.output, args.dataset, args.threads)
        return 0
    return compare(args.a, args.b)


if __name__ == "__main__":
    sys.exit(main())
