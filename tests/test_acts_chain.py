"""The Hough seeder in the real ACTS Sequencer (pyacts): full chains, options, threads.

Real pyacts, Pythia8 and Fatras, no mocks; sized for CI on 2 cores (about a minute).
Generated HepMC3 files are shared by the tests of one session through a common cache.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("acts")
pytest.importorskip("acts.examples.hepmc3")
pytest.importorskip("pythia8mc")
pytest.importorskip("pyhepmc")

import acts.examples  # noqa: E402

from .conftest import other_engine_warning, sigint_as_in_a_terminal  # noqa: E402

pytestmark = pytest.mark.acts

REPO = Path(__file__).resolve().parent.parent
SCRIPT = REPO / "scripts" / "full_chain_odd.py"


@pytest.fixture(scope="session")
def cache_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("hepmc3_cache")


def _run_chain(argv):
    from acts_hough.acts.fullchain import parse_args, run

    return run(parse_args(argv))


def _in_unit(x):
    return x is not None and 0.0 <= x <= 1.0


# ------------------------------------------------------------------ muon gun, pu 0


@pytest.mark.chain
def test_muon_gun_hough_chain_efficiency(tmp_path, cache_dir):
    out = tmp_path / "gun"
    summary = _run_chain(
        ["-n", "5", "--gun-particles", "4", "--seeding", "hough", "-j", "1", "--no-ambiguity",
         "-o", str(out), "--cache-dir", str(cache_dir), "--seed", "7"]
    )
    hough = summary["seeders"]["hough"]
    assert "resolved" not in hough  # --no-ambiguity: the CKF's tracks are the last
    assert set(summary["seeders"]) == {"hough"}
    # the reconstructable muons (ACTS's particles_selected: pT > 1 GeV, |eta| < 3,
    # >= 9 measurements) are found by the CKF on Hough seeds
    assert hough["tracking"]["efficiency"] >= 0.95
    assert hough["seeding"]["efficiency"] >= 0.95
    assert hough["tracking"]["fake_ratio"] <= 0.05
    assert hough["peaks"]["finding"]["technical_efficiency"] >= 0.95
    assert summary["selected_particles_per_event"] > 2
    on_disk = json.loads((out / "summary.json").read_text())
    assert on_disk["seeders"]["hough"]["tracking"]["efficiency"] == hough["tracking"]["efficiency"]
    assert (out / "performance.root").is_file()
    assert (out / "dataset" / "tracker_hits.parquet").is_file()
    # the dataset says what its events are, and process seeds them as the chain did
    from acts_hough.cli import main as cli_main
    from acts_hough.io.description import read_description

    assert read_description(out / "dataset" / "tracker_hits.parquet") == {
        "writer": "acts-hough chain", "detector": "odd", "bfield_tesla": 2.0, "preset": "none"}
    assert cli_main(["process", str(out / "dataset"), "-o", str(tmp_path / "proc"), "-j", "1", "-q"]) == 0
    processed = json.loads((tmp_path / "proc" / "summary.json").read_text())
    assert processed["options"]["bfield_tesla"] == 2.0 and processed["options"]["preset"] == "none"
    assert processed["per_event"]["peaks"] == hough["peaks"]["finding"]["peaks_per_event"]
    # timing.csv names each algorithm's branch
    import csv

    with (out / "timing.csv").open() as f:
        rows = list(csv.DictReader(f))
    branch = {r["identifier"]: r["branch"] for r in rows}
    assert branch["Algorithm:HoughSeedingAlgorithm"] == "hough"
    assert branch["Algorithm:FatrasSimulation"] == "common"
    # ROOT histograms read well: titles, axis titles, binomial errors on efficiencies
    import uproot

    with uproot.open(out / "performance.root") as f:
        h = f["hough/track/trackeff_vs_eta"]
        assert "efficiency" in h.title and h.member("fXaxis").member("fTitle") == "#eta"
        e, n = h.values(), f["hough/track/trackeff_vs_eta_total"].values()
        ok = n > 0
        assert np.allclose(h.errors()[ok], np.sqrt(e[ok] * (1 - e[ok]) / n[ok]))


@pytest.mark.chain
def test_muon_gun_chain_with_a_shipped_cnn(tmp_path, cache_dir):
    from acts_hough.hough.classifier import default_model_path, read_card

    card = read_card(default_model_path("small"))
    summary = _run_chain(
        ["-n", "3", "--gun-particles", "4", "--seeding", "hough", "-j", "1", "--model", "small",
         "--cnn-threshold", "0.4", "-o", str(tmp_path / "cnn"), "--cache-dir", str(cache_dir),
         "--seed", "7"]
    )
    hough = summary["seeders"]["hough"]
    engine = hough["engine"]
    assert Path(engine["classifier"]).name == "peak_cnn_small.onnx"
    assert engine["classifier_threshold"] == 0.4
    assert engine["classify"] == card.get("peaks", "all")  # classify=auto follows the card
    assert engine["stage_s_per_event"]["classifier"] > 0
    # isolated muons are clean peaks: the filter keeps them, the CKF finds them
    assert hough["peaks"]["filtering"]["technical_efficiency"] >= 0.9
    assert hough["peaks"]["filtering"]["peaks_per_event"] <= hough["peaks"]["finding"]["peaks_per_event"]
    assert hough["tracking"]["efficiency"] >= 0.9


# ------------------------------------------------------------- ttbar, both seeders


def test_every_triplet_configuration_is_one_acts_accepts():
    from acts_hough.acts.fullchain import TRIPLET_CONFIG_NAMES
    from acts_hough.acts.seeding import TRIPLET_CONFIGS

    assert tuple(TRIPLET_CONFIGS) == TRIPLET_CONFIG_NAMES
    for name, settings in TRIPLET_CONFIGS.items():
        alg = acts.examples.GridTripletSeedingAlgorithm(
            level=acts.logging.WARNING, inputSpacePoints="sp", outputSeeds="seeds",
            bFieldInZ=2 * acts.UnitConstants.T, **settings)
        for key, value in settings.items():
            assert getattr(alg.config, key) == pytest.approx(value), (name, key)


SEEDING_KEYS = {"efficiency", "fake_ratio", "duplicate_ratio", "seeds_per_event", "time_per_event_s"}
TRACKING_KEYS = {"efficiency", "fake_ratio", "duplicate_ratio", "time_per_event_s"}
PEAK_KEYS = {"technical_efficiency", "duplicate_rate", "fake_rate", "peaks_per_event", "true_peaks_per_event"}


@pytest.mark.chain
def test_ttbar_pu200_both_seeders_summary(tmp_path, cache_dir):
    out = tmp_path / "ttbar"
    _run_chain(
        ["--ttbar", "--ttbar-pu", "200", "-n", "1", "--seeding", "both", "-j", "2",
         "--triplet-config", "retuned", "-o", str(out), "--cache-dir", str(cache_dir)]
    )
    summary = json.loads((out / "summary.json").read_text())
    assert summary["seeders"]["triplet"]["config"] == "retuned"
    assert summary["detector"] == "odd"
    assert summary["events"] == 1
    assert "ttbar" in summary["sample"] and "200" in summary["sample"]
    assert set(summary["seeders"]) == {"hough", "triplet"}
    for name, entry in summary["seeders"].items():
        seeding, tracking = entry["seeding"], entry["tracking"]
        assert SEEDING_KEYS <= set(seeding), name
        assert TRACKING_KEYS <= set(tracking), name
        for key in ("efficiency", "fake_ratio", "duplicate_ratio"):
            assert _in_unit(seeding[key]), (name, key, seeding[key])
            assert _in_unit(tracking[key]), (name, key, tracking[key])
        assert seeding["seeds_per_event"] > 100
        assert seeding["time_per_event_s"] > 0 and tracking["time_per_event_s"] > 0
        assert seeding["efficiency"] > 0.8, name
        assert tracking["efficiency"] > 0.8, name
        assert tracking["fake_ratio"] < 0.1, name
        # ACTS's greedy ambiguity resolution: fewer tracks, fewer duplicates, as ACTS's ODD chain
        resolved = entry["resolved"]
        assert _in_unit(resolved["efficiency"]) and resolved["efficiency"] <= tracking["efficiency"]
        assert resolved["efficiency"] > 0.8, name
        assert resolved["duplicate_ratio"] < tracking["duplicate_ratio"], name
        assert 0 < resolved["tracks_per_event"] < tracking["tracks_per_event"], name
        assert resolved["time_per_event_s"] > 0 and resolved["config"]["maximumSharedHits"] == 3
    peaks = summary["seeders"]["hough"]["peaks"]
    assert set(peaks) == {"finding", "filtering"}
    for stage in peaks.values():
        assert PEAK_KEYS <= set(stage)
        assert _in_unit(stage["technical_efficiency"]) and stage["technical_efficiency"] > 0.9
        assert _in_unit(stage["fake_rate"]) and _in_unit(stage["duplicate_rate"])
        assert stage["peaks_per_event"] >= stage["true_peaks_per_event"] > 100
    # the fast conversion is used and cheap
    assert summary["seeders"]["hough"]["engine"]["conversion_s_per_event"] < 0.1

    import pyarrow.parquet as pq
    import uproot

    with uproot.open(out / "performance.root") as f:
        names = set(f.keys(cycle=False))
    for branch in ("hough", "triplet"):
        for what in ("seed/seedeff_vs_eta", "track/trackeff_vs_pT", "track/fakeRatio_vs_eta",
                     "track/duplicationRatio_vs_phi", "resolved/resolvedeff_vs_eta",
                     "resolved/resolvedeff_vs_LogPt"):
            assert f"{branch}/{what}" in names, (branch, what)
    assert "hough/peaks_finding/peakeff_vs_eta" in names
    hits = pq.read_table(out / "dataset" / "tracker_hits.parquet")
    parts = pq.read_table(out / "dataset" / "particles.parquet")
    assert hits.num_rows == parts.num_rows == 1
    for col in ("x", "y", "z", "particle_id", "volume_id", "layer_id"):
        assert col in hits.column_names
    for col in ("particle_id", "pdg_id", "charge", "px", "py", "pz", "vx", "vy", "vz"):
        assert col in parts.column_names
    # hits point at known particles
    hit_ids = np.asarray(hits.column("particle_id")[0].values)
    part_ids = np.asarray(parts.column("particle_id")[0].values)
    truth = hit_ids[hit_ids != 0]
    assert np.isin(truth, part_ids).mean() > 0.99


# ---------------------------------------------------------------------- bad options


@pytest.mark.parametrize(
    "argv, message",
    [
        (["--seeding", "cnn"], "cnn: use a comma-separated list of hough, triplet"),
        (["-n", "0"], "must be at least 1"),
        (["--gun-pt-range", "10", "1"], "--gun-pt-range"),
        (["--gun-eta-range", "2", "-2"], "--gun-eta-range"),
        (["--ttbar-pu", "-5"], "--ttbar-pu"),
        (["--detector", "cms"], "invalid choice: 'cms'"),
        (["--detector", "odd-dd4hep"], "DD4hep"),
        (["--model", "no/such/model.onnx"], "--model: no such file"),
        (["-j", "0"], "--jobs"),
        (["--cnn-threads", "100000"], "must be at most 256"),  # issue 28: 16 GB, then killed
        (["--gun-pt-range", "1", "inf"], "must be a finite number, got inf"),
    ],
)
def test_bad_options_clear_message(argv, message, tmp_path, capsys):
    """In this process, through ``acts-hough chain``'s ``main`` (what the script calls;
    its own run is the test below): exit 2 (argparse's or the command's), one message,
    no summary; an exception would fail the test."""
    from acts_hough.cli import main

    try:
        rc = main(["chain", "-o", str(tmp_path / "out"), *argv])
    except SystemExit as exc:
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == 2, err
    assert message in err, err
    assert not (tmp_path / "out" / "summary.json").exists()


def test_the_script_refuses_a_field_that_is_not_the_chains(tmp_path):
    """The script itself, as a user runs it, with the refusal found only once the
    detector is built (issue 27: a --set field was overwritten by the detector's,
    without a word)."""
    proc = subprocess.run(
        [sys.executable, str(SCRIPT), "-o", str(tmp_path / "out"), "--set", "accumulator.bfield_tesla=3.0"],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 2, proc.stderr
    assert "the seeder's field must be the chain's (2 T" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


def test_the_cnn_is_on_by_default_and_model_none_turns_it_off(tmp_path):
    from acts_hough.acts.fullchain import hough_config, parse_args
    from acts_hough.hough.classifier import default_model_path

    out = ["-o", str(tmp_path / "out")]

    def model(*argv):
        return hough_config(parse_args([*out, *argv])).classifier.model

    assert model() == str(default_model_path())  # the shipped default network
    assert model("--model", "small") == str(default_model_path("small"))
    for off in ("none", "None", "off"):
        assert model("--model", off) is None
    assert hough_config(parse_args([*out, "--seeding", "triplet"])) is None  # no Hough seeder, no CNN
    with pytest.raises(SystemExit):
        parse_args([*out, "--seeding", "triplet", "--model", "small"])
    # HoughSeedingAlgorithm (addHoughSeeding): the config's model, resolved to its file
    from acts_hough import ClassifierConfig, HoughConfig
    from acts_hough.acts.algorithm import HoughSeedingAlgorithm

    assert HoughSeedingAlgorithm(config=HoughConfig()).config.classifier.model == str(default_model_path())
    no_cnn = HoughConfig(classifier=ClassifierConfig(model=None))
    assert HoughSeedingAlgorithm(config=no_cnn).seeder.classifier is None


def test_odd_is_the_python_built_odd(odd_setup):
    from acts_hough.acts.detector import hough_volumes

    setup = odd_setup
    assert setup.name == "odd" and setup.profile == "odd"
    assert sorted(v for vols in setup.volumes.values() for v in vols) == [16, 17, 18, 23, 24, 25, 28, 29, 30]
    single, stereo = hough_volumes(setup, stereo=True)
    assert {v for v, _ in stereo} == {28, 29, 30} and not set(single) & {v for v, _ in stereo}
    assert hough_volumes(setup)[1] == ()


# -------------------------------------------------------- threads and addSeeding


class SeedRecorder(acts.examples.IAlgorithm):
    """Keeps the space-point indices of every seed of every event."""

    def __init__(self, key):
        super().__init__(f"SeedRecorder_{key}", acts.logging.WARNING)
        self.seeds = {}
        self._h = acts.examples.ReadDataHandle(self, acts.SeedContainer, "InputSeeds")
        self._h.initialize(key)

    def execute(self, ctx):
        seeds = self._h(ctx.eventStore)
        self.seeds[int(ctx.eventNumber)] = [tuple(np.asarray(s.spacePointIndices).tolist()) for s in seeds]
        return acts.examples.ProcessCode.SUCCESS


def _seeding_sequence(out, cache_dir, n_threads, n_events=2, gun=False):
    from acts_hough import HoughConfig
    from acts_hough.acts import digitization, simulation
    from acts_hough.acts.detector import getDetector

    setup = getDetector("generic")
    # default FPE monitoring (trackFpes=True, failOnUnmaskedFpe=True)
    s = acts.examples.Sequencer(events=n_events, numThreads=n_threads, outputDir=str(out),
                                logLevel=acts.logging.WARNING)
    rnd = acts.examples.RandomNumbers(seed=11)
    gen = simulation.GenerationConfig(ttbar=not gun, pileup=0.0 if gun else 200.0, gunParticles=10, seed=11)
    simulation.addGeneration(s, rnd, cache_dir, n_events, gen)
    simulation.addSimulation(s, setup, rnd)
    digitization.addDigitization(s, setup, rnd, out)
    return s, setup, HoughConfig(detector="generic")


@pytest.mark.chain
def test_identical_seeds_with_one_and_two_threads(tmp_path, cache_dir):
    from acts_hough.acts import addHoughSeeding
    from acts_hough.acts.detector import hough_volumes
    from acts_hough.acts.digitization import addSpacePoints

    results = {}
    for n_threads in (1, 2):
        out = tmp_path / f"t{n_threads}"
        s, setup, hcfg = _seeding_sequence(out, cache_dir, n_threads)
        sp = addSpacePoints(s, setup, *hough_volumes(setup)[:1], "spacepoints")
        key = addHoughSeeding(s, spacePoints=sp, outputSeeds="seeds", config=hcfg)
        rec = SeedRecorder(key)
        s.addAlgorithm(rec)
        s.run()
        results[n_threads] = rec.seeds
    assert sorted(results[1]) == sorted(results[2]) == [0, 1]
    for ev in (0, 1):
        assert len(results[1][ev]) > 100
        assert results[1][ev] == results[2][ev]


def _through_add_seeding(tmp_path, cache_dir, **custom):
    """Two gun events on the Generic detector seeded by ACTS's addSeeding with the Hough
    seeder as its custom seeder (``custom``: addSeeding's or addHoughSeeding's arguments):
    (the run record, the seeds per event, the detector)."""
    import functools

    from acts.examples.reconstruction import SeedingAlgorithm, addSeeding

    from acts_hough.acts import HoughRunRecord, addHoughSeeding
    from acts_hough.acts.detector import hough_volumes
    from acts_hough.acts.digitization import write_geometry_selection

    s, setup, _ = _seeding_sequence(tmp_path, cache_dir, 1, n_events=2, gun=True)
    selection = write_geometry_selection(tmp_path / "hough-selection.json", hough_volumes(setup)[0])
    record = HoughRunRecord()
    seeder_config = custom.pop("customSeederConfig", None)
    field = setup.field if custom.pop("field", False) else None
    addSeeding(
        s, setup.trackingGeometry, setup.field,
        geoSelectionConfigFile=selection,
        seedingAlgorithm=SeedingAlgorithm.PythonCallable,
        customSeeder=functools.partial(addHoughSeeding, record=record, field=field),
        **({} if seeder_config is None else {"customSeederConfig": seeder_config}),
    )
    rec = SeedRecorder("estimatedseeds")
    s.addAlgorithm(rec)
    s.run()
    return record, rec.seeds, setup


@pytest.mark.chain
def test_add_hough_seeding_as_custom_seeder_of_add_seeding(tmp_path, cache_dir):
    from acts_hough import HoughConfig

    record, seeds, _ = _through_add_seeding(tmp_path, cache_dir,
                                            customSeederConfig=HoughConfig(detector="generic").with_field(2.0))
    alg = record.seeder
    assert alg is not None and len(record.seeding()) == 2
    for ev in (0, 1):
        assert len(seeds[ev]) >= 10  # 10 muons, about 2 seeds each
        assert all(len(sd) >= 3 for sd in seeds[ev])
    assert math.isclose(alg.config.accumulator.bfield_tesla, 2.0)


@pytest.mark.chain
def test_add_hough_seeding_learns_the_detector_and_field_from_add_seeding(tmp_path, cache_dir):
    """The drop-in (issue 26): no seeder config at all on the Generic detector. The seeder
    finds the Generic detector's layers in the geometry addSeeding passes, takes the field
    it is given, and runs without the network, which was trained on the ODD."""
    record, seeds, setup = _through_add_seeding(tmp_path, cache_dir, field=True)
    info = record.seeder
    assert info.profile.name == "generic"  # the preset with the geometry's layers
    assert math.isclose(info.config.accumulator.bfield_tesla, setup.bfieldT)
    assert not info.network["runs"] and "trained on 'odd'" in info.network["reason"]
    assert all(len(seeds[ev]) >= 10 for ev in (0, 1))


def test_a_config_in_another_field_than_the_chains_is_refused():
    from acts_hough import HoughConfig
    from acts_hough.acts import addHoughSeeding

    s = acts.examples.Sequencer(events=1, numThreads=1, logLevel=acts.logging.WARNING)
    field = acts.ConstantBField(acts.Vector3(0.0, 0.0, 3.0 * acts.UnitConstants.T))
    with pytest.raises(ValueError, match=r"field \(2 T, accumulator.bfield_tesla\) is not the chain's \(3 T"):
        addHoughSeeding(s, config=HoughConfig(), field=field)


@pytest.mark.chain
def test_a_model_giving_nan_stops_the_chain_at_the_first_event(tmp_path, cache_dir, capsys):
    """Before, the FPE monitor caught it only at the end of the run, and nothing was written.
    (NaN only on windows with hits: a model giving NaN on any window is refused at start-up.)"""
    from acts_hough.cli import main

    model = REPO / "tests" / "data" / "broken_models" / "nan_on_hits.onnx"
    with other_engine_warning():
        rc = main(["chain", "-n", "3", "--seeding", "hough", "-j", "1", "-q", "-o", str(tmp_path / "out"),
                   "--cache-dir", str(cache_dir), "--model", str(model)])
    assert rc == 1
    err = capsys.readouterr().err
    assert "Hough seeding failed on event 0" in err and "NaN or infinite outputs" in err


def test_a_broken_card_stops_the_chain_before_generating(tmp_path):
    """Issue 28: a traceback ("engine": "v2"); process's tests cover the other cards and models."""
    path = tmp_path / "good.onnx"
    path.write_bytes((REPO / "tests" / "data" / "broken_models" / "good.onnx").read_bytes())
    path.with_suffix(".json").write_text('{"engine": "v2"}')
    proc = subprocess.run([sys.executable, str(SCRIPT), "-o", str(tmp_path / "out"), "--model", str(path)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and "engine must be a JSON object" in proc.stderr, proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.chain
@pytest.mark.timing  # the 3 s bound: CI runs the chain's tests one at a time
def test_ctrl_c_stops_the_chain_at_once(tmp_path):
    """Issue 28: the Sequencer reported the KeyboardInterrupt as its algorithm's failure,
    a FATAL line and a Python stack, after the events in flight."""
    import os
    import signal
    import time

    gen = tmp_path / "gen"
    proc = subprocess.Popen([sys.executable, str(SCRIPT), "-o", str(tmp_path / "out"), "-n", "1000", "-j", "1",
                             "--gun-particles", "1", "--seeding", "hough", "--cache-dir", str(gen), "-q"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, start_new_session=True,
                            preexec_fn=sigint_as_in_a_terminal)
    t0 = time.monotonic()
    while not list(gen.glob("[!.]*.hepmc3*")) and time.monotonic() - t0 < 120:  # generated: the run starts
        time.sleep(0.05)
    time.sleep(0.5)
    assert proc.poll() is None, "the chain ended before the signal"
    t1 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert time.monotonic() - t1 < 3.0
    assert proc.returncode == 130 and b"interrupted" in err, err.decode()
    assert b"Traceback" not in err + out and b"FATAL" not in err + out, (err + out).decode()
    assert not (tmp_path / "out" / "summary.json").exists()


@pytest.mark.chain
def test_show_on_a_chain_run_reproduces_its_peaks(tmp_path, cache_dir):
    """acts-hough show reruns the engine on the chain's dataset: the same peaks, slice by slice."""
    from acts_hough.show.cli import Drawing, make_pictures

    out = tmp_path / "run"
    summary = _run_chain(["-n", "2", "--gun-particles", "10", "--gun-pu", "20", "--seeding", "hough", "-j", "1",
                          "-o", str(out), "--cache-dir", str(cache_dir), "--seed", "11", "-q"])
    vtx = summary["seeders"]["hough"]["vertexing"]  # AMVF on the resolved tracks (issue 25)
    assert vtx["hard_scatter_events"] == 2 and vtx["hard_scatter_efficiency"] == 1.0
    assert vtx["reco_vertices_per_event"] > 3 and vtx["truth_vertices_per_event"] > 3
    assert 0 < vtx["z_resolution_mm"] < 0.5 and vtx["time_per_event_s"] > 0
    per_event = summary["seeders"]["hough"]["peaks"]["finding"]["per_event"]
    k = per_event["event"].index(1)
    for s in (None, 6):
        rec = make_pictures(out, tmp_path / "pics", Drawing(event=1, slice_index=s, per_group=4))
        c = rec["counts"]
        assert c["peaks"] == per_event["peaks_by_slice"][k][rec["slice"]] > 0
        assert c["true"] + c["duplicate"] == per_event["true_peaks_by_slice"][k][rec["slice"]]
        for f in (rec["files"]["plane"], rec["files"]["gallery"], *rec["files"]["peaks"]):
            assert Path(f).stat().st_size > 5000


@pytest.mark.chain
def test_a_chain_on_a_geometry_no_preset_describes(tmp_path, cache_dir):
    """The ODD with its strips moved and renumbered (issue 26): the seeder derives its
    profile from the geometry, runs without the ODD's network, and finds the muons."""
    from acts_hough.detectors import ODD

    summary = _run_chain(["-n", "3", "--gun-particles", "10", "--detector", "odd-moved", "-j", "1", "-q",
                          "-o", str(tmp_path / "out"), "--cache-dir", str(cache_dir), "--seed", "12"])
    engine = summary["seeders"]["hough"]["engine"]
    assert engine["detector"]["profile"] == "odd-moved"
    assert engine["detector"]["layers_fingerprint"] != ODD.fingerprint
    assert not engine["network"]["runs"] and "trained on 'odd'" in engine["network"]["reason"]
    assert engine["classifier"] is None
    hough, triplet = (summary["seeders"][k]["tracking"]["efficiency"] for k in ("hough", "triplet"))
    assert hough >= 0.9 and hough >= triplet - 0.05


# ------------------------------------------------------------ particle guns


def test_the_gun_draws_its_species_with_the_pdg_charge_convention(tmp_path):
    import pyhepmc

    from acts_hough.acts import generation as g

    f = g.generate(tmp_path, g.ParticleGun(40, (1.0, 10.0), (-2.0, 2.0), ("e-", "pi", "mu+")), 3, 5)
    counts = {}
    with pyhepmc.open(f) as reader:
        for ev in reader:
            for p in ev.particles:
                if p.status == 1:
                    counts[p.pid] = counts.get(p.pid, 0) + 1
                    mass = {11: g.ELECTRON_MASS_GEV, 211: g.PION_MASS_GEV, 13: g.MUON_MASS_GEV}[abs(p.pid)]
                    assert p.generated_mass == pytest.approx(mass)
    # e- is +11, mu+ is -13, pions of both charges (+-211); each species about a third
    assert set(counts) == {11, 211, -211, -13}
    assert sum(counts.values()) == 200
    for n in (counts[11], counts[211] + counts[-211], counts[-13]):
        assert 40 < n < 95
    # the muon gun keeps its file names and events from before species existed
    assert g.ParticleGun().kind == "muongun" and g.MuonGun is g.ParticleGun
    assert g._params_hash(g.ParticleGun(), 42) == "5037f10637c7"
    with pytest.raises(ValueError, match="unknown gun particle 'kaon'"):
        g.gun_species(["kaon"])
    assert g.gun_species(["11", "-211", "e"]) == ("e-", "pi-", "e")


@pytest.mark.chain
def test_an_electron_gun_runs_with_the_electron_hypothesis(tmp_path, cache_dir):
    summary = _run_chain(["-n", "3", "--gun-particles", "4", "--gun-pdg", "e-", "e+", "-j", "1", "-q",
                          "-o", str(tmp_path / "e"), "--cache-dir", str(cache_dir), "--seed", "5"])
    assert summary["gun_species"] == ["e-", "e+"] and summary["particle_hypothesis"] == "electron"
    assert summary["sample"].startswith("e-/e+ gun")
    # the vertex fit cannot invert the brem-aware finder's covariances: no vertexing here
    assert "not invertible" in summary["seeders"]["hough"]["vertexing"]["skipped"]
    for name in ("hough", "triplet"):
        assert summary["seeders"][name]["resolved"]["efficiency"] > 0.7, name
    from acts_hough.acts.fullchain import parse_args

    with pytest.raises(SystemExit):
        parse_args(["--gun-pdg", "kaon", "-o", str(tmp_path / "x")])
    with pytest.raises(SystemExit):
        parse_args(["--ttbar", "--gun-pdg", "e-", "-o", str(tmp_path / "x")])


def test_measurement_particles_by_particle_read_the_same_map():
    """The collector reads the measurement -> particle map through its inverse, one call
    per particle (the pybind iterator cost 0.2 s of a ttbar PU200 event); the answer is
    the iteration's: every measurement, the first particle of a shared one, and the whole
    map read as before when the particles given miss some of its entries. (Python cannot
    set a barcode's fields, so every entry here is one particle: the chain tests read real
    maps.)"""
    from acts_hough.acts.convert import (
        _measurement_particles_by_particle,
        barcode_id,
        measurement_particles,
    )

    bc = acts.ActsFatrasPythonBindings.Barcode()
    mp = acts.examples.MeasurementParticlesMap()
    for i in (0, 3, 3, 7):  # measurement 3 twice (a shared cluster)
        mp.insert(i, bc)
    want = np.zeros(8, np.uint64)
    want[[0, 3, 7]] = barcode_id(bc)
    assert np.array_equal(measurement_particles(mp), want)
    assert np.array_equal(measurement_particles(mp, [bc]), want)
    assert _measurement_particles_by_particle(mp, []) is None  # entries of no particle given
    assert np.array_equal(measurement_particles(mp, []), want)
    empty = acts.examples.MeasurementParticlesMap()
    assert len(measurement_particles(empty, [bc])) == 0
