"""The peak finder's r-z test, ridge merging and per-slice thresholds."""

import math

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors import GENERIC, ODD
from acts_hough.detectors.odd.profile import ODD_SLICE_THRESHOLDS
from acts_hough.detectors.toy import make_event
from acts_hough.edm import Particles, PeakPoints, PointColumns
from acts_hough.hough.metrics import associate
from acts_hough.hough.plane import qpt_bin_edges
from acts_hough.hough.plateaux import PeakFinderConfig
from acts_hough.hough.ridges import RidgeMergeConfig, merge_ridges
from acts_hough.hough.rzcheck import RzCheckConfig, _rz_kernel, rz_cells, rz_consistent, rz_layers

from .conftest import other_engine_warning

EDGES = qpt_bin_edges()

# ------------------------------------------------------------------ r-z test

R = np.array([260.0, 360.0, 500.0, 660.0, 820.0, 1020.0])
LAYER = np.arange(6)


def _line(z0, cot):
    return z0 + cot * R


def _rz(z, qpt=1e-9, eta_range=(-0.23, 0.23), threshold=6, **cfg):
    offsets = np.array([0, len(z)])
    rows = np.arange(len(z))
    return rz_layers(_peak(offsets, rows, qpt), _columns(R[: len(z)], z, LAYER[: len(z)]), eta_range, 150.0,
                     3.0e-4, threshold, RzCheckConfig(**cfg))[0]


def _peak(offsets, rows, qpt):
    return PeakPoints(offsets, rows, np.full(len(offsets) - 1, qpt), np.zeros(len(offsets) - 1))


def _columns(r, z, layer, coarse=None):
    return PointColumns(r, z, np.zeros(len(r)), layer, coarse)


@pytest.mark.parametrize("z0", [-149.0, -37.0, 0.0, 12.5, 149.0])
@pytest.mark.parametrize("cot", [-0.2, 0.0, 0.21])
def test_points_on_a_line_from_the_luminous_region_all_line_up(z0, cot):
    assert _rz(_line(z0, cot)) == 6


def test_a_point_off_the_line_is_not_counted_and_tolerance_brings_it_back():
    z = _line(20.0, 0.1)
    z[3] += 100.0  # 100 mm off at r = 660 mm (the cells let ~40 mm through there)
    assert _rz(z) == 5
    assert _rz(z, tolerance_mm=60.0) == 6


def test_a_vertex_outside_the_luminous_region_fails():
    # every pair gives z0 = 400 mm: no vertex within +-150 mm (+ tolerance) fits all six
    assert _rz(_line(400.0, 0.05)) < 6


def test_the_line_must_point_into_the_slice():
    z = _line(0.0, math.sinh(1.0))  # eta = 1, far from the central slice (+- 0.23, margin 0.25)
    assert _rz(z) < 6
    assert _rz(z, eta_range=(0.77, 1.23)) == 6


def test_curvature_uses_the_arc_length():
    # a 1 GeV track at 2 T: z is linear in s, not in r
    qpt, a = 1.0, 3.0e-4
    s = np.arcsin(R * a * qpt) / (a * qpt)
    z = 10.0 + 0.15 * s
    assert _rz(z, qpt=qpt) == 6


@pytest.mark.parametrize("curvature", [3.0e-4, 1.2e-3])  # 2 T, and 8 T where r A q/pT reaches 1
def test_the_coarse_passes_stop_only_peaks_the_exact_pass_stops(rng, curvature):
    # peaks of 4-9 points near one r-z line, from near and far vertices, some strips
    # coarse in z, at every q/pT: the coarse passes (their cells drawn once per point
    # and q/pT band) must give each peak that passes the fine pass alone its count
    n_peaks, n_points = 400, 3000
    r = rng.uniform(30.0, 1100.0, n_points)
    layer = rng.integers(0, 12, n_points)
    coarse = (rng.random(n_points) < 0.2).astype(np.uint8)
    z0 = rng.uniform(-220.0, 220.0, n_points // 8).repeat(8)[:n_points]
    cot = rng.uniform(-0.7, 0.7, n_points // 8).repeat(8)[:n_points]
    z = z0 + cot * r + rng.normal(0.0, 4.0, n_points) + 40.0 * coarse * rng.normal(size=n_points)
    sizes = rng.integers(4, 10, n_peaks)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    start = rng.integers(0, n_points - 10, n_peaks)
    rows = np.concatenate([np.sort(start[k] + rng.permutation(10)[: sizes[k]]) for k in range(n_peaks)])
    qpt = rng.uniform(-1.1, 1.1, n_peaks)
    peaks = PeakPoints(offsets, rows, qpt, np.zeros(n_peaks))
    columns = PointColumns(r, z, np.zeros(n_points), layer, coarse)
    config = RzCheckConfig()
    origin, fine_width, _, n_cots = rz_cells((-0.23, 0.23), config)
    for threshold in (4, 5):
        with_passes = rz_layers(peaks, columns, (-0.23, 0.23), 150.0, curvature, threshold, config)
        # the same fine cells, without the passes before them
        fine_only = _rz_kernel(offsets, rows, columns.layer, r, z, coarse, qpt, curvature, 150.0, config.z0_bins,
                               origin, fine_width, np.array([1]), n_cots[-1:], config.tolerance_mm,
                               config.coarse_tolerance_mm, threshold, np.full(n_points, -1, np.int32))
        passed = fine_only >= threshold
        assert 0 < passed.sum() < n_peaks
        np.testing.assert_array_equal(with_passes[passed], fine_only[passed])
        assert np.all(with_passes[~passed] < threshold)


def test_rz_consistent_passes_at_min_layers_and_disabled_passes_all():
    z = _line(0.0, 0.0)
    z[[1, 3]] += 100.0
    offsets, rows = np.array([0, 6]), np.arange(6)
    args = (_peak(offsets, rows, 1e-9), _columns(R, z, LAYER), (-0.23, 0.23), 150.0, 3.0e-4, 5)
    ok, n = rz_consistent(*args, RzCheckConfig(min_layers=4))
    assert ok[0] and n[0] == 4
    ok, _ = rz_consistent(*args, RzCheckConfig(min_layers=5))
    assert not ok[0]
    ok, n = rz_consistent(*args, RzCheckConfig(enabled=False))
    assert ok[0] and n[0] == 0


def test_coarse_points_get_their_tolerance():
    z = _line(0.0, 0.0)
    z[5] += 100.0
    offsets, rows = np.array([0, 6]), np.arange(6)
    coarse = np.zeros(6, bool)
    rest = ((-0.23, 0.23), 150.0, 3.0e-4, 6, RzCheckConfig())
    assert rz_layers(_peak(offsets, rows, 1e-9), _columns(R, z, LAYER), *rest)[0] == 5
    coarse[5] = True
    assert rz_layers(_peak(offsets, rows, 1e-9), _columns(R, z, LAYER, coarse), *rest)[0] == 6


# ------------------------------------------------------------- ridge merging


def _keep(*args, **kwargs):
    return merge_ridges(*args, **kwargs) < 0


def _csr(groups):
    offsets = np.cumsum([0] + [len(g) for g in groups])
    return offsets, np.concatenate([np.asarray(g, np.int64) for g in groups])


def test_maxima_sharing_their_points_merge_into_the_best_ranked():
    offsets, rows = _csr([[1, 2, 3, 4, 5], [1, 2, 3, 4, 5, 9], [20, 21, 22, 23, 24]])
    qi = np.array([10, 12, 11])
    pj = np.array([100, 103, 101])
    rank = np.array([5, 6, 5])
    keep = _keep(qi, pj, rank, offsets, rows, EDGES, 7000)
    assert keep.tolist() == [False, True, True]  # 5/6 shared: one ridge; the third is another track


def test_no_merge_beyond_the_window_or_below_the_overlap():
    offsets, rows = _csr([[1, 2, 3, 4, 5], [1, 2, 3, 4, 5]])
    keep = _keep(np.array([10, 40]), np.array([100, 100]), np.array([5, 5]), offsets, rows, EDGES, 7000)
    assert keep.all()  # 30 q/pT bins apart
    offsets, rows = _csr([[1, 2, 3, 7, 8], [1, 2, 3, 4, 5]])  # 3 of 7 shared
    keep = _keep(np.array([10, 11]), np.array([100, 101]), np.array([5, 5]), offsets, rows, EDGES, 7000)
    assert keep.all()
    keep = _keep(np.array([10, 11]), np.array([100, 101]), np.array([5, 5]), offsets, rows, EDGES, 7000,
                        RidgeMergeConfig(min_shared=0.4))
    assert keep.sum() == 1


def test_merging_wraps_around_phi_and_equal_ranks_keep_the_purer():
    offsets, rows = _csr([[1, 2, 3, 4, 5, 6], [1, 2, 3, 4, 5]])
    union = RidgeMergeConfig(overlap="union", min_shared=0.8)
    keep = _keep(np.array([10, 10]), np.array([6998, 2]), np.array([5, 5]), offsets, rows, EDGES, 7000,
                        union)
    assert keep.tolist() == [False, True]  # 5 of 6 shared: the purer, smaller one stays
    # the default measures the lower-ranked peak's own points: 5 of its 6 are shared,
    # less than 90%: it brings a point of its own and stays
    keep = _keep(np.array([10, 10]), np.array([6998, 2]), np.array([5, 5]), offsets, rows, EDGES, 7000)
    assert keep.tolist() == [True, True]


def test_a_subset_of_a_better_peak_merges_whatever_its_size():
    big = list(range(1, 21))
    offsets, rows = _csr([big, big[:6]])
    keep = _keep(np.array([10, 11]), np.array([100, 104]), np.array([9, 5]), offsets, rows, EDGES, 7000)
    assert keep.tolist() == [True, False]  # IoU 0.3, but all of its points are the better one's


def test_bad_ridge_config():
    with pytest.raises(ValueError, match="min_shared"):
        RidgeMergeConfig(min_shared=0.0)
    with pytest.raises(ValueError, match="overlap"):
        RidgeMergeConfig(overlap="jaccard")


# ------------------------------------------------------------ thresholds per slice


def test_the_detector_table_on_request_and_its_replacements():
    assert HoughSeeder(HoughConfig()).thresholds.tolist() == [5] * 13  # the default
    with other_engine_warning():
        seeder = HoughSeeder(HoughConfig(peaks=PeakFinderConfig(slice_thresholds="detector")))
    assert seeder.thresholds.tolist() == list(ODD_SLICE_THRESHOLDS)
    # a slicing the table was not made for falls back to the single threshold
    from acts_hough.hough.slicing import EtaSliceConfig

    other = HoughConfig(peaks=PeakFinderConfig(slice_thresholds="detector"),
                        slices=EtaSliceConfig(centres=(-1.0, 0.0, 1.0), half_width=0.5))
    with other_engine_warning():
        assert HoughSeeder(other).thresholds.tolist() == [5] * 3
    assert GENERIC.slice_thresholds == ODD.slice_thresholds
    flat = HoughSeeder(HoughConfig(peaks=PeakFinderConfig(threshold=5, slice_thresholds=None)))
    assert flat.thresholds.tolist() == [5] * 13
    mine = tuple(range(4, 17))
    with other_engine_warning():
        assert HoughSeeder(HoughConfig(peaks=PeakFinderConfig(slice_thresholds=mine))).thresholds.tolist() \
            == list(mine)


def test_bad_slice_thresholds_are_clear_errors():
    with pytest.raises(ValueError, match="entries for 13 eta slices"):
        HoughConfig(peaks=PeakFinderConfig(slice_thresholds=(5, 6)))
    with pytest.raises(ValueError, match="between 1 and 255"):
        PeakFinderConfig(slice_thresholds=(0,) * 13)
    with pytest.raises(ValueError, match="'detector' or None"):
        PeakFinderConfig(slice_thresholds="odd")


def test_per_slice_thresholds_drop_only_the_low_peaks_of_their_slice(rng):
    from acts_hough.detectors.toy import pileup_like

    ev = make_event(pileup_like(1500, rng), rng, n_noise=1500)
    with other_engine_warning():
        flat = HoughSeeder(HoughConfig(peaks=PeakFinderConfig(slice_thresholds=None),
                                       rz=RzCheckConfig(enabled=False), ridges=RidgeMergeConfig(enabled=False)))
    table = (5,) * 6 + (8,) + (5,) * 6
    with other_engine_warning():
        high = HoughSeeder(HoughConfig(peaks=PeakFinderConfig(slice_thresholds=table),
                                       rz=RzCheckConfig(enabled=False), ridges=RidgeMergeConfig(enabled=False)))
    a, b = flat.run(ev.points).peaks, high.run(ev.points).peaks
    expect = (a.slice != 6) | (a.n_layers >= 8)
    assert np.array_equal(a.qpt_bin[expect], b.qpt_bin) and np.array_equal(a.slice[expect], b.slice)
    assert (~expect).sum() > 0


# --------------------------------------------------- the finder on exact helices


def _pair(q, pt, eta, phi):
    n = len(q)
    return Particles(np.arange(1, n + 1, dtype=np.uint64), np.asarray(q, float), np.asarray(pt, float),
                     np.asarray(eta, float), np.asarray(phi, float), np.zeros(n))


@pytest.mark.parametrize("eta", [-2.9, -1.38, -0.69, 0.0, 0.46, 1.15, 2.2])
def test_one_peak_per_slice_for_a_lone_track(rng, eta):
    """A lone helix gives one peak in each slice it is in: the ridge's side maxima merge."""
    seeder = HoughSeeder(HoughConfig())
    for q in (-1.0, 1.0):
        for pt in (1.5, 20.0):
            ev = make_event(_pair([q], [pt], [eta], [0.3]), rng)
            res = seeder.run(ev.points)
            owner = associate(res.peaks.offsets, res.peaks.rows, ev.points.particle_id)
            assert (owner == 1).sum() >= 1 and (owner == 0).sum() == 0
            per_slice = np.bincount(res.peaks.slice[owner == 1], minlength=13)
            assert per_slice.max() == 1, (q, pt, per_slice)


def test_close_tracks_are_not_merged(rng):
    seeder = HoughSeeder(HoughConfig())
    ev = make_event(_pair([1.0, 1.0], [30.0, 30.0], [0.2, 0.2], [0.5, 0.504]), rng)
    res = seeder.run(ev.points)
    owner = associate(res.peaks.offsets, res.peaks.rows, ev.points.particle_id)
    assert {1, 2} <= set(owner.tolist())


def test_line_mode_merges_a_maximum_whose_r_z_line_is_the_better_ones():
    # B shares the four layers of its r-z line with A and adds two strays
    offsets, rows = _csr([[1, 2, 3, 4, 5, 6], [1, 2, 3, 4, 30, 31]])
    layer_of = np.zeros(40, np.int64)
    layer_of[1:7] = np.arange(6)
    layer_of[30:32] = [6, 7]
    args = (np.array([10, 11]), np.array([100, 102]), np.array([6 * 256 + 6, 4 * 256 + 6]), offsets, rows,
            EDGES, 7000)
    assert _keep(*args).tolist() == [True, True]  # 4 of its 6 points: not 90%
    line = RidgeMergeConfig(overlap="line")
    assert _keep(*args, line, None, np.array([6, 4]), layer_of).tolist() == [True, False]
    # with a line of 5 layers, one of them its own, it stays
    assert _keep(*args, line, None, np.array([6, 5]), layer_of).tolist() == [True, True]
