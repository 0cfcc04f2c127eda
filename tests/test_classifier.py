"""The CNN peak filter: reweighting, training end to end, ONNX export, shipped models."""

from __future__ import annotations

import numpy as np
import pytest

from acts_hough.detectors import toy
from acts_hough.edm import Particles, WindowBatch
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.hough.selection import SecondChanceConfig
from acts_hough.training.data import qpt_flat_weights

from .conftest import NEEDS_TRAIN

CONFIG = HoughConfig(detector="odd")  # the toy uses ODD ids
NO_CNN = HoughConfig(detector="odd", classifier=ClassifierConfig(model=None))  # the engine alone


def _toy_points(rng, n_mu=10, n_pu=300, n_noise=4000):
    gun = toy.particle_gun(n_mu, rng, z0_sigma=55.5)
    pu = toy.pileup_like(n_pu, rng)
    pu.particle_id += np.uint64(n_mu)
    parts = Particles(*(np.concatenate([getattr(gun, f), getattr(pu, f)])
                            for f in gun.__dataclass_fields__))
    return toy.make_event(parts, rng, n_noise=n_noise)


# ------------------------------------------------------------------ reweighting


def test_reweighting_flattens_skewed_qpt_within_each_class():
    rng = np.random.default_rng(3)
    n_true, n_fake = 20000, 60000
    # true peaks piled up at low pT (|q/pT| near 1), fakes skewed the other way
    q_true = np.clip(rng.choice([-1, 1], n_true) * (1.1 - rng.exponential(0.15, n_true)), -1.1, 1.1)
    q_fake = 1.1 * rng.uniform(-1.0, 1.0, n_fake) ** 3
    qpt = np.concatenate([q_true, q_fake])
    label = np.concatenate([np.ones(n_true, int), np.zeros(n_fake, int)])
    edges = np.linspace(-1.1, 1.1, 11)
    w = qpt_flat_weights(qpt, label, bins=edges)
    assert w.shape == qpt.shape and np.all(w > 0)
    assert w.mean() == pytest.approx(1.0, rel=1e-5)
    for c, n in ((1, n_true), (0, n_fake)):
        m = label == c
        raw = np.histogram(qpt[m], edges)[0]
        flat = np.histogram(qpt[m], edges, weights=w[m].astype(np.float64))[0]
        occupied = raw > 0
        assert raw[occupied].max() / raw[occupied].min() > 5  # the input is skewed
        assert flat[occupied].max() / flat[occupied].min() == pytest.approx(1.0, rel=1e-4)
        # each class keeps its share of the total weight (unit mean within the class)
        assert w[m].sum() == pytest.approx(n, rel=1e-4)


# --------------------------------------------------------- training end to end


@pytest.fixture(scope="module")
def toy_windows():
    from acts_hough.training.data import build_windows

    rng = np.random.default_rng(7)
    events = [_toy_points(rng).points for _ in range(3)]
    ws = build_windows({"toy": events}, CONFIG, progress=False, fake_fraction=0.5, seed=1)
    assert ws.label.sum() > 0 and (ws.label == 0).sum() > 0
    assert ws.images.dtype == np.uint8 and ws.images.shape[1:] == (32, 32)
    return ws


@pytest.mark.extra
def test_training_end_to_end_and_onnx_matches_torch(toy_windows, tmp_path):
    pytest.importorskip("torch", reason=NEEDS_TRAIN)
    pytest.importorskip("onnx", reason=NEEDS_TRAIN)
    from acts_hough.hough.classifier import OnnxPeakClassifier
    from acts_hough.training.config import TrainConfig, normalize
    from acts_hough.training.data import WindowSet
    from acts_hough.training.export import finish_model
    from acts_hough.training.models import torch_probability
    from acts_hough.training.train import train

    path = tmp_path / "toy.npz"
    toy_windows.save(path)
    ws = WindowSet.load(path)
    cfg = TrainConfig(arch="small", epochs=2, batch_size=128, progress=False, max_windows=1500,
                      val_fraction=0.34, seed=5)
    model, info = train(ws, cfg, tmp_path / "run", log=lambda *_: None)
    assert (tmp_path / "run" / "best.pt").is_file() and (tmp_path / "run" / "last.pt").is_file()
    assert info["parameters"] > 0 and len(info["history"]) >= 1
    test = ws.take(np.arange(min(len(ws), 1000)))
    card = finish_model(model, info, cfg, ws, test, tmp_path / "models", tmp_path / "run", "toy",
                        log=lambda *_: None)
    onnx_path = tmp_path / "models" / "peak_cnn_toy.onnx"
    assert onnx_path.is_file() and onnx_path.with_suffix(".json").is_file()
    assert card["onnx_check"]["max_abs_diff_vs_torch"] < 1e-5
    assert 0.0 <= card["test_auc"] <= 1.0
    assert (tmp_path / "run" / "roc_confusion_toy.png").is_file()

    # same outputs through the classifier (its own normalization from the card), any batch size
    clf = OnnxPeakClassifier(onnx_path, chunk=97)
    n = min(500, len(ws))
    img, q = normalize(ws.images[:n], ws.qpt[:n], cfg)
    feats = np.ascontiguousarray(ws.features[:n])
    assert clf.uses_features and np.any(feats != 0)  # the seeder's peak features were stored
    p_torch = torch_probability(model, img, q, feats)
    p_onnx = clf(WindowBatch(ws.images[:n].astype(np.float32), ws.qpt[:n], features=ws.features[:n]))
    np.testing.assert_allclose(p_onnx, p_torch, atol=1e-5)
    assert clf.threshold == 0.5
    with pytest.raises(ValueError, match="needs the peaks' seed features"):
        clf(WindowBatch(ws.images[:n].astype(np.float32), ws.qpt[:n]))

    # the same seed gives the same model
    model2, _ = train(ws, cfg, tmp_path / "run2", log=lambda *_: None)
    np.testing.assert_allclose(torch_probability(model2, img, q, feats), p_torch, atol=1e-6)


@pytest.mark.extra
@pytest.mark.parametrize("arch", ["nominal", "medium", "small", "fast"])
def test_architectures_export_with_dynamic_batch(arch, tmp_path):
    torch = pytest.importorskip("torch", reason=NEEDS_TRAIN)
    pytest.importorskip("onnx", reason=NEEDS_TRAIN)
    import onnxruntime as ort

    from acts_hough.hough.features import N_FEATURES
    from acts_hough.training.export import export_onnx
    from acts_hough.training.models import (
        build_model,
        input_window,
        n_parameters,
        torch_probability,
    )

    torch.manual_seed(0)
    if arch == "nominal":
        assert n_parameters(build_model(arch)) == 171_810  # the paper's "about 2e5"
    model = build_model(arch, n_features=N_FEATURES).eval()
    path = export_onnx(model, tmp_path / f"{arch}.onnx")
    sess = ort.InferenceSession(str(path), providers=["CPUExecutionProvider"])
    side = input_window(model)
    assert side == (16 if arch == "fast" else 32)  # fast takes the central crop
    rng = np.random.default_rng(0)
    for n in (1, 7):
        img = rng.uniform(0, 1, (n, 1, 32, 32)).astype(np.float32)
        crop = np.ascontiguousarray(img[:, :, (32 - side) // 2 : (32 + side) // 2, (32 - side) // 2 : (32 + side) // 2])
        q = rng.uniform(-1, 1, (n, 1)).astype(np.float32)
        f = rng.uniform(0, 1, (n, N_FEATURES)).astype(np.float32)
        p = sess.run(None, {"image": crop, "qpt": q, "features": f})[0]
        assert p.shape == (n, 2)
        # the graph on the crop equals torch on the whole window
        np.testing.assert_allclose(p[:, 1], torch_probability(model, img, q, f), atol=1e-5)


# -------------------------------------------------------------- shipped models


@pytest.mark.parametrize("name", ["nominal", "medium", "small", "fast"])
def test_shipped_models_classify_the_windows_of_an_event(name):
    from acts_hough.hough.classifier import ClassifierConfig, default_model_path, read_card

    path = default_model_path(name)
    card = read_card(path)
    # trained for the cascade, working point chosen on the validation sample
    assert card["peaks"] == "seeded" and 0.0 < card["threshold"] < 1.0
    assert card["working_point"]["threshold"] == card["threshold"]
    assert card["inputs"]["image"]["scale"] > 0 and card["test_auc"] > 0.85
    assert path.stat().st_size < 2_000_000
    rng = np.random.default_rng(11)
    # noise enough that some peaks give no seed (and so no window)
    event = _toy_points(rng, n_mu=20, n_pu=200, n_noise=8000)
    seeder = HoughSeeder(HoughConfig(detector="odd", classifier=ClassifierConfig(model=name)))
    assert seeder.classify == "seeded"
    result = seeder.run(event.points)
    peaks, windows = result.peaks, result.windows
    plain = HoughSeeder(NO_CNN).run(event.points)
    # one window per peak with a seed, the rest rejected
    np.testing.assert_array_equal(np.sort(windows.peak), np.unique(plain.seeds.peak))
    assert 0 < len(windows) < len(peaks)
    assert np.all((peaks.score >= 0) & (peaks.score <= 1))
    # kept: at or above the working point, or taken on the second chance (acts_hough.hough.selection)
    above = peaks.score[windows.peak] >= card["threshold"]
    assert np.all(peaks.kept[windows.peak][above])
    assert np.all(peaks.score[peaks.kept] >= min(card["threshold"], SecondChanceConfig().min_score))
    assert peaks.kept.sum() <= len(windows)
    # the same scores as a direct call on the windows (batched in chunks)
    np.testing.assert_allclose(seeder.classifier(windows), peaks.score[windows.peak], atol=1e-6)
    # the seeds are those of the kept peaks, best score first, the ridges' fallbacks after
    assert np.all(peaks.kept[result.seeds.peak])
    fb = result.seeds.fallback
    assert np.all(np.diff(fb.astype(int)) >= 0)
    for part in (~fb, fb):
        assert np.all(np.diff(peaks.score[result.seeds.peak[part]]) <= 0)
    # isolated muons make clean peaks: the filter keeps most of them
    assert peaks.kept.sum() > 0.5 * len(windows)


def test_default_model_is_the_fast_one_and_on_by_default():
    from acts_hough.hough.classifier import (
        ClassifierConfig,
        OnnxPeakClassifier,
        default_model_path,
        resolve_model,
    )

    assert default_model_path().name == "peak_cnn_fast.onnx"
    assert ClassifierConfig().model == "default"
    assert isinstance(HoughSeeder(HoughConfig()).classifier, OnnxPeakClassifier)
    for off in (None, "none", "None", "off"):
        assert ClassifierConfig(model=off).model is None
        assert HoughSeeder(HoughConfig(classifier=ClassifierConfig(model=off))).classifier is None
    assert resolve_model("default") == default_model_path()
    assert resolve_model("small") == default_model_path("small")


# ----------------------------------------------------------- mismatched models


@pytest.mark.extra
def test_mismatched_window_size_gives_a_clear_error(tmp_path):
    pytest.importorskip("torch", reason=NEEDS_TRAIN)
    pytest.importorskip("onnx", reason=NEEDS_TRAIN)
    from acts_hough.hough.classifier import OnnxPeakClassifier
    from acts_hough.training.export import export_onnx
    from acts_hough.training.models import build_model

    path = export_onnx(build_model("small", window=48), tmp_path / "w48.onnx", window=48)
    clf = OnnxPeakClassifier(path)
    windows = WindowBatch(np.zeros((3, 32, 32), np.float32), np.zeros(3, np.float32))
    with pytest.raises(ValueError, match=r"expects windows of shape \(N, 1, 48, 48\).*\(N, 1, 32, 32\)"):
        clf(windows)
    # a model on a smaller window sees the central crop of the seeder's windows
    path = export_onnx(build_model("small", window=16), tmp_path / "w16.onnx", window=16)
    rng = np.random.default_rng(3)
    big = rng.integers(0, 9, (5, 32, 32)).astype(np.float32)
    p_big = OnnxPeakClassifier(path)(WindowBatch(big, np.zeros(5, np.float32)))
    p_crop = OnnxPeakClassifier(path)(WindowBatch(np.ascontiguousarray(big[:, 8:24, 8:24]), np.zeros(5, np.float32)))
    np.testing.assert_array_equal(p_big, p_crop)
    with pytest.raises(ValueError, match="even number"):
        OnnxPeakClassifier(path)(WindowBatch(big[:, :31, :31], np.zeros(5, np.float32)))


@pytest.mark.extra
def test_mismatched_input_names_give_a_clear_error(tmp_path):
    torch = pytest.importorskip("torch", reason=NEEDS_TRAIN)
    pytest.importorskip("onnx", reason=NEEDS_TRAIN)
    from acts_hough.hough.classifier import OnnxPeakClassifier

    class Other(torch.nn.Module):
        def forward(self, x):
            return torch.softmax(x.flatten(1)[:, :2], dim=1)

    path = tmp_path / "other.onnx"
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(Other(), (torch.zeros(1, 1, 32, 32),), str(path), input_names=["x"],
                          output_names=["y"], dynamic_axes={"x": {0: "n"}}, dynamo=False)
    with pytest.raises(ValueError, match=r"inputs are 'x'.*expected 'image'"):
        OnnxPeakClassifier(path)


# ------------------------------------------------- the cascade and the config


def test_seeded_windows_are_those_of_the_peaks_with_a_seed():
    from acts_hough.hough.metrics import associate
    from acts_hough.training.data import build_windows

    rng = np.random.default_rng(17)
    event = _toy_points(rng, n_mu=15, n_pu=200, n_noise=3000).points
    every = build_windows({"toy": [event]}, CONFIG, progress=False)
    assert (every.label == 0).sum() == 0  # the finder's r-z test leaves no fake in this toy
    # without it, as the shipped networks saw the peaks, the cleaning has fakes to remove
    from dataclasses import replace

    from acts_hough.hough.rzcheck import RzCheckConfig

    old = replace(NO_CNN, rz=RzCheckConfig(enabled=False))
    seeded = build_windows({"toy": [event]}, old, progress=False, peaks="seeded")
    every = build_windows({"toy": [event]}, old, progress=False)
    result = HoughSeeder(old).run(event)
    with_seed = np.unique(result.seeds.peak)
    label = associate(result.peaks.offsets, result.peaks.rows, event.particle_id) != 0
    assert seeded.peak_set == "seeded" and every.peak_set == "all"
    assert 0 < len(seeded) == len(with_seed) < len(every) == len(result.peaks)
    np.testing.assert_array_equal(seeded.label, label[with_seed])
    np.testing.assert_array_equal(seeded.images, every.images[with_seed])
    np.testing.assert_array_equal(seeded.qpt, every.qpt[with_seed])
    # the seed cleaning is a filter: seeded peaks are purer than all peaks
    assert seeded.label.mean() > every.label.mean()
    with pytest.raises(ValueError, match="cannot mix"):
        type(seeded).concatenate([seeded, every])


@pytest.mark.extra
def test_balanced_weights_give_each_class_half_the_loss():
    pytest.importorskip("torch", reason=NEEDS_TRAIN)
    from acts_hough.training.config import TrainConfig
    from acts_hough.training.data import WindowSet
    from acts_hough.training.sampling import class_totals, sample_weights

    rng = np.random.default_rng(4)
    n = 5000
    label = (rng.random(n) < 0.2).astype(np.int8)
    qpt = rng.uniform(-1, 1, n).astype(np.float32)
    ws = WindowSet(np.zeros((n, 2, 2), np.uint8), qpt, label, np.zeros(n, np.int32),
                   np.zeros(n, np.int8), ["x"], np.where(label == 0, 10.0, 1.0).astype(np.float32))
    idx = np.arange(n)
    for balance, share_fake in (("balanced", 0.5), ("natural", 10 * (label == 0).sum() / ws.base_weight.sum())):
        cfg = TrainConfig(class_balance=balance)
        w = sample_weights(qpt, label, cfg, class_totals(ws, idx, balance))
        assert w.mean() == pytest.approx(1.0, rel=1e-5)
        assert w[label == 0].sum() / w.sum() == pytest.approx(share_fake, rel=1e-4)
    with pytest.raises(ValueError, match="class_balance"):
        class_totals(ws, idx, "equal")


def test_the_config_builds_the_classifier_and_auto_follows_its_card(tmp_path):
    import json
    import shutil

    from acts_hough.hough.classifier import ClassifierConfig, default_model_path

    src = default_model_path("small")
    rng = np.random.default_rng(23)
    event = _toy_points(rng, n_mu=10, n_pu=150, n_noise=2000).points
    for peaks in ("all", "seeded"):
        path = tmp_path / f"m_{peaks}.onnx"
        shutil.copy(src, path)
        card = json.loads(src.with_suffix(".json").read_text())
        card["peaks"] = peaks
        path.with_suffix(".json").write_text(json.dumps(card))
        cfg = HoughConfig(detector="odd", classifier=ClassifierConfig(model=str(path), threshold=0.3))
        seeder = HoughSeeder(cfg)
        assert seeder.classifier.threshold == 0.3 and seeder.classify == peaks
        r = seeder.run(event)
        has_seed = np.zeros(len(r.peaks), bool)
        has_seed[np.unique(HoughSeeder(NO_CNN).run(event).seeds.peak)] = True
        if peaks == "seeded":  # the cascade: only peaks with a seed are scored; the rest are rejected
            np.testing.assert_array_equal(np.sort(r.windows.peak), np.flatnonzero(has_seed))
            assert not r.peaks.kept[~has_seed].any()
        else:
            assert len(r.windows) == len(r.peaks)
        assert np.all(r.peaks.kept[r.windows.peak][r.peaks.score[r.windows.peak] >= 0.3])
    # an explicit classify overrides the card
    assert HoughSeeder(HoughConfig(detector="odd", classify="all",
                                   classifier=ClassifierConfig(model=str(path)))).classify == "all"
    assert HoughSeeder(NO_CNN).classifier is None
    with pytest.raises(ValueError, match="threshold"):
        ClassifierConfig(model="small", threshold=1.5)
    with pytest.raises(FileNotFoundError):
        HoughSeeder(HoughConfig(classifier=ClassifierConfig(model=str(tmp_path / "missing.onnx"))))


def test_working_point_is_the_highest_threshold_within_the_allowed_loss():
    from acts_hough.training.working_point import choose_working_point

    # the kept peaks shrink as the threshold grows: the efficiency only falls
    scan = {0.1: {"technical_efficiency": 0.990}, 0.2: {"technical_efficiency": 0.984},
            0.3: {"technical_efficiency": 0.981}, 0.4: {"technical_efficiency": 0.975}}
    assert choose_working_point(scan, 0.995, 0.015) == 0.3
    assert choose_working_point(scan, 0.995, 0.012) == 0.2
    with pytest.raises(ValueError, match="no threshold"):
        choose_working_point(scan, 0.999, 0.005)
