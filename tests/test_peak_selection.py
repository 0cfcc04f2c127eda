"""The classifier's inputs beyond the window (peak features) and the selection after it."""

from __future__ import annotations

import json
import math
import shutil
import warnings
from dataclasses import replace

import numpy as np
import pytest

from acts_hough.edm import Peaks, PointColumns, Seeds
from acts_hough.hough.classifier import ClassifierConfig, default_model_path
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.features import FEATURE_NAMES, SCALES, peak_features
from acts_hough.hough.plane import PlaneBinning
from acts_hough.hough.provenance import engine_signature
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.hough.selection import SecondChanceConfig, first_seeds, select_peaks

F = {name: i for i, name in enumerate(FEATURE_NAMES)}


def _peaks(offsets, n_layers, qpt, phi, plateau=None):
    n = len(offsets) - 1
    return Peaks(np.zeros(n, np.int16), np.zeros(n, np.int32), np.zeros(n, np.int32),
                 np.asarray(qpt, float), np.asarray(phi, float), np.asarray(n_layers, np.uint8),
                 np.asarray(plateau if plateau is not None else np.ones(n), np.int32),
                 np.asarray(offsets, np.int64), np.zeros(offsets[-1], np.int64),
                 np.ones(n, np.float32), np.ones(n, bool))


def _seeds(groups, peak, fallback=None):
    offsets = np.concatenate([[0], np.cumsum([len(g) for g in groups])]).astype(np.int64)
    rows = np.concatenate([np.asarray(g, np.int64) for g in groups])
    return Seeds(offsets, rows, np.asarray(peak, np.int64),
                 None if fallback is None else np.asarray(fallback, bool))


def _columns(r, z, phi, coarse=None):
    return PointColumns(r, z, phi, np.arange(len(r)), coarse)


def _binning(curvature, phi_bin_width):
    """A plane of that curvature and phi bin width, exact curves (no bins are used here)."""
    return PlaneBinning(np.zeros(2), np.zeros(1), np.zeros(1), curvature, True, phi_bin_width)


def test_peak_features_by_hand():
    # peak 0: a straight r-z line z = 20 + 0.5 r through 5 points on a curve of q/pT 0.5;
    # peak 1: three of those points and one off the line by +-3 mm (a longer seed holds them)
    curvature = 0.0003
    r = np.array([40.0, 80.0, 120.0, 160.0, 200.0, 300.0])
    z = 20.0 + 0.5 * r
    z[5] += 3.0
    qpt, phi0 = 0.5, 0.3
    phi = phi0 - np.arcsin(r * curvature * qpt)
    peaks = _peaks([0, 7, 12], n_layers=[5, 4], qpt=[qpt, qpt], phi=[phi0, phi0])
    seeds = _seeds([[0, 1, 2, 3, 4], [2, 3, 4, 5], [0, 1, 2, 3]], peak=[0, 1, 0], fallback=[0, 0, 1])
    raw = peak_features([0, 1], peaks, seeds, _columns(r, z, phi), _binning(curvature, 2 * math.pi / 7000), scaled=False)
    a, b = raw
    assert a[F["n_layers"]] == 5 and a[F["peak_points"]] == 7 and a[F["points_per_layer"]] == pytest.approx(1.4)
    assert a[F["seed_points"]] == 5 and a[F["seed_fraction"]] == 1.0
    assert a[F["seeds_of_peak"]] == 2 and b[F["seeds_of_peak"]] == 1  # own seed and a fallback
    assert a[F["z_residual_mm"]] == pytest.approx(0.0, abs=1e-4)
    assert a[F["z0_mm"]] == pytest.approx(20.0, abs=1e-4)
    assert a[F["abs_cot_theta"]] == pytest.approx(0.5, abs=1e-6)
    assert a[F["phi_residual_bins"]] == pytest.approx(0.0, abs=1e-3)  # the points lie on its curve
    assert a[F["r_inner_m"]] == pytest.approx(0.04) and a[F["r_outer_m"]] == pytest.approx(0.2)
    # least squares of 4 points, one 3 mm off: residual RMS 3 sqrt(3/4 - 3/35... ) > 0
    assert 0.5 < b[F["z_residual_mm"]] < 3.0
    # peak 0's points 2-4 are also on peak 1's (shorter) seed: shared, not in a longer one
    assert a[F["shared_fraction"]] == pytest.approx(3 / 5) and a[F["in_larger_fraction"]] == 0.0
    # peak 1's points 2-4 lie on peak 0's longer seed
    assert b[F["shared_fraction"]] == pytest.approx(3 / 4) and b[F["in_larger_fraction"]] == pytest.approx(3 / 4)
    scaled = peak_features([0, 1], peaks, seeds, _columns(r, z, phi), _binning(curvature, 2 * math.pi / 7000))
    np.testing.assert_allclose(scaled, raw / SCALES, rtol=1e-6)
    # a peak without a seed: only the bin's entries
    none = peak_features([0], peaks, _seeds([[2, 3, 4, 5]], peak=[1]), _columns(r, z, phi),
                         _binning(curvature, 1e-3), scaled=False)[0]
    assert none[F["n_layers"]] == 5 and none[F["seed_points"]] == 0 and none[F["z0_mm"]] == 0


def test_first_seeds_prefer_the_peaks_own_seed():
    seeds = _seeds([[0], [1], [2], [3]], peak=[0, 0, 1, 2], fallback=[1, 0, 1, 1])
    np.testing.assert_array_equal(first_seeds(seeds, 4), [1, 2, 3, -1])


def test_second_chance_keeps_unclaimed_peaks_best_first():
    # peak 0 is kept; 1 shares its points; 2 and 3 overlap each other, 3 scores higher;
    # 4 is alone but scores below the floor; 5 is alone
    seeds = _seeds([[0, 1, 2, 3], [2, 3, 4, 5], [10, 11, 12, 13], [12, 13, 14, 15], [20, 21, 22, 23],
                    [30, 31, 32, 33]], peak=[0, 1, 2, 3, 4, 5])
    score = np.array([0.9, 0.3, 0.2, 0.25, 0.01, 0.1], np.float32)
    strict = SecondChanceConfig(max_shared=0.0)
    kept = select_peaks(score, 0.5, seeds, 40, strict)
    np.testing.assert_array_equal(kept, [True, False, False, True, False, True])
    np.testing.assert_array_equal(select_peaks(score, 0.5, seeds, 40, SecondChanceConfig(min_score=None)),
                                  score >= 0.5)
    # half of its points may be claimed: peak 1 (2 of 4) and peak 2 (2 of 4 after 3) come back
    loose = select_peaks(score, 0.5, seeds, 40)  # the default: half may be claimed
    assert SecondChanceConfig().max_shared == 0.5
    np.testing.assert_array_equal(loose, [True, True, True, True, False, True])
    with pytest.raises(ValueError, match="max_shared"):
        SecondChanceConfig(max_shared=1.0)
    with pytest.raises(ValueError, match="min_score"):
        SecondChanceConfig(min_score=2.0)


def test_a_model_from_another_peak_finder_gets_a_warning(tmp_path):
    src = default_model_path()
    path = tmp_path / "m.onnx"
    shutil.copy(src, path)
    card = json.loads(src.with_suffix(".json").read_text())
    card["engine"] = engine_signature(HoughConfig())
    path.with_suffix(".json").write_text(json.dumps(card))
    cfg = HoughConfig(classifier=ClassifierConfig(model=str(path)))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        HoughSeeder(cfg)  # the same engine: silent
    # the field is no engine setting, but the network was trained at 2 T (its card's trained_on)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        HoughSeeder(cfg.with_field(3.0))
    assert [str(w.message) for w in caught if "another peak finder" in str(w.message)] == []
    assert any("not trained here (field 3 T, trained at 2 T)" in str(w.message) for w in caught)
    other = replace(cfg, seeds=replace(cfg.seeds, theta_tolerance=0.002))
    with pytest.warns(UserWarning, match=r"another peak finder or cleaning \(seeds.theta_tolerance: 0.0015 -> 0.002\)"):
        HoughSeeder(other)
    del card["engine"]
    path.with_suffix(".json").write_text(json.dumps(card))
    with pytest.warns(UserWarning, match="does not say which peak finder"):
        HoughSeeder(cfg)


def test_the_shipped_models_were_made_by_this_engine():
    from acts_hough.hough.classifier import MODEL_NAMES, read_card

    for name in MODEL_NAMES:
        card = read_card(default_model_path(name))
        assert card["engine"] == engine_signature(HoughConfig()), name
        assert card["inputs"]["features"]["names"] == list(FEATURE_NAMES), name


def test_strips_at_their_centre_stay_out_of_the_rz_line():
    r = np.array([40.0, 80.0, 120.0, 160.0, 600.0])
    z = 20.0 + 0.5 * r
    z[4] += 40.0  # a long strip kept at its module centre
    peaks = _peaks([0, 5], n_layers=[5], qpt=[0.0], phi=[0.0])
    seeds = _seeds([[0, 1, 2, 3, 4]], peak=[0])
    phi = np.zeros(5)
    binning = _binning(0.0003, 1e-3)
    loose = peak_features([0], peaks, seeds, _columns(r, z, phi), binning, scaled=False)[0]
    exact = peak_features([0], peaks, seeds, _columns(r, z, phi, np.array([0, 0, 0, 0, 1], bool)), binning,
                          scaled=False)[0]
    assert loose[F["z_residual_mm"]] > 2
    assert exact[F["z_residual_mm"]] == pytest.approx(0.0, abs=1e-4)
    assert exact[F["z0_mm"]] == pytest.approx(20.0, abs=1e-4)
