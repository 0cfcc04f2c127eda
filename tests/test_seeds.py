import numpy as np
import pytest

from acts_hough import SeedConfig
from acts_hough.edm import PeakPoints, PointColumns
from acts_hough.hough.plane import AccumulatorConfig, PlaneBinning
from acts_hough.hough.seeds import MAX_SEED_POINTS, build_seeds, cot_theta_outliers

#: the plane of a 2 T field (only the curvature matters to the seeds here)
BINNING = PlaneBinning.of(AccumulatorConfig())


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
    return build_seeds(PeakPoints(offsets, rows, np.zeros(n), np.zeros(n)), PointColumns(r, z, phi, layer, None),
                       BINNING, config or SeedConfig())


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


def test_low_pt_helix_keeps_every_point_in_the_arc_length_frame():
    """z is linear in the transverse arc length, not in r: a 1 GeV track bends its
    r-z line by up to 0.02 rad over the tracker, ten times the cleaning's angular
    tolerance; at the peak's q/pT the cleaning must keep it whole."""
    from acts_hough.detectors import toy
    from acts_hough.hough.plane import AccumulatorConfig

    acc = AccumulatorConfig(bfield_tesla=2.0)
    precise = SeedConfig(position_uncertainty_mm=0.5)  # exact points: the angles decide
    for eta, charge in ((1.0, 1), (-1.1, -1), (0.6, 1), (1.5, -1)):
        hits = np.array(toy.helix_hits(1.0, eta, 0.3, charge, z0=20.0), dtype=float)
        x, y, z = hits[:, 0], hits[:, 1], hits[:, 2]
        r, phi = np.hypot(x, y), np.arctan2(y, x)
        layer = np.arange(len(r))
        qpt = np.array([charge / 1.0])
        # r alone does not describe it: the plain r-z cleaning drops outer points
        assert cot_theta_outliers(r, z, precise).any()
        seeds = build_seeds(PeakPoints(np.array([0, len(r)]), layer, qpt, np.array([0.3])),
                            PointColumns(r, z, phi, layer, None), PlaneBinning.of(acc), precise)
        assert len(seeds) == 1 and len(seeds.points_of(0)) == len(r), eta


def test_majority_direction_survives_as_many_strays():
    """Four points of a track and three scattered strays: the pair directions'
    median lies between the two, their densest value on the track."""
    r, z = _line(0.9, radii=(172, 260, 360, 500))
    r = np.concatenate([r, [500.5, 660.0, 820.0]])
    z = np.concatenate([z, [z[3] - 70.0, 940.0, 1250.0]])
    bad = cot_theta_outliers(r, z)
    assert list(np.flatnonzero(bad)) == [4, 5, 6]


def test_coarse_z_points_neither_set_the_direction_nor_spoil_the_seed():
    """Four precise points and four whose z is a module centre (strips kept at their
    centre, up to 54 mm off): taken as precise they draw the direction off the track
    and no seed survives; flagged coarse the seed keeps the precise points."""
    r_fine, z_fine = _line(0.45, z0=49.0, radii=(261, 360, 500, 661))
    r_coarse = np.array([818.0, 824.0, 831.0, 1024.0])
    z_coarse = 49.0 + r_coarse * np.sinh(0.45) + np.array([25.0, 27.0, 25.0, 45.0])
    r, z = np.concatenate([r_fine, r_coarse]), np.concatenate([z_fine, z_coarse])
    layer = np.array([0, 1, 2, 3, 4, 4, 4, 5])
    phi = np.zeros(len(r))
    coarse = np.array([0, 0, 0, 0, 1, 1, 1, 1], bool)
    one = np.array([0, len(r)])

    def seed(config, flags):
        return build_seeds(PeakPoints(one, np.arange(len(r)), np.zeros(1), np.zeros(1)),
                           PointColumns(r, z, phi, layer, flags), BINNING, config)

    assert len(seed(SeedConfig(), None)) == 0
    flagged = seed(SeedConfig(coarse_z_mm=54.0), coarse)
    assert len(flagged) == 1
    points = set(flagged.points_of(0).tolist())
    assert {0, 1, 2, 3} <= points and len(points) == 6  # the precise four, one per coarse layer
    with pytest.raises(ValueError, match="coarse_z has 3 entries"):
        seed(SeedConfig(), coarse[:3])


def test_end_cap_strip_pairs_short_in_r_keep_the_seed_when_marked_coarse_in_r():
    """Real ColliderML event 2, particle 377 (pT 1.85 GeV, eta -1.28): the crossing of an
    end-cap strip pair assumes the track's phi the same on both sides, so its r came out
    13-19 mm short; the two sides of two modules (4 points, 2 layers) agreed with each
    other and drew the direction, and the seed lost two of its three precise points.
    Marked COARSE_R, they neither vote nor spoil it; taken as precise, they still win."""
    from acts_hough.edm import COARSE_R

    eta, z0 = -1.28, 49.0
    r = np.array([361.0, 502.0, 660.0, 774.0, 774.0, 956.0, 956.0])
    z = z0 + r * np.sinh(eta)
    z[3:] = z0 + (r[3:] + np.array([12.0, 12.0, 19.0, 19.0])) * np.sinh(eta)  # their true r
    z[[4, 6]] += 5.0  # the far side of each module
    layer = np.array([0, 1, 2, 3, 3, 4, 4])
    acc = AccumulatorConfig(bfield_tesla=3.0)
    peak = PeakPoints(np.array([0, len(r)]), np.arange(len(r)), np.array([-0.54]), np.array([0.0]))

    def seed_points(coarse, config=SeedConfig()):
        cols = PointColumns(r, z, np.zeros(len(r)), layer, coarse)
        seeds = build_seeds(peak, cols, PlaneBinning.of(acc), config)
        return seeds.points_of(0).tolist() if len(seeds) else []

    # the negative control at the flat angular budget: the default's scattering budget
    # (1 mrad more at this q/pT) would keep these points anyway
    flat = SeedConfig(scattering_tolerance=0.0)
    assert seed_points(None, flat) == []  # the pairs' direction wins: 3 layers left, no seed
    coarse = np.where(layer >= 3, COARSE_R, 0).astype(np.uint8)
    for config in (flat, SeedConfig()):
        kept = seed_points(coarse, config)
        assert {0, 1, 2} <= set(kept) and len({int(layer[k]) for k in kept}) == 5
