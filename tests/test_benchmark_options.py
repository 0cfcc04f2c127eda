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
