"""The engine's memory safety: no kernel writes outside an array, whatever the event's
size or the settings allow, and what would exhaust the machine is refused up front.

CI runs this file and tests/test_engine_properties.py a second time with
NUMBA_BOUNDSCHECK=1 and a fresh numba cache (every kernel compiled with bounds checks,
an out-of-range index an IndexError instead of a silent write), with
ACTS_HOUGH_BIG_EVENTS=1, which adds the event of half a million hits.
"""

from __future__ import annotations

import os

import numba
import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.detectors import toy
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.plane import AccumulatorConfig

NO_MODEL = ClassifierConfig(model=None)


def test_bounds_checks_are_on_where_ci_asks_for_them():
    """Where CI asks for bounds-checked kernels, an index out of range must raise: the
    other tests of the run then prove that no kernel writes outside an array."""
    if os.environ.get("NUMBA_BOUNDSCHECK") != "1":
        pytest.skip("NUMBA_BOUNDSCHECK is not set: kernels run unchecked, as in production")

    @numba.njit
    def write_past_the_end(a):
        a[len(a)] = 1

    with pytest.raises(IndexError):
        write_past_the_end(np.zeros(3))


def test_a_flat_plane_of_ties_fits_its_buffers(rng):
    """phi_extension=2000: every point fills 4001 bins per column, whole rows tie, and
    every bin of a row is a maximum (the old n_phi/2 reserve overflowed here)."""
    event = toy.make_event(toy.pileup_like(20, rng), rng)
    config = HoughConfig(accumulator=AccumulatorConfig(phi_extension=2000), classifier=NO_MODEL)
    result = HoughSeeder(config).run(event.points)
    assert len(result.peaks) > 0
    assert result.peaks.offsets[-1] == len(result.peaks.rows)


def test_an_event_above_the_cap_is_refused_with_the_count(rng):
    event = toy.make_event(toy.pileup_like(30, rng), rng)
    config = HoughConfig(max_event_points=100, classifier=NO_MODEL)
    with pytest.raises(ValueError, match=rf"{len(event.points)} space points, more than max_event_points=100"):
        HoughSeeder(config).run(event.points)


@pytest.mark.parametrize("setting", [dict(phi_extension=5000), dict(n_phi=1 << 17)])
def test_settings_that_would_overflow_a_buffer_are_refused_before_any_work(setting):
    with pytest.raises(ValueError, match="accumulator"):
        HoughConfig(accumulator=AccumulatorConfig(**setting))


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("ACTS_HOUGH_BIG_EVENTS") != "1",
                    reason="set ACTS_HOUGH_BIG_EVENTS=1 (CI's bounds-checked step does): ~1 min")
def test_half_a_million_hits_run_inside_their_arrays():
    """Pile-up of about 1000 (5 x 10^5 hits): the event that aborted the process with
    heap corruption runs, and every peak's points are rows of the event."""
    rng = np.random.default_rng(1)
    event = toy.make_event(toy.pileup_like(50000, rng), rng)
    assert len(event.points) > 400_000
    result = HoughSeeder(HoughConfig(classifier=NO_MODEL)).run(event.points)
    assert len(result.seeds) > 0
    assert 0 <= result.peaks.rows.min() and result.peaks.rows.max() < len(event.points)
    assert result.seeds.offsets[-1] == len(result.seeds.rows)
