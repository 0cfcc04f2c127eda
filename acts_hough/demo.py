"""``acts-hough demo``: the engine on toy events (exact helices through the ODD layers), no ACTS."""

from __future__ import annotations

import json
import time

from acts_hough.argtypes import non_negative_int, positive_int
from acts_hough.cli_options import add_bfield_option, add_threads_option


def add_arguments(demo) -> None:
    """``acts-hough demo``: toy events, no ACTS."""
    demo.description = ("Exact helices through the ODD layers, no ACTS: the engine's peak metrics "
                        "and its median time per event (the numba compilation, first_call_s, apart).")
    demo.add_argument("-n", "--events", type=positive_int, default=20, help="toy events (default 20)")
    demo.add_argument("--gun-particles", type=positive_int, default=1,
                      help="muons per event, pT 1-100 GeV, |eta| < 3 (default 1)")
    demo.add_argument("--pileup", type=non_negative_int, default=0,
                      help="soft pile-up-like particles added per event (default 0)")
    add_bfield_option(demo, help="solenoid field in T (default 2)", default=2.0)
    add_threads_option(demo, default=1)
    demo.add_argument("--seed", type=non_negative_int, default=1, help="random seed (default 1)")
    demo.add_argument("-q", "--quiet", action="store_true", help="no progress bar")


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


def main(args) -> int:
    import numpy as np
    from tqdm import tqdm

    from acts_hough.hough.metrics import PeakPerformance, evaluate_peaks
    from acts_hough.hough.seeder import HoughSeeder
    from acts_hough.seeder_config import build_config

    rng = np.random.default_rng(args.seed)
    config = build_config(named={"threads": args.threads, "bfield": args.bfield})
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
