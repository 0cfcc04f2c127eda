"""The accumulator + maxima on a GPU (torch) against the numba CPU path, same slices.

    python benchmarks/gpu_speed.py --dataset OUT/dataset/tracker_hits.parquet [--detector odd]
    python benchmarks/gpu_speed.py            # a toy pile-up event

Prints per-event times of both paths for all 13 slices (the device named), their
ratio, and whether the outputs agree bin for bin. Without a GPU the torch path runs
on the CPU, which checks the code but says nothing of GPU speed.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.hough.fill import fill_and_find_maxima
from acts_hough.hough.slicing import slice_rows
from acts_hough.hough.torchfill import TorchAccumulator, default_device


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dataset")
    ap.add_argument("--event", type=int, default=0)
    ap.add_argument("--detector", default="odd")
    ap.add_argument("--device", default=None)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)
    from acts_hough.extras import require

    torch = require("torch", "benchmarks/gpu_speed.py")

    if args.dataset:
        from engine_speed import load_chain_events

        points = load_chain_events(args.dataset, args.event, 1)[0]
    else:
        from acts_hough.detectors.toy import make_event, pileup_like

        rng = np.random.default_rng(7)
        points = make_event(pileup_like(5500, rng), rng, n_noise=20000).points
    seeder = HoughSeeder(HoughConfig(detector=args.detector))
    cfg = seeder.config
    layer = seeder.profile.layer_index(points.volume_id, points.layer_id)
    used = np.flatnonzero(seeder.layer_used[layer])
    slices = slice_rows(used, points.r, points.z, cfg.slices)
    device = args.device or default_device()
    gpu = TorchAccumulator(cfg.accumulator, device=device)
    thr, w = cfg.peaks.threshold, cfg.peaks.neighbourhood

    def cpu_pass():
        return [fill_and_find_maxima(points.phi[s], points.r[s], layer[s], seeder.qpt_edges,
                                     cfg.accumulator, thr, w) for s in slices]

    def gpu_pass():
        out = [gpu.run(points.phi[s], points.r[s], layer[s], seeder.qpt_edges, thr, w) for s in slices]
        if device.startswith("cuda"):
            torch.cuda.synchronize()
        return out

    results = {}
    for name, f in (("cpu (numba)", cpu_pass), (f"torch on {device}", gpu_pass)):
        f()
        times = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            results[name] = f()
            times.append(time.perf_counter() - t0)
        results[name + " time"] = min(times)
    a, b = results["cpu (numba)"], results[f"torch on {device}"]
    same = all(np.array_equal(x[0], y[0]) and np.array_equal(x[1], y[1]) and np.array_equal(x[3], y[3])
               for x, y in zip(a, b, strict=True))
    card = torch.cuda.get_device_name() if device.startswith("cuda") else "CPU"
    t_cpu, t_dev = results["cpu (numba)" + " time"], results[f"torch on {device}" + " time"]
    print(f"{len(used)} Hough points, {sum(len(s) for s in slices)} slice entries")
    print(f"cpu (numba, one thread): {t_cpu * 1e3:.1f} ms/event")
    print(f"torch on {device} ({card}): {t_dev * 1e3:.1f} ms/event  (torch / cpu = {t_dev / t_cpu:.2f})")
    print(f"outputs identical: {same}")


if __name__ == "__main__":
    main()
