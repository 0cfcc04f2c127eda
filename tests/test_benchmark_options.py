"""The benchmarks that run ``acts-hough process`` hand it the options after ``--``."""

import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def _import(name):
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        return __import__(name)
    finally:
        sys.path.remove(str(REPO / "benchmarks"))


def test_options_after_double_dash_go_to_process():
    split = _import("dask_speed").split_process_options
    assert split(["a", "b", "--repeat", "3"]) == (["a", "b", "--repeat", "3"], [])
    assert split(["a", "--", "--preset", "none", "--set", "peaks.threshold=6"]) == \
        (["a"], ["--preset", "none", "--set", "peaks.threshold=6"])
    assert split(["a", "--", "--", "x"]) == (["a"], ["--", "x"])  # only the first one cuts
    assert _import("scale_run").split_process_options is split  # one parser for both


def _runs(totals, fill):
    return [{"events": [{"total_s": t, "stages_s": {"fill": f}, "updates": 1000} for t, f in zip(ts, fs, strict=True)]}
            for ts, fs in zip(totals, fill, strict=True)]


def test_engine_compare_takes_each_events_minimum_and_the_mean_ratio():
    import numpy as np
    import pytest

    ec = _import("engine_compare")
    before = ec.per_event_minimum(_runs([[3.0, 4.0], [2.0, 5.0]], [[1.0, 1.0], [1.0, 2.0]]))
    after = ec.per_event_minimum(_runs([[1.0, 2.0], [1.5, 2.5]], [[0.5, 0.5], [0.4, 0.5]]))
    np.testing.assert_array_equal(before["total"], [2.0, 4.0])  # the faster round of each event
    np.testing.assert_array_equal(after["stages"]["fill"], [0.4, 0.5])
    text, ratio = ec.table("sample", before, after)
    np.testing.assert_allclose(ratio, [2.0, 2.0])
    assert "speed-up per event: 2.000 +- 0.000" in text
    with pytest.raises(SystemExit, match="is not an acts-hough source tree"):
        ec.main([str(REPO / "tests"), str(REPO), "--dataset", "x.parquet"])


def test_conversion_benchmark_checks_the_bisection_against_the_loop(capsys):
    import pytest

    pytest.importorskip("acts")
    assert _import("conversion_speed").main(["--points", "400", "--runs", "9", "--repeat", "1"]) == 0
    out = capsys.readouterr().out
    assert "400 space points in 9 layer runs" in out and "columns agree: True" in out
