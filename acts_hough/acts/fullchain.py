"""The full chain of ``scripts/full_chain_odd.py``: generation to CKF, Hough and triplet.

With ``--seeding both`` generation, simulation and digitization run once and both
seeding branches (each with parameter estimation, CKF and performance writers, keys
prefixed ``hough_`` / ``triplet_``) run on the same events in one Sequencer.
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
import time
from pathlib import Path

from acts_hough.argtypes import non_negative_float as _non_negative_float
from acts_hough.argtypes import positive_int as _positive_int

log = logging.getLogger("full_chain_odd")

SEEDERS = ("hough", "triplet")


def build_parser(prog: str = "full_chain_odd.py") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=prog,
        description=(
            "Full ACTS chain (Pythia8/muon gun -> Fatras -> smearing digitization -> space "
            "points -> Hough and/or GridTriplet seeding -> parameter estimation -> CKF) with "
            "the performance of both seeders on the same events."
        ),
    )
    p.add_argument("-n", "--events", type=_positive_int, default=100, help="number of events (default 100)")
    p.add_argument("-o", "--output", type=Path, default=Path.cwd() / "odd_output",
                   help="output folder (default ./odd_output)")
    p.add_argument("-j", "--jobs", type=int, default=-1, help="Sequencer threads (-1: all cores)")
    p.add_argument("--seed", type=int, default=42, help="seed of every random source (default 42)")
    p.add_argument("--ttbar", action="store_true", help="Pythia8 ttbar at 14 TeV instead of the muon gun")
    p.add_argument("--ttbar-pu", type=_non_negative_float, default=200.0,
                   help="mean pile-up with --ttbar (Poisson, SoftQCD; default 200)")
    p.add_argument("--gun-particles", type=_positive_int, default=4, help="particles per gun event (default 4)")
    p.add_argument("--gun-pdg", nargs="+", default=["mu"], metavar="PARTICLE",
                   help="the gun's particles, each drawn from this list: mu, e, pi (random charge), "
                        "mu-, mu+, e-, e+, pi-, pi+ or PDG ids (13, -11, 211, ...); default mu. An "
                        "electron gun's seeds carry the electron hypothesis (the CKF's brem-aware finder)"),
    p.add_argument("--gun-pt-range", type=float, nargs=2, default=(1.0, 100.0), metavar=("MIN", "MAX"),
                   help="muon transverse momentum range in GeV (default 1 100)")
    p.add_argument("--gun-eta-range", type=float, nargs=2, default=(-3.0, 3.0), metavar=("MIN", "MAX"),
                   help="muon eta range (default -3 3)")
    p.add_argument("--gun-pu", type=_non_negative_float, default=0.0,
                   help="mean pile-up under the gun (default 0)")
    p.add_argument("--seeding", choices=("hough", "triplet", "both"), default="both",
                   help="seeder(s) to run (default both)")
    p.add_argument("--model", default=None,
                   help="classifier of the Hough seeder's peaks: a shipped network (default: the "
                        "default one; nominal, medium, small, fast), an .onnx path, or none (peak "
                        "finding only)")
    p.add_argument("--classify", choices=("auto", "all", "seeded"), default="auto",
                   help="peaks the classifier sees: all (the paper), only those that gave a seed "
                        "(the cascade, a fraction of the inference cost) or auto (default): what the "
                        "model was trained on, from its card")
    p.add_argument("--cnn-threshold", type=float, default=None,
                   help="classifier working point on P(true) (default: the model card's)")
    p.add_argument("--cnn-threads", type=_positive_int, default=1,
                   help="onnxruntime threads of the classifier (default 1)")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="Hough seeder option, e.g. peaks.threshold=6 or ridges.enabled=false (repeatable)")
    p.add_argument("--detector", choices=("odd", "odd-dd4hep", "generic"), default="odd",
                   help="detector (default odd: the ODD built in Python; odd-dd4hep: the real ODD "
                        "through DD4hep; generic: ACTS's Generic detector)")
    p.add_argument("--cache-dir", type=Path, default=None,
                   help="generated HepMC3 files (default $ACTS_HOUGH_CACHE or OUTPUT/generated)")
    p.add_argument("--ambiguity", action=argparse.BooleanOptionalAction, default=True,
                   help="ACTS's greedy ambiguity resolution after the CKF, as its ODD chain "
                        "(maximumSharedHits 3, nMeasurementsMin 7; default on)")
    p.add_argument("--dataset", action=argparse.BooleanOptionalAction, default=True,
                   help="write the Parquet dataset (default on)")
    p.add_argument("--loglevel", choices=("VERBOSE", "DEBUG", "INFO", "WARNING", "ERROR"), default="WARNING",
                   help="ACTS log level (default WARNING; INFO shows the Sequencer's and every "
                        "algorithm's configuration and statistics)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    return p


def parse_args(argv=None, prog: str = "full_chain_odd.py") -> argparse.Namespace:
    p = build_parser(prog)
    args = p.parse_args(argv)
    lo, hi = args.gun_pt_range
    if not (0 < lo < hi):
        p.error(f"--gun-pt-range: need 0 < MIN < MAX, got {lo:g} {hi:g}")
    lo, hi = args.gun_eta_range
    if not (lo < hi):
        p.error(f"--gun-eta-range: need MIN < MAX, got {lo:g} {hi:g}")
    if max(abs(lo), abs(hi)) > 4.0:
        p.error(f"--gun-eta-range: |eta| beyond 4 is outside the tracker, got {lo:g} {hi:g}")
    from acts_hough.acts.generation import gun_species

    try:
        args.gun_pdg = list(gun_species(args.gun_pdg))
    except ValueError as exc:
        p.error(f"--gun-pdg: {exc}")
    if args.ttbar and args.gun_pdg != ["mu"]:
        p.error("--gun-pdg is for the particle gun; it has no effect with --ttbar")
    if args.jobs == 0 or args.jobs < -1:
        p.error(f"--jobs: use a positive number of threads or -1 for all cores, got {args.jobs}")
    if args.cnn_threshold is not None and not 0.0 <= args.cnn_threshold <= 1.0:
        p.error(f"--cnn-threshold must lie in [0, 1], got {args.cnn_threshold:g}")
    from acts_hough.hough.classifier import MODEL_NAMES, NO_MODEL, resolve_model

    explicit = args.model is not None
    if explicit and str(args.model).strip().lower() in NO_MODEL:
        args.model = None
    elif args.seeding == "triplet":
        if explicit:
            p.error("--model is for the Hough seeder; it has no effect with --seeding triplet")
        args.model = None
    elif not explicit or str(args.model) in ("default", *MODEL_NAMES):
        args.model = resolve_model(args.model or "default")  # a shipped model: models/peak_cnn_NAME.onnx
    else:
        args.model = Path(args.model)
    if args.model is not None:
        if not args.model.is_file():
            p.error(f"--model: no such file: {args.model}; a shipped model is one of "
                    f"default, {', '.join(MODEL_NAMES)}, or give the path of an .onnx file")
        from acts_hough.hough.classifier import OnnxPeakClassifier

        try:  # a truncated file or a broken card fails here, before any event is generated
            OnnxPeakClassifier(args.model, args.cnn_threshold)
        except ValueError as exc:
            p.error(f"--model: {exc}")
    if args.seed < 0:
        p.error(f"--seed must be >= 0, got {args.seed}")
    if args.settings:
        from acts_hough import HoughConfig
        from acts_hough.dataset.settings import apply_settings

        try:
            apply_settings(HoughConfig(), args.settings)
        except ValueError as exc:
            p.error(str(exc))
    from acts_hough.atomic import output_folder_problem

    if (problem := output_folder_problem(args.output)) is not None:
        p.error(f"--output: {problem}")
    if args.detector == "odd-dd4hep":
        from acts_hough.acts.chain import OptionError, getDetector

        try:
            args._setup = getDetector("odd-dd4hep")
        except OptionError as exc:
            p.error(str(exc))
    return args


def run(args) -> dict:
    """Build and run the Sequencer; write the outputs; return the summary."""
    import acts
    import acts.examples

    from acts_hough import ClassifierConfig, HoughConfig
    from acts_hough.acts import chain, digitization, outputs
    from acts_hough.acts.collect import EventCollector

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    cache = args.cache_dir or (Path(os.environ["ACTS_HOUGH_CACHE"]) if os.environ.get("ACTS_HOUGH_CACHE") else chain.defaultCacheDir(out))
    level = getattr(acts.logging, args.loglevel)
    setup = getattr(args, "_setup", None) or chain.getDetector(args.detector)
    log.info("detector: %s (%s)", setup.name, setup.note)
    seeders = SEEDERS if args.seeding == "both" else (args.seeding,)

    digi = digitization.write_smearing_config(out / "digi-smearing-config.json", setup.profile)
    gen = chain.GenerationConfig(
        ttbar=args.ttbar,
        pileup=args.ttbar_pu if args.ttbar else args.gun_pu,
        gunParticles=args.gun_particles,
        gunPtRange=tuple(args.gun_pt_range),
        gunEtaRange=tuple(args.gun_eta_range),
        seed=args.seed,
        gunSpecies=tuple(getattr(args, "gun_pdg", ["mu"])),
    )
    s = acts.examples.Sequencer(
        events=args.events,
        numThreads=args.jobs,
        outputDir=str(out),
        logLevel=level,
    )
    rnd = acts.examples.RandomNumbers(seed=args.seed)
    t0 = time.perf_counter()
    label, files = chain.addGeneration(s, rnd, cache, args.events, gen, logLevel=level)
    t_gen = time.perf_counter() - t0
    chain.addSimulation(s, setup, rnd, digi, logLevel=level)

    single, stereo = chain.houghVolumes(setup)
    hough_sp = chain.addSpacePoints(
        s, setup, single, "hough_spacepoints", stripVolumes=stereo, logLevel=level
    )
    branches = {}
    for name in seeders:
        if name == "hough":
            sp = hough_sp
            cnn = ClassifierConfig(model=None if args.model is None else str(args.model),
                                   threshold=args.cnn_threshold, n_threads=args.cnn_threads)
            from acts_hough.dataset.settings import apply_settings

            hcfg = apply_settings(HoughConfig(detector=setup.profile, classifier=cnn, classify=args.classify),
                                  args.settings).with_field(chain.BFIELD_T)
        else:
            sp = chain.addSpacePoints(s, setup, chain.tripletVolumes(setup), "triplet_spacepoints", logLevel=level)
            hcfg = None
        branches[name] = chain.addSeedingBranch(
            s, setup, name, sp, houghConfig=hcfg, logLevel=level,  # the model is in hcfg
            ambiguity=chain.ODD_AMBIGUITY if getattr(args, "ambiguity", True) else None,
            particleHypothesis=chain.particleHypothesis(gen.gunSpecies) if not gen.ttbar else None,
        )
    hough_alg = branches.get("hough", {}).get("algorithm")
    from tqdm import tqdm

    bar = tqdm(total=args.events, desc="events", unit="event", disable=getattr(args, "quiet", False),
               file=sys.stderr)
    collector = EventCollector(
        houghAlgorithm=hough_alg,
        keepDataset=args.dataset,
        inputSpacePoints=None if hough_alg is not None else hough_sp,
        level=level,
        progress=bar.update,
    )
    s.addAlgorithm(collector)

    t0 = time.perf_counter()
    try:
        s.run()
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    del s

    timing = outputs.read_timing(out / "timing.csv")
    outputs.label_timing_branches(out / "timing.csv")
    n = args.events
    summary = {
        "detector": setup.name,
        "detector_requested": setup.requested,
        "detector_note": setup.note,
        "events": n,
        "sample": label,
        "gun_species": None if args.ttbar else list(gen.gunSpecies),
        "particle_hypothesis": "muon" if args.ttbar else chain.particleHypothesisName(gen.gunSpecies),
        "ambiguity_resolution": dict(chain.ODD_AMBIGUITY._asdict()) if getattr(args, "ambiguity", True) else None,
        "seed": args.seed,
        "threads": args.jobs,
        "field_T": chain.BFIELD_T,
        "digitization": digitization.describe(setup.profile),
        "hough_settings": list(args.settings),
        "generated_files": {k: Path(v).name for k, v in files.items()},
        "generation_s": t_gen,
        "wall_time_s": wall,
        "selected_particles_per_event": (
            sum(collector.n_selected.values()) / max(len(collector.n_selected), 1)
        ),
        "seeders": {},
    }
    writers = {}
    for i, name in enumerate(seeders):
        b = branches[name]
        seed_stats = b["seedWriter"].stats()
        track_stats = b["trackWriter"].stats()
        seed_alg = "Algorithm:HoughSeedingAlgorithm" if name == "hough" else "Algorithm:GridTripletSeedingAlgorithm"
        seeding = outputs.writer_figures(seed_stats)
        seeding["seeds_per_event"] = seed_stats.get("nTotalTracks", 0) / n
        # seeds matched to no particle (ACTS's seed matching: all points one particle's)
        seeding["fake_seeds_per_event"] = seed_stats.get("nTotalTracks", 0) * (seeding["fake_ratio"] or 0.0) / n
        seeding["time_per_event_s"] = outputs.nth_time(timing, seed_alg, 0)
        seeding["param_estimation_time_per_event_s"] = outputs.nth_time(
            timing, "Algorithm:TrackParamsEstimationAlgorithm", i
        )
        tracking = outputs.writer_figures(track_stats)
        tracking["tracks_per_event"] = track_stats.get("nTotalTracks", 0) / n
        tracking["time_per_event_s"] = outputs.nth_time(timing, "Algorithm:TrackFindingAlgorithm", i)
        entry = {"seeding": seeding, "tracking": tracking}
        if "resolvedWriter" in b:
            resolved_stats = b["resolvedWriter"].stats()
            resolved = outputs.writer_figures(resolved_stats)
            resolved["tracks_per_event"] = resolved_stats.get("nTotalTracks", 0) / n
            resolved["time_per_event_s"] = outputs.nth_time(
                timing, "Algorithm:GreedyAmbiguityResolutionAlgorithm", i)
            resolved["config"] = dict(chain.ODD_AMBIGUITY._asdict())
            entry["resolved"] = resolved
        if name == "hough":
            recs = list(hough_alg.stats.events.values())
            entry["seeding"]["seeds_written_per_event"] = sum(r.n_seeds for r in recs) / n
            entry["engine"] = {
                "space_points_per_event": sum(r.n_space_points for r in recs) / n,
                "conversion_s_per_event": sum(r.convert_s for r in recs) / n,
                "truth_association_s_per_event": sum(collector.truth_s.values()) / n,
                "container_write_s_per_event": sum(r.write_s for r in recs) / n,
                "stage_s_per_event": {
                    k: sum(r.timings.get(k, 0.0) for r in recs) / n for k in recs[0].timings
                } if recs else {},
                "classifier": str(args.model) if args.model else None,
                "classifier_threshold": getattr(hough_alg.seeder.classifier, "threshold", None),
                "classify": hough_alg.seeder.classify if args.model else None,
            }
            peak_stages = outputs.peak_summary(collector.peak_performance)
            entry["peaks"] = peak_stages
        entry["acts_writer_stats"] = {"seeding": seed_stats, "tracking": track_stats}
        summary["seeders"][name] = entry
        writers[name] = {"seed": b["seedWriter"], "track": b["trackWriter"]}
        if "resolvedWriter" in b:
            entry["acts_writer_stats"]["resolved"] = resolved_stats
            writers[name]["resolved"] = b["resolvedWriter"]

    peaks_perf = None
    if hough_alg is not None and collector.peak_performance:
        from acts_hough.hough.metrics import PeakPerformance

        peaks_perf = {
            stage: PeakPerformance.concatenate(v[stage] for _, v in sorted(collector.peak_performance.items()))
            for stage in ("finding", "filtering")
        }
    hists = outputs.root_histograms(writers, peaks_perf)
    summary["histograms"] = str(outputs.write_root(out / "performance.root", hists).name)
    if args.dataset:
        summary["dataset"] = {
            k: str(Path(v).relative_to(out))
            for k, v in outputs.write_dataset(out / "dataset", collector.rows).items()
        }
    outputs.write_json(out / "summary.json", summary)
    log.info("wrote %s", out / "summary.json")
    _log_table(summary)
    return summary


def _log_table(summary):
    rows = []
    for name, e in summary["seeders"].items():
        sd, tr = e["seeding"], e["tracking"]
        label = name
        if name == "hough":
            model = e.get("engine", {}).get("classifier")
            label = f"hough (CNN {Path(model).stem}, threshold {e['engine']['classifier_threshold']:.3g})" \
                if model else "hough (no CNN)"
        elif name == "triplet":
            label = "triplet (GridTriplet)"
        rows.append(
            f"{label}: seeds/ev {sd['seeds_per_event']:.1f}  seed eff {_f(sd['efficiency'])}  "
            f"seed t/ev {format_duration(sd['time_per_event_s'])} | track eff {_f(tr['efficiency'])}  "
            f"fake {_f(tr['fake_ratio'])}  dup {_f(tr['duplicate_ratio'])}  "
            f"CKF t/ev {format_duration(tr['time_per_event_s'])}"
        )
        if "resolved" in e:
            rs = e["resolved"]
            rows[-1] += (f" | resolved eff {_f(rs['efficiency'])}  fake {_f(rs['fake_ratio'])}  "
                         f"dup {_f(rs['duplicate_ratio'])}  tracks/ev {rs['tracks_per_event']:.1f}")
    for r in rows:
        log.info(r)


def _f(x):
    return "n/a" if x is None else f"{x:.3f}"


def format_duration(seconds) -> str:
    """A time in the unit that shows it: 1.23 s, 45.6 ms, 789 us (never 0.000 s)."""
    if seconds is None or seconds != seconds:
        return "n/a"
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds * 1e6:.0f} us"


def main(argv=None, prog: str = "full_chain_odd.py") -> int:
    """0 when the chain ran; 1 when it stopped on an event the seeder refused; 2 (from
    argparse) for bad options."""
    from acts_hough.acts.algorithm import SeedingError

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    args = parse_args(argv, prog)
    try:
        run(args)
    except SeedingError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
