"""The ``acts-hough`` command: demo, chain, process, show, report."""

from __future__ import annotations

import argparse
import json
import sys
import time

from acts_hough.argtypes import non_negative_int, pool_size, positive_float, positive_int


def _demo_event(args, rng):
    import numpy as np

    from acts_hough.detectors.toy import make_event, particle_gun, pileup_like

    particles = particle_gun(args.gun_particles, rng, z0_sigma=55.5)
    if args.pileup:
        pu = pileup_like(args.pileup, rng)
        pu.particle_id += np.uint64(len(particles))
        particles = type(particles)(*(np.concatenate([getattr(particles, f), getattr(pu, f)])
                                      for f in particles.__dataclass_fields__))
    return make_event(particles, rng, bfield_tesla=args.bfield)


def _demo(args) -> int:
    import numpy as np
    from tqdm import tqdm

    from acts_hough.hough.config import HoughConfig
    from acts_hough.hough.metrics import PeakPerformance, evaluate_peaks
    from acts_hough.hough.seeder import HoughSeeder

    rng = np.random.default_rng(args.seed)
    config = HoughConfig(n_threads=args.threads).with_field(args.bfield)
    seeder = HoughSeeder(config)
    # the numba kernels compile on their first call (or load from the cache): one
    # warm-up event of its own random stream keeps that out of the event times
    t0 = time.perf_counter()
    seeder.run(_demo_event(args, np.random.default_rng([args.seed, 1])).points)
    compile_s = time.perf_counter() - t0
    perfs, times = [], []
    for _ in tqdm(range(args.events), desc="toy events", unit="event", disable=args.quiet):
        event = _demo_event(args, rng)
        t0 = time.perf_counter()
        result = seeder.run(event.points)
        times.append(time.perf_counter() - t0)
        perfs.append(evaluate_peaks(result.peaks, event.points, event.particles, seeder.profile)["finding"])
    summary = PeakPerformance.concatenate(perfs).summary(config.slices.n_slices)
    summary["time_per_event_s"] = float(np.median(times))
    summary["first_call_s"] = compile_s
    print(json.dumps({k: v for k, v in summary.items() if "by_slice" not in k}, indent=2))
    return 0


def _add_demo(sub):
    demo = sub.add_parser(
        "demo", help="seed toy events (exact helices in the ODD layers) and print the peak metrics",
        description="Exact helices through the ODD layers, no ACTS: the engine's peak metrics "
                    "and its median time per event (the numba compilation, first_call_s, apart).")
    demo.add_argument("-n", "--events", type=positive_int, default=20, help="toy events (default 20)")
    demo.add_argument("--gun-particles", type=positive_int, default=1,
                      help="muons per event, pT 1-100 GeV, |eta| < 3 (default 1)")
    demo.add_argument("--pileup", type=non_negative_int, default=0,
                      help="soft pile-up-like particles added per event (default 0)")
    demo.add_argument("--bfield", type=positive_float, default=2.0, help="solenoid field in T (default 2)")
    demo.add_argument("--threads", type=pool_size, default=1,
                      help="threads per event, slices in parallel (default 1)")
    demo.add_argument("--seed", type=non_negative_int, default=1, help="random seed (default 1)")
    demo.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    demo.set_defaults(func=_demo)


def _chain(argv) -> int:
    from acts_hough.acts import fullchain

    return fullchain.main(argv, prog="acts-hough chain")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="acts-hough", description="Hough-transform track seeding for ACTS")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    _add_demo(sub)
    # listed here for --help; main() hands its arguments to the chain's own parser
    sub.add_parser("chain", help="the full ACTS chain on the ODD (generation to CKF, Hough and "
                                 "triplet seeding): the options of scripts/full_chain_odd.py")
    from acts_hough.dataset import process as _process

    proc = sub.add_parser("process", help="seed ColliderML-style Parquet datasets: seeds, peaks and metrics")
    _process.add_arguments(proc)
    proc.set_defaults(func=_process.main)
    from acts_hough.show import cli as _show

    show = sub.add_parser("show", help="pictures of one event: the Hough plane of a slice with its "
                                       "peaks and the truth, r-z views of peaks, the CNN's windows")
    _show.add_arguments(show)
    show.set_defaults(func=_show.main)
    from acts_hough.report import cli as _report

    rep = sub.add_parser("report", help="the paper's performance figures and tables from chain output folders")
    _report.add_arguments(rep)
    rep.set_defaults(func=_report.main)
    return ap


def main(argv=None) -> int:
    from acts_hough.extras import MissingExtra
    from acts_hough.signals import exit_code, take_stop_signals

    argv = sys.argv[1:] if argv is None else list(argv)
    command = argv[0] if argv else ""
    take_stop_signals()
    try:
        if command == "chain":
            return _chain(argv[1:])
        args = build_parser().parse_args(argv)
        return args.func(args)
    except MissingExtra as exc:
        print(f"acts-hough {command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # one line, not a traceback (process writes its summary first)
        print(f"acts-hough {command}: interrupted ({stop.args[0] if stop.args else 'SIGINT'})", file=sys.stderr)
        return exit_code(stop)


if __name__ == "__main__":
    sys.exit(main())
