import numpy as np
import pytest

from acts_hough import GENERIC, ODD, EtaSliceConfig
from acts_hough.hough.layers import SubDetector, hough_layer_selection
from acts_hough.hough.slicing import (
    PAPER_SLICE_CENTRES,
    eta_slice_mask,
    point_eta_range,
    slice_members,
    slice_rows,
)


def test_paper_slice_table():
    cfg = EtaSliceConfig()
    assert cfg.n_slices == 13
    assert np.allclose(cfg.centres, np.round(np.linspace(-2.769, 2.769, 13), 4), atol=1e-3)
    # the paper prints centres rounded to 2 digits and the half-width 0.23
    printed = [-2.77, -2.31, -1.85, -1.38, -0.92, -0.46, 0.0, 0.46, 0.92, 1.38, 1.85, 2.31, 2.77]
    assert np.allclose(np.round(PAPER_SLICE_CENTRES, 2), printed, atol=0.011)
    assert round(cfg.half_width, 2) == 0.23
    # without vertex spread the slices tile |eta| <= 3 with no gap
    lo = [cfg.eta_range(s)[0] for s in range(13)]
    hi = [cfg.eta_range(s)[1] for s in range(13)]
    assert np.all(np.array(lo[1:]) <= np.array(hi[:-1]) + 1e-3)
    assert lo[0] <= -2.999 and hi[-1] >= 2.999


def _bits(mask):
    return [s for s in range(64) if (int(mask) >> s) & 1]


def test_membership_hand_computed():
    cfg = EtaSliceConfig()
    # r = 500, z = 0: eta over z0 in +-150 is +-asinh(0.3) = +-0.2957, so slice 6
    # and its neighbours 5 ([-0.692, -0.231]) and 7 are in, 4 and 8 are out
    # r = 1000, z = 0: +-0.1495, inside slice 6 ([-0.2308, 0.2308]) only
    # r = 200, z = 800: eta in [asinh(3.25), asinh(4.75)] = [1.894, 2.262]: slice 10
    # ([1.615, 2.077]) and 11 ([2.077, 2.538])
    mask = eta_slice_mask(np.array([500.0, 1000.0, 200.0]), np.array([0.0, 0.0, 800.0]), cfg)
    assert _bits(mask[0]) == [5, 6, 7]
    assert _bits(mask[1]) == [6]
    assert _bits(mask[2]) == [10, 11]
    lo, hi = point_eta_range(200.0, 800.0, 150.0)
    assert lo == pytest.approx(np.arcsinh(3.25)) and hi == pytest.approx(np.arcsinh(4.75))


def test_no_vertex_spread_gives_one_slice_inside():
    cfg = EtaSliceConfig(z0_max_mm=0.0)
    r = np.full(5, 300.0)
    eta = np.array([-2.5, -1.0, 0.1, 1.2, 2.9])
    mask = eta_slice_mask(r, r * np.sinh(eta), cfg)
    assert [_bits(m) for m in mask] == [[1], [4], [6], [9], [12]]
    assert list(slice_members(mask, 6)) == [2]


def test_slice_rows_are_the_masks_members(rng):
    r = rng.uniform(30.0, 1100.0, 5000)
    z = rng.uniform(-3000.0, 3000.0, 5000)
    rows = np.sort(rng.choice(8000, 5000, replace=False))
    r_event, z_event = np.zeros(8000), np.zeros(8000)
    r_event[rows], z_event[rows] = r, z
    cfg = EtaSliceConfig()
    mask = eta_slice_mask(r, z, cfg)
    got = slice_rows(rows, r_event, z_event, cfg)
    assert len(got) == cfg.n_slices
    for s in range(cfg.n_slices):
        np.testing.assert_array_equal(got[s], rows[slice_members(mask, s)])
    assert sum(len(g) for g in got) > len(rows)  # the slices overlap


def test_slice_inputs_are_the_wrap_copies_by_layer(rng):
    # the compiled slice inputs against numpy's: the wrap copies, a stable sort by layer,
    # one bit per layer of the slice
    from acts_hough.hough.fill import _with_wrap_copies
    from acts_hough.hough.pipeline import slice_inputs
    from acts_hough.hough.plane import AccumulatorConfig

    n = 6000
    phi = rng.uniform(-np.pi, np.pi, n)
    phi[:40] = np.pi - rng.uniform(0.0, 0.01, 40)  # near the wrap
    phi[40:80] = -np.pi + rng.uniform(0.0, 0.01, 40)
    r = rng.uniform(30.0, 1100.0, n)
    layer = rng.integers(0, 30, n)
    members = [np.sort(rng.choice(n, k, replace=False)) for k in (0, 10, 2500, 6000)]
    acc = AccumulatorConfig(phi_extension=1)
    got = slice_inputs(phi, r, layer, members, acc)
    for s, rows in enumerate(members):
        part = slice(got.start[s], got.start[s + 1])
        if len(rows) == 0:
            assert got.start[s] == got.start[s + 1] and got.pad[s] == 0
            continue
        p, rr, lay, source, pad = _with_wrap_copies(phi[rows], r[rows], layer[rows], acc)
        order = np.argsort(lay, kind="stable")
        np.testing.assert_array_equal(got.phi[part], p[order])
        np.testing.assert_array_equal(got.r[part], rr[order])
        np.testing.assert_array_equal(got.source[part], rows[source[order]])
        rank = np.unique(lay[order], return_inverse=True)[1]  # one bit per layer of the slice
        np.testing.assert_array_equal(got.bit[part], (1 << rank).astype(got.bit.dtype))
        assert got.pad[s] == pad
    assert len(got.phi) > sum(len(m) for m in members)  # copies were made


def test_layer_selection_drops_three_inner_pixel_barrel_layers():
    for profile, pixel_barrel_volume in ((ODD, 17), (GENERIC, 8)):
        used = hough_layer_selection(profile, EtaSliceConfig().excluded_pixel_barrel_layers)
        dropped = [(s.volume_id, s.layer_id) for s, u in zip(profile.layers, used, strict=True) if not u]
        assert dropped == [(pixel_barrel_volume, 2), (pixel_barrel_volume, 4), (pixel_barrel_volume, 6)]
        strips = [u for s, u in zip(profile.layers, used, strict=True) if s.subdetector != SubDetector.PIXEL]
        assert all(strips) and len(strips) == 2 * 6 + 4 + 2 * 6 + 2
    used = hough_layer_selection(ODD, EtaSliceConfig(excluded_pixel_barrel_layers=0).excluded_pixel_barrel_layers)
    assert used.all()


def test_bad_slice_config():
    with pytest.raises(ValueError):
        EtaSliceConfig(half_width=0.0)
