"""Bad input and broken models against the engine and the classifier (issue 17).

Each test names the fault it reproduces; before the fixes each of them either
crashed, gave garbage with exit code 0, or raised an error that did not say what
was wrong.
"""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import warnings

import numpy as np
import pytest

from acts_hough.detectors import toy
from acts_hough.edm import SpacePoints, WindowBatch
from acts_hough.hough.classifier import ClassifierConfig, OnnxPeakClassifier, default_model_path
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.seeder import HoughSeeder

from .conftest import DATA, NEEDS_TRAIN

BROKEN = DATA / "broken_models"


def _windows(n=5):
    rng = np.random.default_rng(2)
    return WindowBatch(rng.integers(0, 8, (n, 32, 32)).astype(np.float32),
                       rng.uniform(-1, 1, n).astype(np.float32))


def _model_copy(tmp_path, name, card=None):
    """A copy of a broken model with a card (the shipped small one's, edited)."""
    path = tmp_path / f"{name}.onnx"
    shutil.copy(BROKEN / f"{name}.onnx", path)
    if card is not None:
        path.with_suffix(".json").write_text(card if isinstance(card, str) else json.dumps(card))
    return path


# ------------------------------------------------------------ the classifier


@pytest.mark.parametrize("chunk", [0, -5, 2.5])
def test_a_chunk_below_one_is_refused_not_turned_into_scores(chunk):
    with pytest.raises(ValueError, match="chunk must be an integer >= 1"):
        ClassifierConfig(model="small", chunk=chunk)
    with pytest.raises(ValueError, match="chunk must be an integer >= 1"):
        OnnxPeakClassifier("small", chunk=chunk)


@pytest.mark.parametrize("name, message", [
    ("constant_1x2", r"output of shape \(1, 2\) for 2 windows"),
    ("one_column", r"output of shape \(2, 1\) for 2 windows"),
    ("nan_output", "NaN or infinite outputs for 2 of 2 windows"),
    ("logits", r"span \[-3, 5\].*logits"),
])
def test_a_model_output_that_is_not_n_probabilities_is_an_error_at_start_up(name, message):
    """Issue 28: the start-up check runs the model on a test batch, so such a model
    stops the run there (exit 2) instead of failing every event."""
    with pytest.raises(ValueError, match=rf"{name}\.onnx: on a test batch of 2 windows, .*{message}"):
        OnnxPeakClassifier(BROKEN / f"{name}.onnx")


@pytest.mark.parametrize("name, message", [
    ("float64_image", r"input 'image' is tensor\(double\), expected"),
    ("qpt_rank3", r"input 'qpt' has shape \('N', 1, 1\), expected"),
    ("extra_input", r"the model's inputs are .*'mask'.*, expected"),
])
def test_a_model_whose_inputs_are_not_what_the_seeder_feeds_is_refused_at_start_up(name, message):
    with pytest.raises(ValueError, match=rf"{name}\.onnx: {message}"):
        OnnxPeakClassifier(BROKEN / f"{name}.onnx")


def test_a_good_model_gives_its_probability():
    np.testing.assert_allclose(OnnxPeakClassifier(BROKEN / "good.onnx")(_windows()), 0.75)


@pytest.mark.parametrize("threshold", [1.5, -0.1, float("nan")])
def test_a_threshold_outside_zero_one_is_refused(threshold, tmp_path):
    with pytest.raises(ValueError, match=r"threshold must lie in \[0, 1\]"):
        OnnxPeakClassifier("small", threshold=threshold)
    path = _model_copy(tmp_path, "good", {"threshold": threshold})
    with pytest.raises(ValueError, match=rf"threshold of {path.with_suffix('.json')} must lie in \[0, 1\]"):
        OnnxPeakClassifier(path)


@pytest.mark.parametrize("card, message", [
    ("{not json", "is not valid JSON"),
    ('[1, 2]', "must hold a JSON object"),
    ('{"threshold": "abc"}', "must be a number in"),
    ('{"inputs": {"image": {"scale": "big"}}}', r"inputs\.image\.scale must be a finite number"),
    # issue 28: each gave an AttributeError or TypeError, in every event
    ('{"engine": "v2"}', "engine must be a JSON object, got 'v2'"),
    ('{"engine": {"peaks": 5}}', "engine.peaks must be a JSON object, got 5"),
    ('{"inputs": {"features": []}}', r"inputs\.features must be a JSON object, got \[\]"),
    ('{"inputs": {"features": {"names": 5}}}', r"inputs\.features\.names must be a list of feature names"),
    ('{"inputs": []}', r"inputs must be a JSON object"),
    ('{"peaks": "some"}', "peaks must be 'all' or 'seeded'"),
])
def test_a_broken_card_gives_an_error_naming_the_card(card, message, tmp_path):
    path = _model_copy(tmp_path, "good", card)
    with pytest.raises(ValueError, match=message) as info:
        OnnxPeakClassifier(path)
    assert str(path.with_suffix(".json")) in str(info.value) or "threshold" in str(info.value)
    assert path.stem in str(info.value)


@pytest.mark.parametrize("damage", ["truncated", "garbage", "empty"])
def test_a_corrupt_model_file_is_named_in_a_plain_error(damage, tmp_path):
    src = default_model_path("small").read_bytes()
    data = {"truncated": src[: len(src) // 3], "garbage": b"\x00not an onnx model" * 50, "empty": b""}[damage]
    path = tmp_path / "broken.onnx"
    path.write_bytes(data)
    with pytest.raises(ValueError, match=r"broken\.onnx: not a loadable ONNX model"):
        OnnxPeakClassifier(path)


def test_the_seeder_refuses_scores_outside_zero_one_from_any_classifier():
    class Logits:
        threshold = 0.5

        def __call__(self, windows):
            return np.full(len(windows), 3.0)

    event = toy.make_event(toy.particle_gun(3, np.random.default_rng(1)), np.random.default_rng(2))
    with pytest.raises(ValueError, match=r"NaN or outside \[0, 1\]"):
        HoughSeeder(HoughConfig(), classifier=Logits()).run(event.points)


# ------------------------------------------------------------- the options


@pytest.mark.parametrize("section, field, value, message", [
    ("seeds", "theta_tolerance", float("nan"), "seeds.theta_tolerance must be a finite number"),
    ("accumulator", "qpt_max", float("inf"), "accumulator.qpt_max must be a finite number"),
    ("ridges", "qpt_window", float("nan"), "ridges.qpt_window must be a finite number"),
    ("rz", "z0_margin_mm", -1.0, "rz.z0_margin_mm must be >= 0"),
    ("windows", "size", 100000, "windows.size must be <= 256"),
])
def test_every_option_is_checked_for_finiteness_and_range_in_the_config(section, field, value, message):
    """One check over every section's fields (issue 28): the Python API as --set."""
    from dataclasses import replace

    with pytest.raises(ValueError, match=message):
        replace(HoughConfig(), **{section: replace(getattr(HoughConfig(), section), **{field: value})})


def test_thread_counts_are_bounded():
    with pytest.raises(ValueError, match="n_threads must be at most 256"):
        HoughConfig(n_threads=5000)
    with pytest.raises(ValueError, match="classifier n_threads must be at most 256"):
        ClassifierConfig(n_threads=100000)


@pytest.mark.parametrize("argv, message", [
    (["--phi-range", "nan", "1"], "--phi-range: must be a finite number, got nan"),
    (["--qpt-range", "1", "0"], "--qpt-range: need MIN < MAX, got 1 0"),
    (["--bfield", "inf"], "--bfield: must be a finite number"),
])
def test_show_refuses_ranges_and_fields_that_are_not_finite(argv, message, tmp_path, capsys):
    from acts_hough.cli import main

    from .conftest import EVENT_DISPLAY

    try:
        rc = main(["show", str(EVENT_DISPLAY / "event_1.json"), "-o", str(tmp_path / "show"), *argv])
    except SystemExit as e:  # argparse's
        rc = e.code
    assert rc == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "show").exists()


# ------------------------------------------------------------- the seed stage


def test_a_pair_direction_on_a_histogram_bin_edge_makes_a_seed_not_a_division_by_zero():
    r = np.array([260.0, 360, 500, 660, 820, 1020])
    points = SpacePoints(r, 0 * r, -1e-17 * r, [24, 24, 24, 24, 29, 29], [2, 4, 6, 8, 2, 4])
    result = HoughSeeder(HoughConfig()).run(points)
    assert len(result.seeds) >= 1
    assert set(result.seeds.rows.tolist()) <= set(range(6))


def test_the_seed_scratch_memory_is_bounded_for_a_hot_spot():
    """One helix with every hit repeated 1,500 times: before, 2.4 GB of pair scratch."""
    rng = np.random.default_rng(5)
    event = toy.make_event(toy.particle_gun(1, rng), rng)
    p = event.points
    rep = np.repeat(np.arange(len(p)), 1500)
    hot = p.take(rep)
    config = HoughConfig(classifier=ClassifierConfig(model=None))  # the engine alone
    with pytest.warns(UserWarning, match=r"more than 512 points.*no seed"):
        result = HoughSeeder(config).run(hot)
    assert len(result.peaks) >= 1 and len(result.seeds) == 0
    # a cap large enough keeps the seed: the bound is the config's choice
    from dataclasses import replace

    big = replace(config, seeds=replace(config.seeds, max_peak_points=20000))
    small = p.take(np.repeat(np.arange(len(p)), 3))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert len(HoughSeeder(big).run(small).seeds) >= 1


# -------------------------------------------------------- space-point keys


@pytest.mark.parametrize("volume, layer, message", [
    (24, 65536 + 2, r"'layer_id' out of range \[0, 65535\]: 65538"),
    (2**32 + 24, 2, r"'volume_id' out of range \[0, 65535\]: 4294967320"),
    (24, -2, r"'layer_id' out of range \[0, 65535\]: -2"),
])
def test_layer_keys_out_of_range_are_refused_not_aliased(volume, layer, message):
    v = np.array([24, volume], np.int64)
    lay = np.array([2, layer], np.int64)
    with pytest.raises(ValueError, match=message):
        SpacePoints(np.ones(2), np.ones(2), np.ones(2), v, lay)


def test_layer_key_refuses_ids_that_would_alias():
    from acts_hough.edm import layer_key

    assert layer_key(24, 2) == (24 << 16) | 2
    with pytest.raises(ValueError, match="layer_id"):
        layer_key(24, 65536 + 2)


def test_a_point_on_the_beam_axis_breaks_nothing():
    """Found by the property suite: r = 0 divided by zero in the r-z test."""
    r = np.array([260.0, 360, 500, 660, 820, 1020])
    track = SpacePoints(r, 0 * r + 1e-3, 0.1 * r, [24, 24, 24, 24, 29, 29], [2, 4, 6, 8, 2, 4])
    axis = SpacePoints(np.append(r, 0.0), np.append(0 * r + 1e-3, 0.0), np.append(0.1 * r, 0.0),
                       [24, 24, 24, 24, 29, 29, 24], [2, 4, 6, 8, 2, 4, 2])
    seeder = HoughSeeder(HoughConfig())
    with_axis, without = seeder.run(axis), seeder.run(track)
    assert len(without.seeds) >= 1
    np.testing.assert_array_equal(with_axis.seeds.rows, without.seeds.rows)


# ------------------------------------------------------------- the install


def _read_only_copy(package, dest):
    """A copy of the package where numba can keep no cache beside the modules: each
    folder's ``__pycache__`` is a file (which stops root too), and nothing is writable."""
    shutil.copytree(package, dest, ignore=shutil.ignore_patterns("__pycache__"))
    for folder in [dest, *(p for p in dest.rglob("*") if p.is_dir())]:
        (folder / "__pycache__").write_text("")
    for p in [dest, *dest.rglob("*")]:
        p.chmod(0o555 if p.is_dir() else 0o444)


def test_a_read_only_install_without_a_writable_home_imports_with_a_cache_in_tmp(tmp_path):
    """Issue 28: "cannot cache function '_second_chance_kernel': no locator available"
    on import, the usual CVMFS, container and grid set-up."""
    import subprocess
    import sys

    import acts_hough

    site = tmp_path / "site"
    _read_only_copy(pathlib.Path(acts_hough.__file__).parent, site / "acts_hough")
    (tmp_path / "tmp").mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "XDG_"))}
    env.update(PYTHONPATH=str(site), HOME="/dev/null/home", TMPDIR=str(tmp_path / "tmp"))
    # the import defines every cached kernel, which is where numba looks for a cache
    # folder (a compile would take seconds more, and is numba's business once it has one)
    code = "import numba, acts_hough.hough.seeder as s; print(s.__file__, numba.config.CACHE_DIR)"
    try:
        res = subprocess.run([sys.executable, "-c", code], env=env, cwd=tmp_path, capture_output=True,
                             text=True, timeout=300)
    finally:
        for p in [site, *site.rglob("*")]:
            p.chmod(0o755 if p.is_dir() else 0o644)
    assert res.returncode == 0, res.stderr
    module, cache = res.stdout.split()
    assert module.startswith(str(site)) and cache.startswith(str(tmp_path / "tmp"))
    assert pathlib.Path(cache).is_dir() and pathlib.Path(cache).stat().st_mode & 0o077 == 0  # private


# ------------------------------------------------------------- checkpoints


class _Payload:
    """Pickles to a call that leaves a marker file: what a crafted checkpoint runs."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


@pytest.mark.extra
def test_a_crafted_checkpoint_is_refused_not_run(tmp_path):
    torch = pytest.importorskip("torch", reason=NEEDS_TRAIN)
    from acts_hough.training.config import TrainConfig
    from acts_hough.training.data import WindowSet
    from acts_hough.training.train import load_checkpoint, train

    marker = tmp_path / "ran"
    evil = tmp_path / "evil.pt"
    torch.save({"model": _Payload(marker)}, evil)
    with pytest.raises(ValueError, match=r"evil\.pt: not a loadable training checkpoint"):
        load_checkpoint(evil)
    rng = np.random.default_rng(1)
    n = 64
    label = (np.arange(n) % 2).astype(np.int8)
    ws = WindowSet(rng.integers(0, 5, (n, 32, 32)).astype(np.uint8), rng.uniform(-1, 1, n).astype(np.float32),
                   label, np.arange(n, dtype=np.int32) % 8, np.zeros(n, np.int8), ["x"], np.ones(n, np.float32))
    with pytest.raises(ValueError, match="not a loadable training checkpoint"):
        train(ws, TrainConfig(arch="small", epochs=1, progress=False), tmp_path / "run", init=evil,
              log=lambda *_: None)
    assert not marker.exists()
    # a real checkpoint of the training still loads
    model, _ = train(ws, TrainConfig(arch="small", epochs=1, progress=False), tmp_path / "ok", log=lambda *_: None)
    assert set(load_checkpoint(tmp_path / "ok" / "best.pt")["model"]) == set(model.state_dict())
    model2, _ = train(ws, TrainConfig(arch="small", epochs=2, progress=False), tmp_path / "ok", resume=True,
                      log=lambda *_: None)
