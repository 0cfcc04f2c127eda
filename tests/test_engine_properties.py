"""Property-based tests of the engine (hypothesis): random valid events never crash
it, and its seeds always keep their contract.

The examples are derandomized (the same ones on every run and machine) and few
enough for CI; ``HYPOTHESIS_EXAMPLES`` raises the count for a longer hunt, e.g.
``HYPOTHESIS_EXAMPLES=2000 pytest tests/test_engine_properties.py``.
"""

from __future__ import annotations

import math
import os
import warnings

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis", reason="needs hypothesis: pip install -e '.[dev]'")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from acts_hough.detectors import toy  # noqa: E402
from acts_hough.edm import Particles, SpacePoints  # noqa: E402
from acts_hough.hough.config import HoughConfig  # noqa: E402
from acts_hough.hough.layers import get_profile  # noqa: E402
from acts_hough.hough.seeder import HoughSeeder  # noqa: E402

PROFILE = get_profile("odd")
LAYER_KEYS = np.array([(s.volume_id, s.layer_id) for s in PROFILE.layers])
EXAMPLES = int(os.environ.get("HYPOTHESIS_EXAMPLES", "25"))
SETTINGS = settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])

SEEDERS = {n: HoughSeeder(HoughConfig(n_threads=n)) for n in (1, 2)}


@st.composite
def events(draw):
    """Tracks (toy helices through the ODD layers), uniform noise, odd points (on
    the axis, at phi = +-pi, far away, exactly repeated) and shuffled rows."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    n_tracks = draw(st.integers(0, 8))
    parts = Particles(
        particle_id=np.arange(1, n_tracks + 1, dtype=np.uint64),
        charge=rng.choice([-1.0, 1.0], n_tracks),
        pt=np.exp(rng.uniform(math.log(draw(st.sampled_from([0.3, 0.5, 1.0]))), math.log(200.0), n_tracks)),
        eta=rng.uniform(-3.5, 3.5, n_tracks),
        phi=rng.choice([-math.pi, math.pi, 0.0, rng.uniform(-math.pi, math.pi)], n_tracks)
        if draw(st.booleans()) else rng.uniform(-math.pi, math.pi, n_tracks),
        vz=rng.uniform(-250.0, 250.0, n_tracks),
    )
    p = toy.make_event(parts, rng, n_noise=draw(st.integers(0, 400))).points
    cols = [p.x, p.y, p.z, p.volume_id, p.layer_id]
    n_odd = draw(st.integers(0, 12))
    if n_odd:
        keys = LAYER_KEYS[rng.integers(0, len(LAYER_KEYS), n_odd)]
        kind = rng.integers(0, 4, n_odd)
        r = np.where(kind == 0, 0.0, np.where(kind == 3, 1e5, rng.uniform(20, 1100, n_odd)))
        phi = np.where(kind == 1, math.pi, rng.uniform(-math.pi, math.pi, n_odd))
        z = np.where(kind == 2, 0.0, rng.uniform(-3000, 3000, n_odd))
        cols = [np.concatenate([c, v]) for c, v in
                zip(cols, (r * np.cos(phi), r * np.sin(phi), z, keys[:, 0], keys[:, 1]), strict=True)]
    n = len(cols[0])
    rows = np.arange(n)
    if n and draw(st.booleans()):  # exact duplicates of some rows
        rows = np.concatenate([rows, rng.integers(0, n, draw(st.integers(1, 30)))])
    if draw(st.booleans()):
        rows = rng.permutation(rows)
    return SpacePoints(*(c[rows] for c in cols))


def _same_result(a, b):
    for name in ("offsets", "rows", "peak", "fallback"):
        np.testing.assert_array_equal(getattr(a.seeds, name), getattr(b.seeds, name))
    for name in ("slice", "qpt_bin", "phi_bin", "n_layers", "offsets", "rows", "score", "kept"):
        np.testing.assert_array_equal(getattr(a.peaks, name), getattr(b.peaks, name))


@SETTINGS
@given(events())
def test_random_valid_events_give_seeds_that_keep_their_contract(points):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # hot spots may be reported
        result = SEEDERS[1].run(points)
        again = SEEDERS[2].run(points)
    seeds, peaks = result.seeds, result.peaks
    n = len(points)
    assert seeds.offsets[0] == 0 and np.all(np.diff(seeds.offsets) >= 0)
    assert seeds.offsets[-1] == len(seeds.rows)
    assert np.all((seeds.rows >= 0) & (seeds.rows < n))  # only input rows
    assert np.all((seeds.peak >= 0) & (seeds.peak < len(peaks)))
    assert np.all(peaks.kept[seeds.peak])
    layer = PROFILE.layer_index(points.volume_id, points.layer_id)
    cfg = SEEDERS[1].config.seeds
    for k in range(len(seeds)):
        rows = seeds.points_of(k)
        assert cfg.min_points <= len(rows) <= cfg.max_points
        assert len(np.unique(layer[rows])) == len(rows)  # one point per layer
        assert np.all(np.diff(points.r[rows]) >= 0)  # innermost first
    assert np.all((peaks.rows >= 0) & (peaks.rows < n))
    _same_result(result, again)  # the slices' thread pool changes nothing


def test_an_empty_event_is_not_an_error():
    empty = SpacePoints(np.zeros(0), np.zeros(0), np.zeros(0), np.zeros(0, int), np.zeros(0, int))
    result = SEEDERS[1].run(empty)
    assert len(result.seeds) == 0 and len(result.peaks) == 0
