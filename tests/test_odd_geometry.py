"""The ODD replica (acts_hough.detectors.odd): layout, ACTS geometry, ids, layers crossed, real hits.

The layout and real-hit tests are numpy only; the ACTS ones (``acts`` marker) build the
geometry once (a few seconds) and simulate two single muons with Fatras.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from acts_hough.detectors import ODD
from acts_hough.detectors.odd import builder, checks
from acts_hough.detectors.odd import layout as L

from .conftest import EVENT_DISPLAY, GEOMETRY_JSON

#: sensitive modules per volume (ODD: pixel barrel staves 16/32/52/78 x 14, disks 24+36;
#: short-strip staves 40/56/78/102 x 21, disks 3 x 42; long strips 60/80 x 21 x 2 sensors,
#: disks 2 x 48 x 2 sensors)
MODULES_PER_VOLUME = {16: 420, 17: 2492, 18: 420, 23: 756, 24: 5796, 25: 756,
                      28: 1152, 29: 5880, 30: 1152}
LAYERS_PER_VOLUME = {16: 7, 17: 4, 18: 7, 23: 6, 24: 4, 25: 6, 28: 6, 29: 2, 30: 6}


# ------------------------------------------------------------------- layout (numpy)


def test_layout_counts():
    assert len(L.LAYERS) == 48
    assert L.n_surfaces() == 18824
    for v, n in MODULES_PER_VOLUME.items():
        assert L.n_surfaces(v) == n
        assert len(L.layers(v)) == LAYERS_PER_VOLUME[v]


def test_layout_ids_match_the_seeder_profile():
    ours = {(l_.volume_id, l_.layer_id) for l_ in L.LAYERS}
    assert ours == {(s.volume_id, s.layer_id) for s in ODD.layers}
    # the passive pixel end-plates take layer 2 of volume 16 and layer 16 of volume 18
    assert {(d.volume_id, d.layer_id) for d in L.PIXEL_ENDPLATES} == {(16, 2), (18, 16)}
    assert not ours & {(16, 2), (18, 16)}


def test_module_placements_match_the_declared_counts_and_radii():
    for lay in L.LAYERS:
        mods = builder.layer_modules(lay)
        assert len(mods) == lay.n_surfaces
        R = np.array([m.rotation for m in mods])
        assert np.allclose(np.einsum("mji,mjk->mik", R, R), np.eye(3), atol=1e-12)
        assert np.allclose(np.linalg.det(R), 1.0)
        c = np.array([m.centre for m in mods])
        if lay.kind == "barrel":
            r = np.hypot(c[:, 0], c[:, 1])
            assert r.min() >= lay.r_sensor[0] - 1e-3 and r.max() <= lay.r_sensor[1] + 1e-3
            assert abs(c[:, 2]).max() + 0.5 * lay.length == pytest.approx(lay.half_z)
        else:
            assert set(np.round(c[:, 2], 3)) <= set(np.round(z, 3) for r_ in lay.rings for z in r_.z_planes)


def test_layout_equals_the_table_but_the_documented_ring():
    table = json.loads(GEOMETRY_JSON.read_text())
    for t in table["layers"]:
        lay = L.layer(t["volume_id"], t["layer_id"])
        assert lay.n_surfaces == t["n_sensitive_surfaces"]
        assert lay.x0 == t["thickness_x0"]
        if t["kind"] == "barrel":
            assert (lay.r, lay.n_staves, lay.tilt, lay.half_z) == (
                t["r_mm"], t["n_staves_phi"], t["stave_tilt_rad"], t["half_z_mm"])
        else:
            assert lay.z == t["z_mm"]
            for tr, ring in zip(t["rings"], lay.rings, strict=True):
                expected = tr["r_centre_mm"]
                if lay.volume_id in (16, 18) and expected == L.PIXEL_RING1_R_CENTRE_TABLE:
                    expected = L.PIXEL_RING1_R_CENTRE
                assert ring.r_centre == expected
                assert ring.z_planes == tuple(tr["sensor_z_planes_mm"])


def test_real_colliderml_hits_land_on_modules():
    from acts_hough.io.event_display import read_event_display

    events = [read_event_display(f) for f in sorted(EVENT_DISPLAY.glob("event_*.json"))]
    H = np.concatenate([np.column_stack([ev.hits[k] for k in ("x", "y", "z", "volume_id")]) for ev in events])
    for name, vols in L.VOLUMES.items():
        sel = np.isin(H[:, 3], vols)
        d = np.concatenate([checks.hit_distances(v, *H[H[:, 3] == v, :3].T)[0] for v in vols])
        assert sel.sum() > 300
        assert (d < 0.05).mean() >= 0.99, name


def test_material_at_eta0_near_the_reference():
    phi = np.linspace(-math.pi, math.pi, 900, endpoint=False)
    eta = np.linspace(-0.067, 0.067, 900)
    tot = {k: 0.0 for k in L.VOLUMES}
    for lay in L.layers(kind="barrel"):
        x = checks.ray_material(lay, phi, eta).mean()
        assert x == pytest.approx(lay.x0_at_z0, rel=0.12)
        tot[L.subdetector_of(lay.volume_id)] += x
    tot["short_strip"] += L.PST.x0
    for k, v in tot.items():
        assert v == pytest.approx(L.MATERIAL_REFERENCE_ETA0[k], rel=0.1)


# ------------------------------------------------------------------------ ACTS


@pytest.fixture(scope="module")
def odd(odd_setup):
    """The replica at 2 T (``build_odd``), as the chain's detector holds it."""
    from acts_hough.acts.odd_setup import OddSetup

    assert odd_setup.bfieldT == 2.0
    return OddSetup(odd_setup.detector, odd_setup.trackingGeometry, odd_setup.field)


@pytest.mark.acts
def test_geometry_builds_with_odd_ids(odd):
    import acts

    assert odd.detector.build_s < 30
    srf = odd.detector.surfaces()
    sens = [s for s in srf if s.isSensitive]
    counts = {}
    for s in sens:
        g = s.geometryId
        counts.setdefault(g.volume, {}).setdefault(g.layer, 0)
        counts[g.volume][g.layer] += 1
    assert {v: sum(c.values()) for v, c in counts.items()} == MODULES_PER_VOLUME
    for lay in L.LAYERS:
        assert counts[lay.volume_id][lay.layer_id] == lay.n_surfaces
        ids = sorted(s.geometryId.sensitive for s in sens
                     if (s.geometryId.volume, s.geometryId.layer) == (lay.volume_id, lay.layer_id))
        assert ids == list(range(1, lay.n_surfaces + 1))
    # the surfaces are the layout's modules, at the same places, with a thickness
    gctx = acts.GeometryContext.dangerouslyDefaultConstruct()
    for s in sens[::997]:
        mods = checks.layer_modules(s.geometryId.volume, s.geometryId.layer)
        c = s.center(gctx)
        assert np.min(np.linalg.norm(mods.centre - np.array([c[0], c[1], c[2]]), axis=1)) < 1e-6
        assert s.thickness > 0
        assert "HomogeneousSurfaceMaterial" in s.surfaceMaterial.toString()


def _muon_layers(odd, eta, tmp_path, phi=0.3):
    import acts

    from acts_hough.acts.odd_muons import muon_gun_sequence

    s = muon_gun_sequence(odd, tmp_path, pt_gev=(10.0, 10.0), eta=(eta, eta + 1e-6),
                          phi=(phi, phi + 1e-6), randomize_charge=False, interactions=False)
    s.run()
    with open(tmp_path / "event000000000-hits.csv") as f:
        gids = [acts.GeometryIdentifier(int(r["geometry_id"])) for r in csv.DictReader(f)]
    return {(g.volume, g.layer) for g in gids}, len(gids)


@pytest.mark.acts
def test_muon_at_eta0_crosses_every_barrel_layer(odd, tmp_path):
    # eta 0.01, not 0: the pixel staves have a 0.5 mm gap between modules at z = 0
    layers, n = _muon_layers(odd, 0.01, tmp_path)
    assert layers == {(l_.volume_id, l_.layer_id) for l_ in L.layers(kind="barrel")}
    assert n >= 12  # 4 pixel + 4 short strip + 2 x 2 long-strip sensors


@pytest.mark.acts
def test_muon_at_eta25_crosses_pixel_barrel_and_disks_then_short_strip_disks(odd, tmp_path):
    layers, _ = _muon_layers(odd, 2.5, tmp_path)
    expected = {(17, 2), (17, 4), (18, 2), (18, 4), (18, 6), (18, 8),
                (25, 4), (25, 6), (25, 8), (25, 10), (25, 12)}
    assert layers == expected
