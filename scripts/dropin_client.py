#!/usr/bin/env python3
"""The drop-in as a new user writes it (issue 26): ACTS's own ``addSeeding`` and
``addCKFTracks`` on ACTS's Generic detector, with the Hough seeder as ``customSeeder``
and no seeder config at all, beside ACTS's GridTriplet with its defaults, on the same
events. The seeder learns the detector from the tracking geometry and takes the field
it is given; the figures are ACTS's own performance writer's, written to ``--output``.

    python scripts/dropin_client.py -n 3 --seed 2603 -o out/dropin
"""

from __future__ import annotations

import argparse
import functools
import sys
import time
from pathlib import Path

import acts
import acts.examples
from acts.examples.reconstruction import CkfConfig, SeedingAlgorithm, addCKFTracks, addSeeding

from acts_hough.acts import addHoughSeeding, digitization, simulation
from acts_hough.acts.detector import getDetector, hough_volumes
from acts_hough.acts.digitization import write_geometry_selection
from acts_hough.acts.outputs import writer_figures
from acts_hough.acts.performance import addPerformanceWriter
from acts_hough.acts.record import HoughRunRecord
from acts_hough.atomic import json_safe, write_json


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("-n", "--events", type=int, default=3)
    p.add_argument("--seed", type=int, default=2603)
    p.add_argument("--pileup", type=float, default=200.0, help="ttbar pile-up (default 200)")
    p.add_argument("--detector", default="generic", help="a detector of the chains (default generic)")
    p.add_argument("--force-model", action="store_true",
                   help="run the shipped network although it was trained on another detector")
    p.add_argument("-o", "--output", type=Path, default=Path("dropin_output"))
    return p.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    args.output.mkdir(parents=True, exist_ok=True)
    setup = getDetector(args.detector)
    tg, field = setup.trackingGeometry, setup.field
    s = acts.examples.Sequencer(events=args.events, numThreads=1, outputDir=str(args.output),
                                logLevel=acts.logging.WARNING)
    rnd = acts.examples.RandomNumbers(seed=args.seed)
    gen = simulation.GenerationConfig(ttbar=True, pileup=args.pileup, seed=args.seed)
    simulation.addGeneration(s, rnd, args.output / "generated", args.events, gen)
    simulation.addSimulation(s, setup, rnd)
    digitization.addDigitization(s, setup, rnd, args.output)

    for prefix in ("hough_", "triplet_"):  # each branch reads the digitization's measurements
        s.addWhiteboardAlias(f"{prefix}measurement_subset", "measurement_subset")
    record = HoughRunRecord()
    hough_sel = write_geometry_selection(args.output / "hough-selection.json", hough_volumes(setup)[0])
    triplet_sel = write_geometry_selection(args.output / "triplet-selection.json", setup.tripletSelection)
    # the drop-in: no customSeederConfig; the field is the one thing addSeeding does not pass on
    addSeeding(s, tg, field, geoSelectionConfigFile=hough_sel, prefix="hough_",
               seedingAlgorithm=SeedingAlgorithm.PythonCallable,
               customSeeder=functools.partial(addHoughSeeding, field=field, record=record,
                                              forceModel=args.force_model))
    addSeeding(s, tg, field, geoSelectionConfigFile=triplet_sel, prefix="triplet_",
               seedingAlgorithm=SeedingAlgorithm.GridTriplet)
    writers = {}
    ckf = CkfConfig(seedDeduplication=True, stayOnSeed=True)
    for prefix in ("hough_", "triplet_"):
        addCKFTracks(s, tg, field, ckfConfig=ckf, writePerformance=False, prefix=prefix)
        # ACTS's own truth matching of the CKF's tracks, made by addCKFTracks
        matching = (f"{prefix}ckf_track_particle_matching", f"{prefix}ckf_particle_track_matching")
        writers[prefix[:-1]] = addPerformanceWriter(s, f"{prefix}ckf_tracks", matching, "ckf")
    t0 = time.perf_counter()
    s.run()
    wall = time.perf_counter() - t0
    info = record.seeder
    out = {
        "detector": setup.name, "events": args.events, "seed": args.seed, "pileup": args.pileup,
        "wall_s": wall,
        "hough_seeder": {"profile": info.profile.name, "layers_fingerprint": info.profile.fingerprint,
                         "bfield_tesla": info.config.accumulator.bfield_tesla, "network": info.network},
        "ckf": {name: writer_figures(w.stats()) for name, w in writers.items()},
        "acts_writer_stats": {name: w.stats() for name, w in writers.items()},
    }
    path = write_json(args.output / "dropin.json", json_safe(out))
    for name, st in out["ckf"].items():
        print(f"{name}: CKF {st}")
    print(f"hough seeder: {out['hough_seeder']}\nwrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
