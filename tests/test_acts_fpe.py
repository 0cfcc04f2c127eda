"""The Hough algorithm inside ACTS's FPE monitor: an underflow (a network sure of a
window rounds a probability to 0 in onnxruntime) must not stop the run; the other traps
stay. Found on ttbar PU200 event 37 of seed 31012: 'Encountered 1 unmasked FPEs'
(FLTUND in onnxruntime, HoughSeedingAlgorithm), no output written."""

from __future__ import annotations

import numpy as np
import pytest

acts_examples = pytest.importorskip("acts.examples")

from acts_hough.acts.fpe import underflow_trapped, underflow_untrapped  # noqa: E402

TINY = np.full(8, -100.0, np.float32)  # exp() of these is below float32's smallest normal


def _underflows(block) -> int:
    with acts_examples.FpeMonitor.context() as monitor:
        block()
        return monitor.result.count(acts_examples.FpeType.FLTUND)


def test_acts_monitor_counts_an_underflow():
    # the control: without the guard, the monitor sees the underflow (and would stop a run)
    assert _underflows(lambda: np.exp(TINY)) >= 1


def test_an_underflow_in_the_guard_is_not_counted_and_the_trap_comes_back():
    def guarded():
        assert underflow_trapped()
        with underflow_untrapped():
            assert not underflow_trapped()
            np.exp(TINY)
        assert underflow_trapped()

    assert _underflows(guarded) == 0
    # after the guard, an underflow is trapped again
    assert _underflows(lambda: (guarded(), np.exp(TINY))) >= 1


def test_the_guard_leaves_the_other_traps_on():
    with acts_examples.FpeMonitor.context() as monitor:
        with underflow_untrapped(), np.errstate(over="ignore"):  # numpy's own warning aside
            np.full(8, 1e38, np.float32) * np.float32(10.0)  # overflow
        assert monitor.result.count(acts_examples.FpeType.FLTOVF) >= 1


def test_outside_acts_the_guard_changes_nothing():
    assert not underflow_trapped()  # no monitor: nothing trapped
    with underflow_untrapped():
        assert not underflow_trapped()
    assert not underflow_trapped()
