import numpy as np
import pytest

from acts_hough import SpacePoints


def _points(n=5, **overrides):
    cols = dict(
        x=np.linspace(100, 500, n),
        y=np.zeros(n),
        z=np.zeros(n),
        volume_id=np.full(n, 24),
        layer_id=np.full(n, 2),
    )
    cols.update(overrides)
    return cols


def test_derived_columns():
    sp = SpacePoints(**_points(x=[3.0, 0.0], y=[4.0, -2.0], z=[1, 2], volume_id=[24, 24], layer_id=[2, 4]))
    assert np.allclose(sp.r, [5.0, 2.0])
    assert np.allclose(sp.phi, [np.arctan2(4, 3), -np.pi / 2])
    assert list(sp.source_index) == [0, 1]
    assert not sp.has_truth


def test_mismatched_lengths_are_named():
    with pytest.raises(ValueError, match="different lengths.*z=4"):
        SpacePoints(**_points(z=np.zeros(4)))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates(bad):
    y = np.zeros(5)
    y[3] = bad
    with pytest.raises(ValueError, match=r"'y' has 1 non-finite.*row 3"):
        SpacePoints(**_points(y=y))


def test_non_integer_layer_ids():
    with pytest.raises(ValueError, match="layer_id"):
        SpacePoints(**_points(layer_id=np.full(5, 2.5)))


def test_two_dimensional_column():
    with pytest.raises(ValueError, match="1-dimensional"):
        SpacePoints(**_points(x=np.zeros((5, 2))))


def test_unknown_layer_key_names_it(seeder):
    sp = SpacePoints(**_points(volume_id=[24, 24, 99, 24, 24], layer_id=[2, 2, 7, 2, 2]))
    with pytest.raises(ValueError, match=r"unknown layer keys.*\(volume 99, layer 7\)"):
        seeder.run(sp)


def test_empty_event_gives_no_seeds(seeder):
    sp = SpacePoints(**_points(n=0), particle_id=np.zeros(0, np.uint64))
    res = seeder.run(sp)
    assert len(res.peaks) == 0 and len(res.seeds) == 0


def test_take_keeps_source_index():
    sp = SpacePoints(**_points(n=6), particle_id=np.arange(6))
    sub = sp.take(np.array([4, 1]))
    assert list(sub.source_index) == [4, 1] and list(sub.particle_id) == [4, 1]


def test_read_only_or_strided_columns_run_the_engine_compiled_for_plain_arrays():
    """Arrow's zero-copy columns are read-only, a table's column strided: numba types both
    apart from a plain array, and the whole engine compiled again (28 s in CI's tests) for
    the events of a Parquet file. SpacePoints and PointColumns hand the kernels one type."""
    from acts_hough import HoughConfig, HoughSeeder
    from acts_hough.detectors import toy
    from acts_hough.hough import pipeline

    rng = np.random.default_rng(3)
    sp = toy.make_event(toy.pileup_like(300, rng), rng).points
    seeder = HoughSeeder(HoughConfig())
    plain = seeder.run(sp)
    n_types = len(pipeline._slices_kernel.signatures)
    table = np.column_stack([sp.x, sp.y])  # strided columns
    cols = {"x": table[:, 0], "y": table[:, 1], "z": sp.z.copy(), "volume_id": sp.volume_id.copy(),
            "layer_id": sp.layer_id.copy()}
    for col in cols.values():
        col.flags.writeable = False  # as Arrow's
    again = seeder.run(SpacePoints(**cols))
    assert len(pipeline._slices_kernel.signatures) == n_types
    assert cols["x"].base is table and not cols["z"].flags.writeable  # the caller's arrays untouched
    assert [again.seeds.points_of(k).tolist() for k in range(len(again.seeds))] == \
        [plain.seeds.points_of(k).tolist() for k in range(len(plain.seeds))]


def test_seed_container_holds_each_seeds_points_and_score():
    # the ACTS adapter's writer, on a real acts.SpacePointContainer
    acts = pytest.importorskip("acts")
    from acts_hough.acts.algorithm import make_seed_container

    container = acts.SpacePointContainer()
    for _ in range(10):
        container.createSpacePoint()
    points = SpacePoints(**_points(n=10)).take(np.arange(9, -1, -1))  # rows map back to 9..0
    offsets, rows = np.array([0, 3, 7]), np.array([0, 1, 2, 3, 4, 5, 6])
    for scores in (np.array([0.25, 0.75], np.float32), None):
        seeds = make_seed_container(container, offsets, rows, points, scores)
        got = [(list(map(int, s.spacePointIndices)), s.quality) for s in seeds]
        assert [g[0] for g in got] == [[9, 8, 7], [6, 5, 4, 3]]
        if scores is not None:
            assert [g[1] for g in got] == [0.25, 0.75]
    with pytest.raises(ValueError, match="3..255 space points"):
        make_seed_container(container, np.array([0, 2]), rows[:2], points)


def test_conversion_by_bisection_reads_the_layers_the_loop_reads(caplog):
    # runs of very different sizes, single points at both ends and in the middle
    pytest.importorskip("acts")
    from acts_hough.acts.convert import SpacePointConverter, layer_run_container

    rng = np.random.default_rng(3)
    keys = [(v, 2 * k) for v in (8, 16, 17, 23) for k in range(1, 6)]
    sizes = [1, *rng.integers(1, 400, len(keys) - 3).tolist(), 1, 1]
    sizes[7] = 1
    container = layer_run_container(list(zip(keys, sizes, strict=True)))
    loop = SpacePointConverter("loop").convert(container)
    converter = SpacePointConverter()
    fast = converter.convert(container)
    assert converter.fallbacks == 0
    for a, b in zip(fast, loop, strict=True):
        np.testing.assert_array_equal(a, b)
    assert sorted(set(zip(fast[3].tolist(), fast[4].tolist(), strict=True))) == sorted(keys)
    # points out of layer order: the loop's answer, and the reason said once
    unordered = layer_run_container([((16, 2), 50), ((8, 2), 50), ((16, 2), 50)])
    with caplog.at_level("WARNING"):
        out = converter.convert(unordered)
    assert converter.fallbacks == 1 and "not ordered by layer key" in caplog.text
    for a, b in zip(out, SpacePointConverter("loop").convert(unordered), strict=True):
        np.testing.assert_array_equal(a, b)
