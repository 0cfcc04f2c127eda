"""The ``acts-hough`` command."""

from __future__ import annotations

import argparse
import json
import sys
import time


def _demo(args) -> int:
    import numpy as np
    from tqdm import tqdm

    from .metrics import PeakPerformance, evaluate_peaks
    from .pipeline import HoughConfig, HoughSeeder
    from .toy import make_event, particle_gun, pileup_like

    rng = np.random.default_rng(args.seed)
    config = HoughConfig(n_threads=args.threads).with_field(args.bfield)
    seeder = HoughSeeder(config)
    perfs, times = [], []
    for _ in tqdm(range(args.events), desc="toy events", unit="event", disable=args.quiet):
        gun = particle_gun(args.gun_particles, rng, z0_sigma=55.5)
        particles = gun
        if args.pileup:
            pu = pileup_like(args.pileup, rng)
            pu.particle_id += np.uint64(len(gun))
            particles = type(gun)(*(np.concatenate([getattr(gun, f), getattr(pu, f)])
                                    for f in gun.__dataclass_fields__))
        event = make_event(particles, rng, bfield_tesla=args.bfield)
        t0 = time.perf_counter()
        result = seeder.run(event.points)
        times.append(time.perf_counter() - t0)
        perfs.append(evaluate_peaks(result, event.points, event.particles, seeder.profile)["finding"])
    summary = PeakPerformance.concatenate(perfs).summary(config.slices.n_slices)
    summary["time_per_event_s"] = float(np.median(times)) if times else float("nan")
    print(json.dumps({k: v for k, v in summary.items() if "by_slice" not in k}, indent=2))
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="acts-hough", description="Hough-transform track seeding for ACTS")
    sub = ap.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="seed toy events (exact helices in the ODD layers) and print the peak metrics")
    demo.add_argument("-n", "--events", type=int, default=20)
    demo.add_argument("--gun-particles", type=int, default=1, help="muons per event, pT 1-100 GeV, |eta| < 3")
    demo.add_argument("--pileup", type=int, default=0, help="soft pile-up-like particles added per event")
    demo.add_argument("--bfield", type=float, default=2.0, help="solenoid field in T")
    demo.add_argument("--threads", type=int, default=1)
    demo.add_argument("--seed", type=int, default=1)
    demo.add_argument("-q", "--quiet", action="store_true")
    demo.set_defaults(func=_demo)
    from .dataset import process as _process

    proc = sub.add_parser("process", help="seed ColliderML-style Parquet datasets: seeds, peaks and metrics")
    _process.add_arguments(proc)
    proc.set_defaults(func=_process.main)
    from .report import cli as _report

    rep = sub.add_parser("report", help="the paper's performance figures and tables from chain output folders")
    _report.add_arguments(rep)
    rep.set_defaults(func=_report.main)
    args = ap.parse_args(argv)
    if getattr(args, "events", 1) < 0:
        ap.error("--events must be >= 0")
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
