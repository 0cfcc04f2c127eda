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
from acts_hough.cli_options import add_detector_option, add_model_options, add_set_option
from acts_hough.hough.classifier import is_no_model
from acts_hough.seeder_config import build_config, named_options
from acts_hough.timing import seeder_names

# the names of acts_hough.acts.seeding.TRIPLET_CONFIGS, here without importing acts
TRIPLET_CONFIG_NAMES = ("default", "physmon", "retuned", "tuned")

log = logging.getLogger("full_chain_odd")


def seeder_list(text: str) -> tuple[str, ...]:
    """``--seeding``'s comma-separated seeders ("both": hough and triplet)."""
    try:
        return seeder_names(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


#: the chain's --detector names the detector it builds (acts_hough.acts.detector), whose
#: layer table and field are the seeder's: the detector step, not a named option
CHAIN_DETECTOR = ("detector",)


DESCRIPTION = ("Full ACTS chain (Pythia8/muon gun -> Fatras -> smearing digitization -> space "
               "points -> Hough and/or GridTriplet seeding -> parameter estimation -> CKF) with "
               "the performance of both seeders on the same events.")


def build_parser(prog: str = "acts-hough chain") -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=prog, description=DESCRIPTION)
    add_arguments(p)
    return p


def add_arguments(p) -> None:
    """The options of ``acts-hough chain`` (and scripts/full_chain_odd.py)."""
    from acts_hough.acts.detector import detector_names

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
                        "physmon ttbar PU200 workflow), retuned (those as acts PR #6132 retunes them), tuned "
                        "(this project's, from benchmarks/triplet_scan.py)")
    add_model_options(p, default="the shipped default network (fast)", classifier=True)
    add_set_option(p, help="Hough seeder option, e.g. peaks.threshold=6 or ridges.enabled=false "
                           "(repeatable; over every other option)")
    add_detector_option(p, detector_names(), default="odd",
                        help="detector (default odd: the ODD built in Python; odd-dd4hep: the real ODD "
                             "through DD4hep; generic: ACTS's Generic detector; odd-moved: the ODD with its "
                             "strips moved and renumbered, which the seeder knows only from its geometry)")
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


def parse_args(argv=None, prog: str = "acts-hough chain") -> argparse.Namespace:
    """The checked options of ``argv`` (argparse's exit 2 for a bad one)."""
    p = build_parser(prog)
    args = p.parse_args(argv)
    args.command_argv = list(sys.argv[1:] if argv is None else argv)  # for the branches run apart
    if (problem := check_args(args)) is not None:
        p.error(problem)
    return args


def check_args(args) -> str | None:
    """The first problem of the parsed options, before any work, or None."""
    for check in (_check_gun, _check_jobs, _check_seeder, _check_output):
        if (problem := check(args)) is not None:
            return problem
    return None


def _check_gun(args) -> str | None:
    lo, hi = args.gun_pt_range
    if not (0 < lo < hi):
        return f"--gun-pt-range: need 0 < MIN < MAX, got {lo:g} {hi:g}"
    lo, hi = args.gun_eta_range
    if not (lo < hi):
        return f"--gun-eta-range: need MIN < MAX, got {lo:g} {hi:g}"
    if max(abs(lo), abs(hi)) > 4.0:
        return f"--gun-eta-range: |eta| beyond 4 is outside the tracker, got {lo:g} {hi:g}"
    from acts_hough.acts.generation import gun_species

    try:
        args.gun_pdg = list(gun_species(args.gun_pdg))
    except ValueError as exc:
        return f"--gun-pdg: {exc}"
    if args.ttbar and args.gun_pdg != ["mu"]:
        return "--gun-pdg is for the particle gun; it has no effect with --ttbar"
    if args.seed < 0:
        return f"--seed must be >= 0, got {args.seed}"
    return None


def _check_jobs(args) -> str | None:
    if args.jobs != -1:
        try:
            _pool_size(str(args.jobs))
        except argparse.ArgumentTypeError as exc:
            return f"--jobs: -1 (all cores) or a number of threads: {exc}"
    return None


def _check_seeder(args) -> str | None:
    """The Hough seeder's options, the model loaded and tried, before any event is
    generated (the detector's field is checked once the detector is built)."""
    named = named_options(args, skip=CHAIN_DETECTOR)
    if "hough" not in args.seeding:  # "--model none" says what such a chain does anyway
        given = [f"--{d.replace('_', '-')}" for d, v in named.items() if not (d == "model" and is_no_model(v))]
        given += ["--set"] if args.settings else []
        return (f"{', '.join(given)}: for the Hough seeder; no effect with --seeding {','.join(args.seeding)}"
                if given else None)
    try:
        hough_config(args).classifier.build()  # a truncated file or a broken card fails here
    except ValueError as exc:
        return str(exc)
    return None


def _check_output(args) -> str | None:
    from acts_hough.atomic import output_folder_problem

    if (problem := output_folder_problem(args.output)) is not None:
        return f"--output: {problem}"
    if args.detector == "odd-dd4hep":
        from acts_hough.acts.detector import OptionError, getDetector

        try:
            args._setup = getDetector("odd-dd4hep")
        except OptionError as exc:
            return str(exc)
    return None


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
    from acts_hough.acts.seeding import branch_specs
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
        config = hough_config(args, setup)
        chain = addFullChain(
            s, setup, args.events, _generation_config(args), _cache_dir(args, out), out,
            seeders=branch_specs(main_seeders, tuple(args.triplet_config)),
            houghConfig=config,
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
    vertices = summary.vertexing_results(chain, timing)
    result = summary.build_summary(chain, timing, wall, seed=args.seed, threads=args.jobs,
                                   settings=args.settings, vertices=vertices)
    for name in apart:
        result["seeders"][name] = run_isolated(getattr(args, "command_argv", []), name, out, _cache_dir(args, out))
    result["histograms"] = str(outputs.write_root(out / histograms.FILE_NAME, summary.histograms(chain, vertices)).name)
    if args.dataset:
        result["dataset"] = {
            k: str(Path(v).relative_to(out))
            for k, v in write_dataset(out / "dataset", chain.record.dataset_rows(),
                                      dataset_description(setup, config)).items()
        }
    outputs.write_json(out / "summary.json", result)
    log.info("wrote %s", out / "summary.json")
    summary.log_table(result)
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


def _cache_dir(args, out: Path) -> Path:
    """The generated HepMC3 files: --cache-dir, $ACTS_HOUGH_CACHE or OUTPUT/generated."""
    if args.cache_dir:
        return args.cache_dir
    return Path(os.environ["ACTS_HOUGH_CACHE"]) if os.environ.get("ACTS_HOUGH_CACHE") else out / "generated"


def _generation_config(args):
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


def dataset_description(setup, config) -> dict:
    """What the chain's dataset records of its events (acts_hough.io.description), so
    that ``process`` and ``show`` seed them as this chain did: its detector's layer
    table and field, and no preset (the chain's points are the seeder's as they are)."""
    # a triplet-only chain has no config: its setup's profile name (None: derived from the
    # geometry, which process cannot look up by name, and refuses)
    name = config.profile.name if config is not None else (setup.profile or setup.name)
    return {"writer": "acts-hough chain", "detector": name, "bfield_tesla": float(setup.bfieldT), "preset": "none"}


def hough_config(args, setup=None):
    """The Hough seeder of the chain's options (acts_hough.seeder_config's order): the
    detector's layer table and field, the classifier's options, then --set; None for
    a triplet-only chain. OptionError when a --set field is not the detector's."""
    if "hough" not in args.seeding:
        return None
    detector = None
    if setup is not None:
        profile = setup.profile
        if profile is None:  # no preset: the profile of its tracking geometry
            from acts_hough.acts.geometry import profile_from_tracking_geometry

            profile = profile_from_tracking_geometry(setup.trackingGeometry, setup.name)
        detector = (profile, setup.bfieldT)
    config = build_config(detector=detector, named=named_options(args, skip=CHAIN_DETECTOR), settings=args.settings)
    field = config.accumulator.bfield_tesla
    if setup is not None and abs(field - setup.bfieldT) > 0.01 * setup.bfieldT:
        from acts_hough.acts.detector import OptionError

        raise OptionError(f"--set accumulator.bfield_tesla={field:g}: the seeder's field must be the chain's "
                          f"({setup.bfieldT:g} T, the {setup.name} detector's); in another field it looks "
                          "for other curves")
    return config


def main(args) -> int:
    """``acts-hough chain``: 0 when the chain ran; 1 when it stopped on an event the
    seeder refused; 2 for bad options (also those found once the detector is built)."""
    from acts_hough.acts.algorithm import SeedingError
    from acts_hough.acts.detector import OptionError

    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s %(levelname)s %(message)s")
    if (problem := check_args(args)) is not None:
        print(f"acts-hough chain: error: {problem}", file=sys.stderr)
        return 2
    try:
        run(args)
    except SeedingError as exc:
        print(f"acts-hough chain: {exc}", file=sys.stderr)
        return 1
    except OptionError as exc:  # found once the detector is built: its field
        print(f"acts-hough chain: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:  # ACTS stopped the run: its own log above says why
        if "Sequencer terminated abnormally" not in str(exc):
            raise
        print("acts-hough chain: ACTS stopped the run (an algorithm failed or floating-point exceptions "
              "were counted: see ACTS's messages above; --loglevel INFO names the algorithm and "
              "the stack); no output written", file=sys.stderr)
        return 1
    return 0
