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

from acts_hough.argtypes import finite_float as _finite_float
from acts_hough.argtypes import non_negative_float as _non_negative_float
from acts_hough.argtypes import pool_size as _pool_size
from acts_hough.argtypes import positive_int as _positive_int

# the names of acts_hough.acts.seeding.TRIPLET_CONFIGS, here without importing acts
TRIPLET_CONFIG_NAMES = ("default", "physmon", "retuned")

log = logging.getLogger("full_chain_odd")

#: the seeders of ``--seeding`` (acts_hough.acts.seeding.Seeder's names)
SEEDERS = ("hough", "triplet", "orthogonal", "adaptive-hough", "truth")


def seeder_list(text: str) -> tuple[str, ...]:
    """``--seeding``'s comma-separated seeders ("both": hough and triplet)."""
    names = [x.strip() for x in text.split(",") if x.strip()]
    names = [n for x in names for n in (("hough", "triplet") if x == "both" else (x,))]
    bad = [n for n in names if n not in SEEDERS]
    if bad or not names:
        raise argparse.ArgumentTypeError(f"{', '.join(bad) or 'nothing'}: use a comma-separated list of "
                                         f"{', '.join(SEEDERS)} (or both)")
    return tuple(dict.fromkeys(names))


def build_parser(prog: str = "full_chain_odd.py") -> argparse.ArgumentParser:
    from acts_hough.acts.detector import detectorNames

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
    p.add_argument("--gun-pt-range", type=_finite_float, nargs=2, default=(1.0, 100.0), metavar=("MIN", "MAX"),
                   help="muon transverse momentum range in GeV (default 1 100)")
    p.add_argument("--gun-eta-range", type=_finite_float, nargs=2, default=(-3.0, 3.0), metavar=("MIN", "MAX"),
                   help="muon eta range (default -3 3)")
    p.add_argument("--gun-pu", type=_non_negative_float, default=0.0,
                   help="mean pile-up under the gun (default 0)")
    p.add_argument("--seeding", type=seeder_list, default=("hough", "triplet"),
                   help="seeders to run on the same events, comma-separated: hough, triplet "
                        "(GridTriplet), orthogonal (OrthogonalTriplet), adaptive-hough (ACTS's "
                        "AdaptiveHoughTransformSeeder), truth (TruthEstimated, the upper bound); "
                        "both: hough,triplet (the default)")
    p.add_argument("--triplet-config", choices=TRIPLET_CONFIG_NAMES, nargs="+", default=["default"],
                   help="the triplet seed finders' settings, one branch each (triplet_NAME when "
                        "several): default (ACTS's, as its full_chain_odd.py), physmon (ACTS's "
                        "physmon ttbar PU200 workflow), retuned (those as acts PR #6132 retunes them)")
    p.add_argument("--model", default=None,
                   help="classifier of the Hough seeder's peaks: a shipped network (default: the "
                        "default one; nominal, medium, small, fast), an .onnx path, or none (peak "
                        "finding only)")
    p.add_argument("--force-model", action="store_true",
                   help="run the network even on a detector or field other than the one its card "
                        "was trained on (the same as --set classifier.force=true)")
    p.add_argument("--classify", choices=("auto", "all", "seeded"), default="auto",
                   help="peaks the classifier sees: all (the paper), only those that gave a seed "
                        "(the cascade, a fraction of the inference cost) or auto (default): what the "
                        "model was trained on, from its card")
    p.add_argument("--cnn-threshold", type=float, default=None,
                   help="classifier working point on P(true) (default: the model card's)")
    p.add_argument("--cnn-threads", type=_pool_size, default=1,
                   help="onnxruntime threads of the classifier (default 1)")
    p.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="Hough seeder option, e.g. peaks.threshold=6 or ridges.enabled=false (repeatable)")
    p.add_argument("--detector", choices=detectorNames(), default="odd",
                   help="detector (default odd: the ODD built in Python; odd-dd4hep: the real ODD "
                        "through DD4hep; generic: ACTS's Generic detector; odd-moved: the ODD with its strips moved and "
                        "renumbered, which the seeder knows only from its geometry)")
    p.add_argument("--cache-dir", type=Path, default=None,
                   help="generated HepMC3 files (default $ACTS_HOUGH_CACHE or OUTPUT/generated)")
    p.add_argument("--ambiguity", action=argparse.BooleanOptionalAction, default=True,
                   help="ACTS's greedy ambiguity resolution after the CKF, as its ODD chain "
                        "(maximumSharedHits 3, nMeasurementsMin 7; default on)")
    p.add_argument("--vertexing", action=argparse.BooleanOptionalAction, default=True,
                   help="ACTS's adaptive multi-vertex finder on each branch's resolved tracks, as its "
                        "ODD chain, with the hard-scatter vertex efficiency (default on)")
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
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the branches run apart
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
    if args.jobs != -1:
        try:
            _pool_size(str(args.jobs))
        except argparse.ArgumentTypeError as exc:
            p.error(f"--jobs: -1 (all cores) or a number of threads: {exc}")
    if args.cnn_threshold is not None and not 0.0 <= args.cnn_threshold <= 1.0:
        p.error(f"--cnn-threshold must lie in [0, 1], got {args.cnn_threshold:g}")
    from acts_hough.hough.classifier import MODEL_NAMES, NO_MODEL, resolve_model

    explicit = args.model is not None
    if explicit and str(args.model).strip().lower() in NO_MODEL:
        args.model = None
    elif "hough" not in args.seeding:
        if explicit:
            p.error(f"--model is for the Hough seeder; it has no effect with --seeding {','.join(args.seeding)}")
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
    if args.force_model:
        args.settings.append("classifier.force=true")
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
        from acts_hough.acts.detector import OptionError, getDetector

        try:
            args._setup = getDetector("odd-dd4hep")
        except OptionError as exc:
            p.error(str(exc))
    return args


def run(args) -> dict:
    """Build and run the Sequencer; write the outputs; return the summary."""
    import acts
    import acts.examples
    from tqdm import tqdm

    from acts_hough import histograms
    from acts_hough.acts import outputs, summary
    from acts_hough.acts.chain import addFullChain
    from acts_hough.acts.detector import getDetector
    from acts_hough.acts.isolated import run_isolated, split_isolated
    from acts_hough.acts.seeding import branchSpecs
    from acts_hough.acts.tracking import ODD_AMBIGUITY
    from acts_hough.io.dataset import write_dataset
    from acts_hough.timing import FILE_NAME as TIMING_FILE
    from acts_hough.timing import read_timing

    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    level = getattr(acts.logging, args.loglevel)
    setup = getattr(args, "_setup", None) or getDetector(args.detector)
    log.info("detector: %s (%s)", setup.name, setup.note)
    s = acts.examples.Sequencer(events=args.events, numThreads=args.jobs, outputDir=str(out), logLevel=level)
    bar = tqdm(total=args.events, desc="events", unit="event", disable=getattr(args, "quiet", False),
               file=sys.stderr)
    main_seeders, apart = split_isolated(args.seeding)
    try:
        chain = addFullChain(
            s, setup, args.events, _generationConfig(args), _cacheDir(args, out), out,
            seeders=branchSpecs(main_seeders, tuple(args.triplet_config)),
            houghConfig=_houghConfig(args, setup) if "hough" in args.seeding else None,
            ambiguity=ODD_AMBIGUITY if getattr(args, "ambiguity", True) else None,
            keepDataset=args.dataset, progress=bar.update, vertexing=getattr(args, "vertexing", True),
            logLevel=level,
        )
        t0 = time.perf_counter()
        _run_interruptibly(s)
        wall = time.perf_counter() - t0
    finally:
        bar.close()
    del s

    timing = read_timing(out / TIMING_FILE)
    outputs.label_timing_branches(out / TIMING_FILE,
                                  [(name, b.spec.seeder.value) for name, b in chain.branches.items()])
    result = summary.buildSummary(chain, timing, wall, seed=args.seed, threads=args.jobs,
                                  settings=args.settings, model=args.model)
    for name in apart:
        result["seeders"][name] = run_isolated(getattr(args, "argv", []), name, out, _cacheDir(args, out))
    result["histograms"] = str(outputs.write_root(out / histograms.FILE_NAME, summary.histograms(chain)).name)
    if args.dataset:
        result["dataset"] = {
            k: str(Path(v).relative_to(out))
            for k, v in write_dataset(out / "dataset", chain.record.datasetRows()).items()
        }
    outputs.write_json(out / "summary.json", result)
    log.info("wrote %s", out / "summary.json")
    summary.logTable(result)
    return result


def _run_interruptibly(s) -> None:
    """``s.run()`` in a thread, the main thread waiting: the Sequencer's C++ event loop
    hands a Ctrl-C to Python only inside a Python algorithm, which it then reports as
    that algorithm's failure (a FATAL line and a Python stack), after the events in
    flight. Here the main thread takes it at once and ends the process, exit code 130:
    the chain writes its outputs only after the run, so none is half written, and the
    generated events are moved into place whole (acts_hough.acts.generation)."""
    import threading

    failure = []

    def sequencer():
        try:
            s.run()
        except BaseException as exc:  # handed to the main thread
            failure.append(exc)

    thread = threading.Thread(target=sequencer, name="sequencer", daemon=True)
    thread.start()
    try:
        while thread.is_alive():
            thread.join(0.2)
    except KeyboardInterrupt as stop:  # Ctrl-C, or SIGTERM (acts_hough.signals)
        from acts_hough.signals import exit_code

        print("\nacts-hough chain: interrupted; no output written", file=sys.stderr, flush=True)
        os._exit(exit_code(stop))  # the Sequencer's threads cannot be stopped from here
    if failure:
        raise failure[0]


def _cacheDir(args, out: Path) -> Path:
    """The generated HepMC3 files: --cache-dir, $ACTS_HOUGH_CACHE or OUTPUT/generated."""
    if args.cache_dir:
        return args.cache_dir
    return Path(os.environ["ACTS_HOUGH_CACHE"]) if os.environ.get("ACTS_HOUGH_CACHE") else out / "generated"


def _generationConfig(args):
    from acts_hough.acts.simulation import GenerationConfig

    return GenerationConfig(
        ttbar=args.ttbar,
        pileup=args.ttbar_pu if args.ttbar else args.gun_pu,
        gunParticles=args.gun_particles,
        gunPtRange=tuple(args.gun_pt_range),
        gunEtaRange=tuple(args.gun_eta_range),
        seed=args.seed,
        gunSpecies=tuple(getattr(args, "gun_pdg", ["mu"])),
    )


def _houghConfig(args, setup):
    """The Hough seeder of the options: the detector's profile and field, the classifier,
    then the --set settings."""
    from acts_hough import ClassifierConfig, HoughConfig
    from acts_hough.acts.detector import OptionError
    from acts_hough.dataset.settings import apply_settings

    cnn = ClassifierConfig(model=None if args.model is None else str(args.model),
                           threshold=args.cnn_threshold, n_threads=args.cnn_threads)
    detector = setup.profile
    if detector is None:  # no preset: the profile of its tracking geometry
        from acts_hough.acts.geometry import profile_from_tracking_geometry

        detector = profile_from_tracking_geometry(setup.trackingGeometry, setup.name)
    config = HoughConfig(detector=detector, classifier=cnn, classify=args.classify)
    # --set last, as in process: a field given there is checked, not overwritten
    config = apply_settings(config.with_field(setup.bfieldT), args.settings)
    field = config.accumulator.bfield_tesla
    if abs(field - setup.bfieldT) > 0.01 * setup.bfieldT:
        raise OptionError(f"--set accumulator.bfield_tesla={field:g}: the seeder's field must be the chain's "
                          f"({setup.bfieldT:g} T, the {setup.name} detector's); in another field it looks "
                          "for other curves")
    return config


def main(argv=None, prog: str = "full_chain_odd.py") -> int:
    """0 when the chain ran; 1 when it stopped on an event the seeder refused; 2 (from
    argparse) for bad options."""
    from acts_hough.acts.algorithm import SeedingError

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    args = parse_args(argv, prog)
    from acts_hough.acts.detector import OptionError

    try:
        run(args)
    except SeedingError as exc:
        print(f"{prog}: {exc}", file=sys.stderr)
        return 1
    except OptionError as exc:  # found once the detector is built: its field
        print(f"{prog}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # Ctrl-C while the chain is set up (the run itself: _run_interruptibly)
        from acts_hough.signals import exit_code

        print(f"\n{prog}: interrupted; no output written", file=sys.stderr, flush=True)
        return exit_code(stop)
    return 0


if __name__ == "__main__":
    sys.exit(main())
