import numpy as np
import pytest

from acts_hough import SeedConfig, build_seeds, cot_theta_outliers
from acts_hough.seeds import MAX_SEED_POINTS


def _line(eta=0.8, z0=12.0, radii=(172, 260, 360, 500, 660, 820, 1020)):
    r = np.array(radii, float)
    return r, z0 + r * np.sinh(eta)


def test_clean_seed_is_kept_whole(rng):
    for eta in (-2.8, -1.5, 0.0, 0.4, 1.9, 2.9):
        r, z = _line(eta)
        z = z + rng.normal(0, 0.5, len(z))
        assert not cot_theta_outliers(r, z).any(), eta


@pytest.mark.parametrize("where", [0, 3, 6])
def test_injected_outlier_is_removed(where):
    r, z = _line(0.5)
    z[where] += 60.0  # a point of another track, 60 mm away in z
    bad = cot_theta_outliers(r, z)
    assert list(np.flatnonzero(bad)) == [where]


def test_two_outliers_in_a_long_seed():
    r, z = _line(1.2, radii=(172, 260, 360, 500, 660, 820, 1020, 1100))
    z[[1, 5]] -= [40.0, 90.0]
    assert list(np.flatnonzero(cot_theta_outliers(r, z))) == [1, 5]


def test_endcap_seed_with_precise_z():
    # forward track over disks: tiny delta r, large delta z
    z = np.array([620.0, 720.0, 840.0, 980.0, 1120.0, 1320.0])
    r = (z - 30.0) / np.sinh(2.7)
    assert not cot_theta_outliers(r, z).any()
    r[2] += 8.0
    assert list(np.flatnonzero(cot_theta_outliers(r, z))) == [2]


def _build(rows_per_peak, layer, r, z, phi, config=None):
    offsets = np.cumsum([0] + [len(x) for x in rows_per_peak])
    rows = np.concatenate(rows_per_peak)
    n = len(rows_per_peak)
    return build_seeds(offsets, rows, layer, r, z, phi, np.zeros(n), np.zeros(n), 3e-4, True, config or SeedConfig())


def test_one_point_per_layer_innermost_first():
    r = np.array([660.0, 172.0, 360.0, 360.0, 500.0])
    z = 0.3 * r
    phi = np.array([0.0, 0.0, 0.02, 0.0003, 0.0])  # two points on layer 2; the second is on the curve
    layer = np.array([4, 1, 2, 2, 3])
    seeds = _build([np.array([0, 1, 2, 3, 4])], layer, r, z, phi)
    assert len(seeds) == 1
    assert list(seeds.points_of(0)) == [1, 3, 4, 0]


def test_short_seeds_are_dropped_and_long_ones_capped():
    r = np.array([172.0, 260.0, 360.0])
    z = np.zeros(3)
    phi = np.zeros(3)
    layer = np.array([0, 1, 1])
    seeds = _build([np.array([0, 1, 2])], layer, r, z, phi)
    assert len(seeds) == 0  # 2 layers left after one-per-layer
    n = 300
    r = np.linspace(100, 1000, n)
    seeds = _build(
        [np.arange(n)], np.arange(n), r, 0.1 * r, np.zeros(n),
        SeedConfig(clean_cot_theta=False),
    )
    assert seeds.sizes()[0] == MAX_SEED_POINTS
    with pytest.raises(ValueError):
        SeedConfig(max_points=256)
