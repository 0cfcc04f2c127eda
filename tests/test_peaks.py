import numpy as np
import pytest

from acts_hough import PeakFinderConfig
from acts_hough.hough.reference import find_peaks


def _plane():
    return np.zeros((64, 200), dtype=np.uint8)


def test_single_maximum():
    p = _plane()
    p[10, 20] = 7
    p[9:12, 19:22] += 3
    qi, pj, n, size = find_peaks(p, PeakFinderConfig(threshold=6))
    assert list(zip(qi, pj, strict=True)) == [(10, 20)] and n[0] == 10 and size[0] == 1


def test_flat_plateau_gives_one_peak_at_its_centre():
    p = _plane()
    p[30:33, 50:55] = 6  # 3 x 5 flat top
    qi, pj, n, size = find_peaks(p, PeakFinderConfig(threshold=6))
    assert list(zip(qi, pj, strict=True)) == [(31, 52)] and size[0] == 15


def test_plateau_without_clustering_gives_every_bin():
    p = _plane()
    p[30:32, 50:52] = 6
    qi, *_ = find_peaks(p, PeakFinderConfig(threshold=6, plateau_clustering=False))
    assert len(qi) == 4


def test_plateau_across_phi_wrap_is_one_peak():
    p = _plane()
    p[5, [198, 199, 0, 1]] = 8
    qi, pj, n, size = find_peaks(p, PeakFinderConfig(threshold=6))
    assert len(qi) == 1 and size[0] == 4 and pj[0] in (199, 0)


def test_two_separate_peaks_and_threshold():
    p = _plane()
    p[10, 10] = 6
    p[40, 150] = 9
    p[20, 100] = 5  # below threshold
    qi, pj, n, _ = find_peaks(p, PeakFinderConfig(threshold=6))
    assert list(zip(qi, pj, strict=True)) == [(10, 10), (40, 150)] and list(n) == [6, 9]


def test_shoulder_is_not_a_peak():
    p = _plane()
    p[10, 10:14] = [6, 7, 7, 6]
    p[11, 12] = 8
    qi, pj, *_ = find_peaks(p, PeakFinderConfig(threshold=6))
    assert list(zip(qi, pj, strict=True)) == [(11, 12)]


def test_edges_of_qpt_are_not_wrapped():
    p = _plane()
    p[0, 5] = 6
    p[63, 5] = 7
    qi, *_ = find_peaks(p, PeakFinderConfig(threshold=6))
    assert sorted(qi) == [0, 63]


def test_bad_threshold():
    with pytest.raises(ValueError):
        PeakFinderConfig(threshold=0)
