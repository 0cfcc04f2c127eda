"""The peak finder's levers, one at a time, on the events of a chain dataset.

    python benchmarks/peak_levers.py out/ttbar/dataset [-n 10] [--set peaks.threshold=6 ...]
    python benchmarks/peak_levers.py out/ttbar/dataset --levers      # the table of NOTES.md

For each configuration: peaks per event and per reconstructable particle, the
paper's technical efficiency, duplicate and fake rates at peak finding, the
fraction of particles whose peaks give a seed after the cleaning ("seeded"), seeds
per event and the engine's time per event with its stages (one thread, after one
warm-up event), all on the same events in one process. Ratios are to the first
configuration (the baseline) measured in the same run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from acts_hough import HoughSeeder
from acts_hough.cli_options import add_bfield_option, add_detector_option, add_set_option
from acts_hough.hough.metrics import (
    PeakPerformance,
    associate,
    evaluate_peak_selections,
    hit_counts,
)
from acts_hough.hough.seeder import STAGES
from acts_hough.seeder_config import build_config
from acts_hough.training.data import read_events

#: the levers of NOTES.md's table, each one added to the previous ones
LEVERS = {
    "baseline (threshold 5 everywhere, 3x3 maxima, plateaux)": [
        "peaks.slice_thresholds=null", "rz.enabled=false", "ridges.enabled=false"],
    "+ r-z test of each maximum (4 layers on a line)": ["rz.enabled=true"],
    "+ ridge merging": ["ridges.enabled=true"],
    "+ thresholds per slice (the detector's table)": ['peaks.slice_thresholds="detector"'],
}


def lever_config(settings, detector, bfield):
    """The seeder of one configuration: the defaults, the chain's detector and field, ``settings``."""
    return build_config(preset_name="none", named={"detector": detector, "bfield": bfield}, settings=settings)


def measure(events, settings, detector, bfield):
    seeder = HoughSeeder(lever_config(settings, detector, bfield))
    seeder.run(events[0][1])  # numba: compile or load from the cache
    finding, seeded, times, stages, n_seeds, seeded_sel = [], [], [], [], [], []
    for _, points, particles in events:
        t0 = time.perf_counter()
        res = seeder.run(points)
        times.append(time.perf_counter() - t0)
        stages.append(res.timings)
        has_seed = np.zeros(len(res.peaks), bool)
        has_seed[res.seeds.peak] = True
        perf = evaluate_peak_selections(res.peaks, points, particles, seeder.profile,
                                        {"finding": slice(None), "seeded": has_seed})
        # ACTS's seeding efficiency: selected particles (pT > 1 GeV, |eta| < 3, >= 9 hits)
        # with a seed of which more than half the points are theirs
        owner = associate(res.seeds.offsets, res.seeds.rows, points.particle_id)
        n_hits = hit_counts(particles.particle_id, points, seeder.profile)[0]
        sel = (particles.pt > 1.0) & (np.abs(particles.eta) < 3.0) & (n_hits >= 9)
        sel_ids = particles.particle_id[sel]
        seeded_sel.append((np.isin(sel_ids, owner).sum(), len(sel_ids)))
        finding.append(perf["finding"])
        seeded.append(perf["seeded"])
        n_seeds.append(len(res.seeds))
    f = PeakPerformance.concatenate(finding).summary()
    s = PeakPerformance.concatenate(seeded).summary()
    n = len(events)
    return {
        "settings": settings,
        "peaks_per_event": f["peaks_per_event"],
        "peaks_per_particle": f["peaks_per_particle"],
        "finding_efficiency": f["technical_efficiency"],
        "duplicate_rate": f["duplicate_rate"],
        "fake_rate": f["fake_rate"],
        "seeded_efficiency": s["technical_efficiency"],
        "seeded_fake_rate": s["fake_rate"],
        "seeds_per_event": sum(n_seeds) / n,
        "seeding_efficiency_selected": sum(a for a, _ in seeded_sel) / max(sum(b for _, b in seeded_sel), 1),
        "reconstructable_particles": f["reconstructable_particles"],
        "time_per_event_s": float(np.mean(times)),
        "busiest_event_s": float(np.max(times)),
        "stages_s": {k: float(np.mean([t[k] for t in stages])) for k in STAGES},
    }


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset", help="a chain output folder or its dataset/ folder")
    ap.add_argument("-n", "--events", type=int, default=10)
    add_detector_option(ap, help="the chain's detector profile (default odd)", default="odd")
    add_bfield_option(ap, help="the chain's field in T (default 2)")
    add_set_option(ap, help="one configuration to compare with the default one (repeatable)")
    ap.add_argument("--levers", action="store_true", help="the cumulative levers of NOTES.md")
    ap.add_argument("--json", help="write the figures here")
    args = ap.parse_args(argv)
    events = list(read_events(args.dataset, args.events))
    bfield = getattr(args, "bfield", 2.0)
    configs = {"default": []}
    if args.settings:
        configs["with --set"] = list(args.settings)
    if args.levers:
        configs = {}
        acc = []
        for name, extra in LEVERS.items():
            acc = acc + extra
            configs[name] = list(acc)
    rows = {}
    for name, settings in configs.items():
        rows[name] = r = measure(events, settings, args.detector, bfield)
        base = next(iter(rows.values()))
        print(f"{name}:\n  peaks/event {r['peaks_per_event']:9.0f}  peaks/particle {r['peaks_per_particle']:.2f}  "
              f"finding eff {r['finding_efficiency']:.4f}  dup {r['duplicate_rate']:.3f}  fake {r['fake_rate']:.3f}  "
              f"seeded eff {r['seeded_efficiency']:.4f}  seeds/event {r['seeds_per_event']:.0f}  "
              f"seed eff (ACTS selection) {r['seeding_efficiency_selected']:.4f}\n"
              f"  engine {r['time_per_event_s'] * 1e3:.0f} ms/event (x{r['time_per_event_s'] / base['time_per_event_s']:.2f}), "
              f"busiest {r['busiest_event_s'] * 1e3:.0f} ms; "
              + ", ".join(f"{k} {v * 1e3:.0f}" for k, v in r["stages_s"].items()) + " ms")
    print(f"{len(events)} events, {rows[name]['reconstructable_particles']} reconstructable particles")
    if args.json:
        from acts_hough.atomic import write_json

        write_json(args.json, rows)


if __name__ == "__main__":
    main()
