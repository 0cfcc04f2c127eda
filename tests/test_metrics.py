import numpy as np
import pytest

from acts_hough import ODD, SpacePoints
from acts_hough.edm import Particles
from acts_hough.hough.metrics import PeakPerformance, associate, hit_counts, reconstructable


def test_majority_needs_more_than_half():
    pid = np.array([1, 1, 2, 1, 2, 2, 0, 0, 3], dtype=np.uint64)
    groups = [[0, 1, 3], [0, 1, 2, 4], [0, 1, 4, 5], [6, 7, 0], [8], [0, 2, 4, 6, 7]]
    offsets = np.cumsum([0] + [len(g) for g in groups])
    got = associate(offsets, np.concatenate(groups), pid)
    # 3/3 -> 1; 2/4 is not > 50%; 2/4 again; noise majority is not a particle; 1/1;
    # 2 of 5 for particle 2, noise 2 of 5
    assert list(got) == [1, 0, 0, 0, 3, 0]


def _points_for(particle_layers):
    """Space points on the given (volume, layer) lists per particle id."""
    rows = [(pid, v, lay) for pid, keys in particle_layers.items() for v, lay in keys]
    pid, vol, lay = (np.array(c) for c in zip(*rows, strict=True))
    n = len(pid)
    return SpacePoints(np.full(n, 100.0), np.zeros(n), np.zeros(n), vol, lay, particle_id=pid)


PIX = [(17, 2), (17, 4), (17, 6), (17, 8)]
STRIPS = [(24, 2), (24, 4), (24, 6), (24, 8)]


def test_reconstructable_cuts():
    points = _points_for({
        1: PIX + STRIPS,           # 8 hits, 4 pixel, first layer: yes
        2: PIX[1:] + STRIPS,       # no first-layer hit
        3: PIX[:2] + STRIPS + [(29, 2)],  # only 2 pixel hits
        4: PIX + STRIPS[:2],       # 6 hits
        5: PIX + STRIPS,           # pT too low
        6: PIX + STRIPS,           # |vz| too large
        7: PIX + STRIPS,           # |eta| too large
    })
    parts = Particles(
        particle_id=np.arange(1, 8, dtype=np.uint64),
        charge=np.ones(7),
        pt=np.array([2, 2, 2, 2, 0.9, 2, 2.0]),
        eta=np.array([0, 0, 0, 0, 0, 0, 3.1]),
        phi=np.zeros(7),
        vz=np.array([0, 0, 0, 0, 0, 151, 0.0]),
    )
    n, npix, nfirst = hit_counts(parts.particle_id, points, ODD)
    assert list(n) == [8, 7, 7, 6, 8, 8, 8] and list(npix) == [4, 3, 2, 4, 4, 4, 4]
    assert list(nfirst) == [1, 0, 1, 1, 1, 1, 1]
    assert list(reconstructable(parts, points, ODD)) == [True] + [False] * 6


def test_rates_hand_computed():
    # 4 reconstructable particles: 1 with 2 peaks, 2 with 1, 3 with 0, 4 with 3
    parts = Particles(np.array([1, 2, 3, 4], np.uint64), np.ones(4), np.array([1.5, 5.0, 20.0, 50.0]),
                      np.array([-2.0, -0.5, 0.5, 2.0]), np.zeros(4), np.zeros(4))
    peak_particle = np.array([1, 1, 2, 4, 4, 4, 0, 0, 9, 0], np.uint64)  # 9: not reconstructable
    n = len(peak_particle)
    perf = PeakPerformance.from_association(
        peak_particle, np.full(n, 0.5), np.zeros(n), np.array([0, 0, 1, 2, 2, 3, 3, 3, 4, 12]),
        parts, np.ones(4, bool),
    )
    s = perf.summary()
    assert s["technical_efficiency"] == pytest.approx(3 / 4)
    assert s["duplicate_rate"] == pytest.approx(2 / 4)
    assert s["fake_rate"] == pytest.approx(3 / 10)
    assert s["peaks_per_particle"] == pytest.approx(6 / 3)
    assert s["peaks_per_event"] == 10 and s["true_peaks_per_event"] == 7
    assert s["peaks_per_event_by_slice"][3] == 3 and s["true_peaks_per_event_by_slice"][3] == 1
    num, den = perf.efficiency_vs("eta", [-3, 0, 3])
    assert list(num) == [2, 1] and list(den) == [2, 2]
    num, den = perf.fake_vs("pt", [0, 10])
    assert list(num) == [3] and list(den) == [10]
    both = PeakPerformance.concatenate([perf, perf])
    assert both.summary()["technical_efficiency"] == pytest.approx(3 / 4)
    assert both.summary()["peaks_per_event"] == 10 and both.n_events == 2
