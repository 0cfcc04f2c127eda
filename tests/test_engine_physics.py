"""The whole engine on exact helices through the ODD layers (acts_hough.detectors.toy)."""

import json
import math

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors.odd import ODD_BARRELS, ODD_DISKS
from acts_hough.detectors.toy import make_event, particle_gun, pileup_like
from acts_hough.edm import Particles
from acts_hough.hough.metrics import associate, evaluate_peaks
from acts_hough.hough.slicing import PAPER_SLICE_CENTRES, PAPER_SLICE_HALF_WIDTH

from .conftest import GEOMETRY_JSON

BOUNDARIES = [c + PAPER_SLICE_HALF_WIDTH for c in PAPER_SLICE_CENTRES[:-1]]


def _single(pt, eta, phi, q, z0=0.0):
    return Particles(np.array([1], np.uint64), np.array([q]), np.array([pt]), np.array([eta]),
                     np.array([phi]), np.array([z0]))


def _found_and_fakes(seeder, event):
    res = seeder.run(event.points)
    owner = associate(res.peaks.offsets, res.peaks.rows, event.points.particle_id)
    return res, int((owner == 1).sum()), int((owner == 0).sum())


ETAS = sorted({round(e, 4) for e in np.linspace(-2.95, 2.95, 12)} | {round(b, 4) for b in BOUNDARIES[::2]})


@pytest.mark.parametrize("eta", ETAS)
def test_single_particles_found_everywhere(seeder, rng, eta):
    for pt in (1.0, 7.0, 100.0):
        for q in (-1.0, 1.0):
            for phi in (-math.pi + 1e-4, math.pi - 1e-4, 0.4):
                ev = make_event(_single(pt, eta, phi, q), rng)
                res, found, fakes = _found_and_fakes(seeder, ev)
                assert found >= 1 and fakes == 0, (pt, eta, phi, q)
                seed = res.seeds.points_of(0)
                assert len(seed) >= 3
                assert np.all(np.diff(ev.points.r[seed]) > 0)  # innermost first
                assert np.all(ev.points.particle_id[seed] == 1)


def test_peak_parameters_match_the_particle(seeder, rng):
    for pt, q, phi in ((2.0, 1, 1.0), (40.0, -1, -2.5), (1.2, -1, 3.1)):
        ev = make_event(_single(pt, 0.6, phi, q), rng)
        res, found, _ = _found_and_fakes(seeder, ev)
        k = int(np.argmax(res.peaks.n_layers))
        assert abs(res.peaks.qpt[k] - q / pt) < 0.012
        assert abs(math.remainder(res.peaks.phi[k] - phi, 2 * math.pi)) < 0.004


def test_gun_with_vertex_spread_matches_paper_figures(seeder, rng):
    perfs = []
    for _ in range(60):
        ev = make_event(particle_gun(1, rng, z0_sigma=55.5), rng)
        perfs.append(evaluate_peaks(seeder.run(ev.points).peaks, ev.points, ev.particles, seeder.profile)["finding"])
    from acts_hough.hough.metrics import PeakPerformance

    s = PeakPerformance.concatenate(perfs).summary()
    assert s["fake_rate"] == 0.0
    assert s["technical_efficiency"] >= 0.95  # holes at |eta| ~ 1.2 for |z0| ~ 150 mm
    # the paper: about 2 (4 at high |eta|); the r-z test and ridge merging leave fewer
    assert 1.0 <= s["peaks_per_particle"] <= 3.0


def test_two_close_tracks_are_separated(seeder, rng):
    # same eta, 10 mrad apart in phi, opposite charges of 10 GeV
    parts = Particles(np.array([1, 2], np.uint64), np.array([1.0, -1.0]), np.array([10.0, 10.0]),
                      np.array([0.3, 0.3]), np.array([0.5, 0.51]), np.zeros(2))
    ev = make_event(parts, rng)
    res = seeder.run(ev.points)
    owner = associate(res.peaks.offsets, res.peaks.rows, ev.points.particle_id)
    assert {1, 2} <= set(owner.tolist())
    # and two same-charge stiff tracks 3 mrad apart
    parts.charge[:] = 1.0
    parts.pt[:] = 50.0
    parts.phi[1] = 0.503
    ev = make_event(parts, rng)
    owner = associate(*(lambda r: (r.peaks.offsets, r.peaks.rows))(seeder.run(ev.points)), ev.points.particle_id)
    assert {1, 2} <= set(owner.tolist())


def test_threads_and_reruns_give_identical_output(rng):
    ev = make_event(pileup_like(1500, rng), rng, n_noise=500)
    one = HoughSeeder(HoughConfig(keep_windows=True)).run(ev.points)
    two = HoughSeeder(HoughConfig(keep_windows=True, n_threads=2)).run(ev.points)
    again = HoughSeeder(HoughConfig(keep_windows=True)).run(ev.points)
    for other in (two, again):
        for name in ("slice", "qpt_bin", "phi_bin", "n_layers", "offsets", "rows"):
            assert np.array_equal(getattr(one.peaks, name), getattr(other.peaks, name)), name
        assert np.array_equal(one.seeds.rows, other.seeds.rows)
        assert np.array_equal(one.windows.images, other.windows.images)
    assert len(one.peaks) > 0 and one.windows.images.shape == (len(one.peaks), 32, 32)


def test_windows_are_centred_on_their_peaks(rng):
    ev = make_event(pileup_like(300, rng), rng)
    res = HoughSeeder(HoughConfig(keep_windows=True)).run(ev.points)
    assert np.array_equal(res.windows.images[:, 16, 16], res.peaks.n_layers.astype(np.float32))
    assert np.allclose(res.windows.qpt, res.peaks.qpt)


def test_toy_layers_are_the_odd_table():
    table = json.loads(GEOMETRY_JSON.read_text())["layers"]
    barrels = {(b["volume_id"], b["layer_id"]): (b["r_mm"], b["half_z_mm"]) for b in table if b["kind"] == "barrel"}
    disks = {(d["volume_id"], d["layer_id"]): (d["z_mm"], d["rmin_mm"], d["rmax_mm"]) for d in table if d["kind"] == "endcap"}
    assert {(v, ly): (r, hz) for v, ly, r, hz, _ in ODD_BARRELS} == barrels
    assert {(v, ly): (z, a, b) for v, ly, z, a, b, _ in ODD_DISKS} == disks


class _ByLayers:
    """A stand-in classifier with a real decision rule: more layers, higher score."""

    threshold = 0.5

    def __call__(self, windows):
        return (windows.images[:, 16, 16] >= 7).astype(np.float32)


def test_classifier_on_seeded_peaks_gives_the_same_seeds(rng):
    ev = make_event(pileup_like(1500, rng), rng, n_noise=500)
    every = HoughSeeder(HoughConfig(), classifier=_ByLayers()).run(ev.points)
    seeded = HoughSeeder(HoughConfig(classify="seeded"), classifier=_ByLayers()).run(ev.points)
    assert len(seeded.windows) < len(every.windows) == len(every.peaks)
    assert np.array_equal(every.seeds.rows, seeded.seeds.rows)
    assert np.array_equal(every.seeds.peak, seeded.seeds.peak)
    # kept peaks have 7+ layers; seeds come best score first and only from kept peaks
    assert np.all(every.peaks.n_layers[every.peaks.kept] >= 7)
    assert np.all(every.peaks.kept[every.seeds.peak])
    assert 0 < len(every.seeds) < len(HoughSeeder(HoughConfig()).run(ev.points).seeds)
