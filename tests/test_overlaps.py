"""One peak per track across the overlapping eta slices (acts_hough.hough.overlaps)."""

import math

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors import toy
from acts_hough.edm import Peaks, PointColumns, Seeds, WindowBatch
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.overlaps import OverlapMergeConfig, apply_merge, overlap_owners, peak_lines
from acts_hough.hough.plane import AccumulatorConfig, qpt_bin_edges
from acts_hough.hough.rzlines import rz_lines
from acts_hough.hough.slicing import EtaSliceConfig

EDGES = qpt_bin_edges()
SLICES = EtaSliceConfig()
A = AccumulatorConfig().curvature_constant
R = np.array([260.0, 360.0, 500.0, 660.0, 820.0, 1020.0])


def _track(z0, eta):
    return z0 + math.sinh(eta) * R


def _event(peak_rows, peak_slices, seed_rows=None, z=None, extra=()):
    """Columns of six points on one line (rows 0-5, eta 0.1: slice 6) and of ``extra``
    (r, z) points after them; peaks of the given rows in the given slices, all in the
    same bins; each peak's seed: its first six rows (or ``seed_rows``)."""
    r = np.concatenate([R, [p[0] for p in extra]])
    zz = np.concatenate([_track(5.0, 0.1) if z is None else z, [p[1] for p in extra]])
    layer = np.concatenate([np.arange(6), np.arange(len(extra)) % 6])
    columns = PointColumns(r, zz, np.zeros(len(r)), layer, None)
    n = len(peak_rows)
    offsets = np.concatenate([[0], np.cumsum([len(p) for p in peak_rows])]).astype(np.int64)
    peaks = Peaks(np.array(peak_slices, np.int16), np.full(n, 120, np.int32), np.full(n, 3000, np.int32),
                  np.full(n, 1e-3), np.zeros(n), np.full(n, 6, np.uint8), np.ones(n, np.int32), offsets,
                  np.concatenate(peak_rows).astype(np.int64), np.ones(n, np.float32), np.ones(n, bool))
    seeds_of = [p[:6] for p in peak_rows] if seed_rows is None else seed_rows
    s_off = np.concatenate([[0], np.cumsum([len(p) for p in seeds_of])]).astype(np.int64)
    seeds = Seeds(s_off, np.concatenate(seeds_of).astype(np.int64), np.arange(n, dtype=np.int64), np.zeros(n, bool))
    return peaks, seeds, columns


def _owners(peaks, seeds, columns, **cfg):
    cfg.setdefault("enabled", True)
    return overlap_owners(peaks, seeds, columns, A, SLICES, EDGES, 7000, OverlapMergeConfig(**cfg))


def test_a_track_in_two_slices_keeps_the_peak_of_the_slice_its_line_points_into():
    # eta 0.1 lies in slice 6 (centre 0); the peak of slice 7 holds five of its points
    peaks, seeds, columns = _event([np.arange(6), np.arange(5)], [6, 7])
    assert _owners(peaks, seeds, columns).tolist() == [-1, 0]
    # the same peaks listed the other way round: still the slice-6 one stays
    peaks, seeds, columns = _event([np.arange(5), np.arange(6)], [7, 6])
    assert _owners(peaks, seeds, columns).tolist() == [1, -1]


def test_off_and_on():
    peaks, seeds, columns = _event([np.arange(6), np.arange(5)], [6, 7])
    assert _owners(peaks, seeds, columns, enabled=False).tolist() == [-1, -1]
    # across slices only when allowed
    assert _owners(peaks, seeds, columns, max_slice_distance=0).tolist() == [-1, -1]


def test_a_peak_of_the_track_is_not_traded_for_a_bin_of_strays():
    # the slice-6 peak holds the track's six points and eight strays off its line:
    # it is no longer the track's (the truth association wants a majority)
    strays = [(r, 900.0) for r in (300.0, 400.0, 550.0, 700.0, 850.0, 950.0, 990.0, 1010.0)]
    peaks, seeds, columns = _event([np.arange(14), np.arange(5)], [6, 7], seed_rows=[np.arange(6), np.arange(5)],
                                   extra=strays)
    assert _owners(peaks, seeds, columns).tolist() == [-1, -1]


def test_lines_that_disagree_do_not_merge():
    z = _track(5.0, 0.1)
    peaks, seeds, columns = _event([np.arange(6), np.arange(6, 12)], [6, 7],
                                   extra=[(r, zz) for r, zz in zip(R, _track(-60.0, 0.1), strict=True)], z=z)
    assert _owners(peaks, seeds, columns, min_shared=0.01).tolist() == [-1, -1]


def test_merged_peaks_leave_and_their_seeds_become_fallbacks():
    peaks, seeds, columns = _event([np.arange(6), np.arange(5), np.arange(6)], [6, 7, 6])
    into = np.array([-1, 0, -1])
    windows = WindowBatch(np.zeros((3, 4, 4), np.float32), np.array([1.0, 2.0, 3.0], np.float32),
                          np.array([0, 1, 2]))
    p, s, w = apply_merge(into, peaks, seeds, windows)
    assert len(p) == 2 and p.slice.tolist() == [6, 6]
    assert s.peak.tolist() == [0, 0, 1] and s.fallback.tolist() == [False, True, False]
    assert w.peak.tolist() == [0, 1] and w.qpt.tolist() == [1.0, 3.0]
    with pytest.raises(ValueError, match="merged itself"):
        apply_merge(np.array([-1, 2, 0]), peaks, seeds, windows)


def test_a_peak_without_a_seed_takes_its_line_from_the_rz_test():
    z = _track(40.0, 0.3)
    columns = PointColumns(R, z, np.zeros(6), np.arange(6), None)
    count, z0, cot = rz_lines(np.array([0, 6]), np.arange(6), np.array([6]), columns, np.array([1e-3]), A, SLICES)
    assert count[0] == 6
    assert abs(cot[0] - math.sinh(0.3)) < 0.03 and abs(z0[0] - 40.0) < 25.0
    peaks, seeds, columns = _event([np.arange(6)], [6], z=z)
    has, z0s, cots, own = peak_lines(peaks, Seeds.empty(), columns, A, SLICES)
    assert has[0] and own[0] == -1 and abs(cots[0] - math.sinh(0.3)) < 0.03


@pytest.mark.parametrize("bad", [dict(min_shared=0.0), dict(min_purity=1.5), dict(max_slice_distance=-1),
                                 dict(phi_bins=-1), dict(cot_tolerance=float("nan")), dict(purer_by=-0.1)])
def test_bad_settings_are_refused(bad):
    with pytest.raises(ValueError):
        OverlapMergeConfig(**bad)


def test_the_seeder_merges_across_slices_and_keeps_every_seed():
    rng = np.random.default_rng(29)
    event = toy.make_event(toy.particle_gun(20, rng, pt_range=(1.0, 20.0)), rng)
    runs = {}
    for on in (False, True):
        cfg = HoughConfig(classifier=ClassifierConfig(model=None), overlaps=OverlapMergeConfig(enabled=on))
        runs[on] = HoughSeeder(cfg).run(event.points)
    off, on = runs[False], runs[True]
    assert len(on.peaks) < len(off.peaks)
    assert len(on.seeds) == len(off.seeds)  # the merged peaks' seeds stay, as fallbacks
    assert on.seeds.fallback.sum() > off.seeds.fallback.sum()


def test_a_network_trained_without_the_stage_is_told_apart_from_one_with_it():
    from acts_hough.hough.classifier import default_model_path, read_card
    from acts_hough.hough.provenance import engine_differences

    card = read_card(default_model_path("fast"))["engine"]
    on = HoughConfig(overlaps=OverlapMergeConfig(enabled=True))
    assert engine_differences(card, HoughConfig()) == []
    assert engine_differences(card, on) == ["overlaps.enabled: False -> True"]
    # a card written before the stage existed: its networks saw no merge
    older = {k: v for k, v in card.items() if k != "overlaps"}
    assert engine_differences(older, HoughConfig()) == []
    assert engine_differences(older, on) == ["overlaps.enabled: False -> True"]
