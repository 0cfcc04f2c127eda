import numpy as np
import pytest

from acts_hough import ODD, AccumulatorConfig
from acts_hough.detectors.toy import helix_hits
from acts_hough.hough.plane import curve_phi, phi_bin_centres, qpt_bin_centres, qpt_bin_edges
from acts_hough.hough.reference import collect_bin_points, fill_layer_count_plane

from .conftest import layered_points

CFG = AccumulatorConfig()


def test_qpt_edges_are_non_uniform_and_finer_above_20_gev():
    edges = qpt_bin_edges(CFG)
    assert len(edges) == 257
    assert np.allclose(edges, -edges[::-1])
    assert edges[0] == pytest.approx(-1 / 0.9)
    widths = np.diff(edges)
    centres = qpt_bin_centres(edges)
    fine = np.abs(centres) < 0.05
    assert fine.sum() == 64
    assert widths[fine].max() * 5 < widths[~fine].min()
    assert np.all(widths > 0)


def test_curvature_constant():
    assert CFG.curvature_constant == pytest.approx(2.998e-4, rel=1e-3)  # 2 T
    assert AccumulatorConfig(bfield_tesla=3.0).curvature_constant == pytest.approx(4.497e-4, rel=1e-3)


def _track_points(pt=5.0, eta=0.3, phi0=0.7, q=1.0):
    hits = helix_hits(pt, eta, phi0, q, 0.0)
    x, y, z, vol, lay = (np.array(c) for c in zip(*hits, strict=True))
    keep = ~((vol == 17) & (lay < 8))  # the Hough layers
    r = np.hypot(x, y)[keep]
    phi = np.arctan2(y, x)[keep]
    return r, phi, ODD.layer_index(vol[keep], lay[keep])


@pytest.mark.parametrize("exact", [True, False])
def test_track_reaches_all_its_layers_at_its_bin(exact):
    cfg = AccumulatorConfig(exact=exact)
    edges = qpt_bin_edges(cfg)
    q, pt, phi0 = -1.0, 1.5, 2.0
    r, phi, layer = _track_points(pt=pt, phi0=phi0, q=q)
    plane = fill_layer_count_plane(phi, r, layer, edges, cfg)
    i = np.searchsorted(edges, q / pt) - 1
    j = int((phi0 + np.pi) / cfg.phi_bin_width)
    if exact:  # exact helices meet in the bin of their parameters
        assert plane[i, j] == len(set(layer))
    # the linear form is off by ~r^3 terms at low pT, but the peak is still complete
    assert plane.max() == len(set(layer)) == 7


def test_count_is_distinct_layers_not_points():
    edges = qpt_bin_edges(CFG)
    r = np.array([500.0, 500.0, 500.0, 660.0])
    phi = np.array([0.1, 0.1, 0.1 + 1e-6, 0.1])
    layer = np.array([3, 3, 3, 4])
    plane = fill_layer_count_plane(phi, r, layer, edges, CFG)
    assert plane.max() == 2


def test_layer_count_never_exceeds_layers(rng):
    n = 3000
    layer = rng.integers(0, 12, n)
    r = 170.0 + 70.0 * layer + rng.normal(0, 2, n)
    phi = rng.uniform(-np.pi, np.pi, n)
    edges = qpt_bin_edges(CFG)
    plane = fill_layer_count_plane(phi, r, layer, edges, AccumulatorConfig(phi_extension=2))
    assert plane.max() <= 12
    assert plane.dtype == np.uint8 and plane.shape == (256, 7000)


def test_curve_wraps_around_pi():
    # a point just below +pi whose curve crosses to -pi for positive q/pT
    edges = qpt_bin_edges(CFG)
    plane = fill_layer_count_plane(np.array([np.pi - 1e-4]), np.array([1000.0]), np.array([0]), edges, CFG)
    last = plane[-1]  # q/pT = +1.1: phi moves by +0.33 rad
    expected = curve_phi(np.pi - 1e-4, 1000.0, edges[-1], CFG) - 2 * np.pi
    j = int((expected + np.pi) / CFG.phi_bin_width)
    assert last[j] == 1 or last[j - 1] == 1
    assert plane.sum(axis=1).min() >= 1  # every column has the point


@pytest.mark.parametrize("cfg", [CFG, AccumulatorConfig(phi_extension=1), AccumulatorConfig(line_mode="centre", exact=False)])
def test_collected_points_are_exactly_the_counted_ones(rng, cfg):
    n = 4000
    layer = rng.integers(0, 10, n)
    r = 170.0 + 80.0 * layer + rng.uniform(-20, 20, n)
    phi = rng.uniform(-np.pi, np.pi, n)
    phi[:50] = rng.uniform(np.pi - 0.01, np.pi, 50)  # crowd the wrap-around
    edges = qpt_bin_edges(cfg)
    plane = fill_layer_count_plane(phi, r, layer, edges, cfg)
    qi, pj = np.nonzero(plane)
    pick = rng.choice(len(qi), 3000, replace=False)
    pick = np.concatenate([pick, np.flatnonzero(pj > 6990)[:50], np.flatnonzero(pj < 10)[:50]])
    pick = np.unique(pick)
    offsets, rows = collect_bin_points(phi, r, layer, edges, qi[pick], pj[pick], cfg)
    for k, b in enumerate(pick):
        pts = rows[offsets[k] : offsets[k + 1]]
        assert len(set(layer[pts])) == plane[qi[b], pj[b]]
    # and an empty bin collects nothing
    zi, zj = np.nonzero(plane == 0)
    offsets, rows = collect_bin_points(phi, r, layer, edges, zi[:100], zj[:100], cfg)
    assert offsets[-1] == 0


def test_phi_bin_centres():
    c = phi_bin_centres(7000)
    assert c[0] == pytest.approx(-np.pi + np.pi / 7000) and c[-1] < np.pi


def test_bad_accumulator_config():
    with pytest.raises(ValueError):
        AccumulatorConfig(n_qpt_fine=63)
    with pytest.raises(ValueError):
        AccumulatorConfig(line_mode="diagonal")


def _sorted_runs(offsets, rows):
    """A CSR's rows with each run sorted."""
    run = np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))
    return np.asarray(rows)[np.lexsort((rows, run))]


# layers 20 mm thick like barrels, or 300 mm like disks (the fill's layer index must
# widen its windows by the drift over a layer's radii); a field where the outer
# layers' curves leave the plane (unreachable bins); the centre line mode
# (the 8 T plane is nearly flat: 5000 points give 480k maxima, whose reference search
# takes 15 s; 1000 give enough)
@pytest.mark.parametrize("cfg, spread_mm, n_points", [
    (CFG, 20.0, 5000), (AccumulatorConfig(phi_extension=1, exact=False), 20.0, 5000), (CFG, 150.0, 5000),
    (AccumulatorConfig(line_mode="centre"), 150.0, 5000),
    (AccumulatorConfig(bfield_tesla=8.0, phi_extension=2), 150.0, 1000),
])
def test_one_pass_maxima_and_points_match_the_separate_stages(rng, cfg, spread_mm, n_points):
    from acts_hough.hough.fill import fill_and_find_maxima
    from acts_hough.hough.plateaux import PeakFinderConfig
    from acts_hough.hough.reference import _local_maxima

    r, phi, layer = layered_points(rng, n_points, 10, 80.0, spread_mm, n_at_pi=80)
    edges = qpt_bin_edges(cfg)
    for w in (1, 2):
        plane, qi, pj, offsets, rows = fill_and_find_maxima(phi, r, layer, edges, cfg, 4, w)
        assert np.array_equal(plane, fill_layer_count_plane(phi, r, layer, edges, cfg))
        ref_q, ref_p = _local_maxima(plane, PeakFinderConfig(threshold=4).threshold, w)
        assert np.array_equal(qi, ref_q) and np.array_equal(pj, ref_p) and len(qi) > 10
        ref_offsets, ref_rows = collect_bin_points(phi, r, layer, edges, qi, pj, cfg)
        assert np.array_equal(offsets, ref_offsets)
        # the same points per maximum, in any order (each maximum's run sorted at once)
        assert np.array_equal(_sorted_runs(offsets, rows), _sorted_runs(ref_offsets, ref_rows))
