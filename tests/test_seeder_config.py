"""One path from every command's options to the engine's HoughConfig
(acts_hough.seeder_config): the order of precedence, and every --set key reaching the
engine of every command (chain, process, show, the benchmarks, addHoughSeeding)."""

from __future__ import annotations

import contextlib
import json
import sys
import warnings
from dataclasses import replace

import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.hough.classifier import ModelNotFound, default_model_path, resolve_model
from acts_hough.hough.config import _leaf_options
from acts_hough.seeder_config import (
    build_config,
    config_dict,
    config_from_dict,
    named_options,
    resolved,
)

from .conftest import EVENT_DISPLAY, REPO

SHARD = EVENT_DISPLAY / "event_0.json"

#: a value for every option of HoughConfig, none its default, all of them valid
#: together (one engine per command takes them all); the field within 1% of the
#: chain's 2 T, which the chain requires
SET_VALUES = {
    "detector": "generic",
    "slices.centres": [-2.5, -2.0, -1.5, -1.0, -0.6, -0.3, 0.0, 0.3, 0.6, 1.0, 1.5, 2.0, 2.5],
    "slices.half_width": 0.25,
    "slices.z0_max_mm": 175.0,
    "slices.excluded_pixel_barrel_layers": 2,
    "accumulator.n_phi": 6000,
    "accumulator.n_qpt": 192,
    "accumulator.qpt_max": 1.0,
    "accumulator.qpt_fine_max": 0.04,
    "accumulator.n_qpt_fine": 32,
    "accumulator.bfield_tesla": 2.01,
    "accumulator.exact": False,
    "accumulator.phi_extension": 1,
    "accumulator.line_mode": "centre",
    "peaks.threshold": 6,
    "peaks.plateau_clustering": False,
    "peaks.neighbourhood": 2,
    "peaks.slice_thresholds": "detector",
    "rz.enabled": False,
    "rz.z0_bins": 16,
    "rz.cot_bin": 0.03,
    "rz.tolerance_mm": 2.5,
    "rz.coarse_tolerance_mm": 50.0,
    "rz.min_layers": 5,
    "rz.coarse_factor": 2,
    "rz.z0_margin_mm": 1.0,
    "rz.eta_margin": 0.3,
    "ridges.enabled": False,
    "ridges.qpt_window": 0.08,
    "ridges.phi_bins": 10,
    "ridges.min_shared": 0.8,
    "ridges.overlap": "union",
    "overlaps.enabled": True,
    "overlaps.max_slice_distance": 2,
    "overlaps.qpt_window": 0.08,
    "overlaps.phi_bins": 10,
    "overlaps.cot_tolerance": 0.03,
    "overlaps.z0_tolerance_mm": 20.0,
    "overlaps.min_shared": 0.5,
    "overlaps.eta_margin": 0.1,
    "overlaps.within_slice": False,
    "overlaps.min_purity": 0.6,
    "overlaps.min_on_line": 0.5,
    "overlaps.purer_by": 0.2,
    "overlaps.line_tolerance_mm": 4.0,
    "overlaps.coarse_tolerance_mm": 60.0,
    "windows.size": 32 + 8,
    "seeds.one_per_layer": False,
    "seeds.clean_cot_theta": False,
    "seeds.theta_tolerance": 0.002,
    "seeds.scattering_tolerance": 0.001,
    "seeds.coarse_z_mm": 40.0,
    "seeds.coarse_r_mm": 30.0,
    "seeds.position_uncertainty_mm": 1.5,
    "seeds.min_points": 5,
    "seeds.max_points": 200,
    "seeds.max_peak_points": 400,
    "keep_windows": True,
    "classifier.model": "small",
    "classifier.threshold": 0.4,
    "classifier.n_threads": 2,
    "classifier.chunk": 512,
    "classifier.second_chance.min_score": 0.1,
    "classifier.second_chance.max_shared": 0.4,
    "classifier.force": True,
    "classify": "all",
    "n_threads": 2,
    "max_event_points": 500_000,
}


def _set_options():
    return [arg for key, value in SET_VALUES.items() for arg in ("--set", f"{key}={json.dumps(value)}")]


def _expected(key):
    value = SET_VALUES[key]
    if key == "classifier.model":
        return str(resolve_model(value))
    return tuple(value) if isinstance(value, list) else value


def _value(config, key):
    for name, value in _leaf_options(config):
        if name == key:
            return value
    raise KeyError(key)


def _assert_every_key(config):
    wrong = {k: (_value(config, k), _expected(k)) for k in SET_VALUES if _value(config, k) != _expected(k)}
    assert not wrong, f"options the engine did not get: {wrong}"


@contextlib.contextmanager
def _warned():
    """The engine's warning for a model trained with other options (SET_VALUES changes
    them; its classifier.force runs the network on the Generic detector, which says so)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*forced to run where it was not trained")
        with pytest.warns(UserWarning, match="trained on windows of another peak finder"):
            yield


def _args(command, *argv):
    from acts_hough.cli import build_parser

    return build_parser([command]).parse_args([command, *map(str, argv)])


def test_every_option_has_a_value_that_is_not_its_default():
    defaults = dict(_leaf_options(HoughConfig()))
    assert set(SET_VALUES) == set(defaults), "SET_VALUES must name every option of HoughConfig"
    same = [k for k in SET_VALUES if _expected(k) == defaults[k]]
    assert not same, f"values equal to the default cannot show that the option arrived: {same}"


# ------------------------------------------------------------ every key, every command


def test_process_engine_gets_every_set_key(tmp_path):
    from acts_hough.dataset.event import cached_seeder
    from acts_hough.dataset.process import options_of

    options = options_of(_args("process", SHARD, "-o", tmp_path, *_set_options()))
    with _warned():
        _assert_every_key(cached_seeder(options).config)


def test_show_engine_gets_every_set_key(tmp_path):
    from acts_hough.show.scene import build_scene
    from acts_hough.show.source import open_event

    args = _args("show", SHARD, "-o", tmp_path, *_set_options())
    inp = open_event(args.source, preset_name=args.preset, named=named_options(args), settings=args.settings)
    with _warned():
        seeder = build_scene(inp).seeder
    _assert_every_key(replace(seeder.config, keep_windows=True))  # the scene's seeder keeps them anyway
    assert inp.config.keep_windows


def test_peak_levers_engine_gets_every_set_key():
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import peak_levers
    finally:
        sys.path.remove(str(REPO / "benchmarks"))
    settings = [f"{k}={json.dumps(v)}" for k, v in SET_VALUES.items()]
    with _warned():
        _assert_every_key(HoughSeeder(peak_levers.lever_config(settings, "odd", 3.0)).config)


@pytest.mark.acts
def test_chain_engine_gets_every_set_key(tmp_path, odd_setup):
    from acts_hough.acts.algorithm import HoughSeedingAlgorithm
    from acts_hough.acts.fullchain import check_args, hough_config
    from acts_hough.acts.record import HoughRunRecord

    args = _args("chain", "-o", tmp_path, "--seeding", "hough", *_set_options())
    assert check_args(args) is None
    record = HoughRunRecord()  # what summary.json records
    # what addHoughSeeding adds to the chain's Sequencer with the chain's config
    with _warned():
        alg = HoughSeedingAlgorithm(config=hough_config(args, odd_setup), record=record)
    _assert_every_key(alg.seeder.config)
    assert record.seeder.config == alg.seeder.config


# ------------------------------------------------------------ precedence


def test_precedence_is_defaults_detector_preset_named_set():
    field = "accumulator.bfield_tesla"
    steps = dict(detector=("generic", 2.5), preset_name="colliderml", named={"bfield": 3.5},
                 settings=[f"{field}=4.0"])
    assert build_config(**steps).accumulator.bfield_tesla == 4.0
    assert build_config(**{**steps, "settings": ()}).accumulator.bfield_tesla == 3.5
    assert build_config(**{**steps, "settings": (), "named": {}}).accumulator.bfield_tesla == 3.0
    only_detector = build_config(detector=("generic", 2.5))
    assert only_detector.accumulator.bfield_tesla == 2.5 and only_detector.detector == "generic"
    assert build_config() == resolved(HoughConfig())
    # the preset's detector (ODD ids) over the detector's; a named --detector over both
    assert build_config(detector=("generic", 2.5), preset_name="colliderml").detector == "odd"
    assert build_config(preset_name="colliderml", named={"detector": "generic"}).detector == "generic"
    # --set over a named option, whatever their order on the command line
    assert build_config(named={"model": "small"}, settings=['classifier.model="nominal"']).classifier.model \
        == str(default_model_path("nominal"))


def test_process_and_show_precedence(tmp_path):
    from acts_hough.dataset.process import options_of
    from acts_hough.show.source import open_event

    def fields(command, *argv):
        args = _args(command, SHARD, "-o", tmp_path, *argv)
        if command == "process":
            return options_of(args).config.accumulator.bfield_tesla
        named = named_options(args)
        return open_event(SHARD, preset_name=args.preset, named=named, settings=args.settings).config \
            .accumulator.bfield_tesla

    for command in ("process", "show"):
        assert fields(command, "--preset", "none") == 2.0  # the defaults
        assert fields(command) == 3.0  # the colliderml preset
        assert fields(command, "--bfield", "2.5") == 2.5
        assert fields(command, "--set", "accumulator.bfield_tesla=4", "--bfield", "2.5") == 4.0


@pytest.mark.acts
def test_chain_precedence(tmp_path, odd_setup):
    from acts_hough.acts.detector import OptionError
    from acts_hough.acts.fullchain import hough_config

    def config(*argv):
        return hough_config(_args("chain", "-o", tmp_path, *argv), odd_setup)

    assert config().accumulator.bfield_tesla == odd_setup.bfieldT and config().detector == odd_setup.profile
    assert config().classifier.model == str(default_model_path())
    assert config("--model", "small").classifier.model == str(default_model_path("small"))
    assert config("--model", "small", "--set", 'classifier.model="nominal"').classifier.model \
        == str(default_model_path("nominal"))
    assert config("--cnn-threshold", "0.3").classifier.threshold == 0.3
    assert config("--cnn-threshold", "0.3", "--set", "classifier.threshold=0.4").classifier.threshold == 0.4
    assert config("--set", "accumulator.bfield_tesla=2.01").accumulator.bfield_tesla == 2.01
    with pytest.raises(OptionError, match="the seeder's field must be the chain's"):
        config("--set", "accumulator.bfield_tesla=3.0")
    assert hough_config(_args("chain", "-o", tmp_path, "--seeding", "triplet"), odd_setup) is None


# ------------------------------------------------------------ the model, the record


def test_none_and_default_mean_one_thing_each():
    for off in (None, "none", "None", "off", " OFF "):
        assert resolve_model(off) is None
        assert build_config(named={"model": off}).classifier.model is None
    assert resolve_model("default") == default_model_path()
    assert HoughSeeder(HoughConfig()).classifier.path == default_model_path()  # the default config's
    with pytest.raises(ModelNotFound, match="--model: no such file"):
        build_config(named={"model": "no/such.onnx"})
    with pytest.raises(ValueError, match="no network"):
        from acts_hough.hough.classifier import OnnxPeakClassifier

        OnnxPeakClassifier(None)


def test_config_dict_round_trip_is_json_and_nested():
    config = build_config(preset_name="colliderml", settings=[f"{k}={json.dumps(v)}" for k, v in SET_VALUES.items()])
    recorded = json.loads(json.dumps(config_dict(config)))
    assert recorded["accumulator"]["bfield_tesla"] == 2.01
    assert recorded["classifier"]["second_chance"]["max_shared"] == 0.4
    assert config_from_dict(recorded) == config
    with pytest.raises(ValueError, match="no field"):
        config_from_dict({"accumulator": {"nope": 1}})


def test_process_summary_records_the_config_the_engine_ran_with(tmp_path):
    from acts_hough.cli import main

    out = tmp_path / "out"
    assert main(["process", str(SHARD), "-o", str(out), "-q", "-j", "1", "--bfield", "2.5", "--model", "none",
                 "--set", "peaks.threshold=6"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    recorded = summary["hough_config"]
    assert recorded["accumulator"]["bfield_tesla"] == 2.5 and recorded["peaks"]["threshold"] == 6
    assert recorded["classifier"]["model"] is None and recorded["seeds"]["coarse_z_mm"] == 54.0  # the preset's
    assert config_from_dict(recorded) == build_config(preset_name="colliderml", named={"bfield": 2.5, "model": "none"},
                                                      settings=["peaks.threshold=6"])


def test_chain_summary_records_the_config_the_engine_ran_with():
    """The committed chain run (tests/data/chain_runs, made by the chain)."""
    summary = json.loads((REPO / "tests" / "data" / "chain_runs" / "ttbar" / "summary.json").read_text())
    config = resolved(config_from_dict(summary["hough_config"]))
    assert config.accumulator.bfield_tesla == summary["field_T"]
    assert config.classifier.model == str(default_model_path())  # written as its name, "fast"
    assert config == build_config(detector=("odd", summary["field_T"]))  # the chain's defaults
