import pathlib

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder

REPO = pathlib.Path(__file__).resolve().parents[1]
#: the data the tests need, in the repository (origin and licences in tests/data/README.md)
DATA = REPO / "tests" / "data"
GEOMETRY_JSON = DATA / "odd_tracker_geometry.json"
EVENT_DISPLAY = DATA / "colliderml_event_display"


#: skip reasons of the tests that need an optional extra (CI installs them and reruns)
NEEDS_TRAIN = "needs the train extra (torch, onnx): pip install 'acts-hough[train]'"
NEEDS_DASK = "needs the dask extra: pip install 'acts-hough[dask]'"


@pytest.fixture(scope="session")
def seeder():
    return HoughSeeder(HoughConfig())


@pytest.fixture(scope="session")
def odd_setup():
    """The ODD as the chain builds it (``getDetector("odd")``: the replica at 2 T, its
    digitization and selections), built once for the tests that read its geometry
    (about 5 s a build); none of them changes it."""
    pytest.importorskip("acts")
    pytest.importorskip("acts.json")  # the replica reads its modules from JSON
    from acts_hough.acts.detector import getDetector

    return getDetector("odd")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def layered_points(rng, n, n_layers, pitch_mm, spread_mm, n_at_pi=0):
    """Random (r, phi, layer): layers pitch_mm apart from r = 170 mm, some points crowding phi = +pi."""
    layer = rng.integers(0, n_layers, n)
    r = 170.0 + pitch_mm * layer + rng.uniform(-spread_mm, spread_mm, n)
    phi = rng.uniform(-np.pi, np.pi, n)
    phi[:n_at_pi] = rng.uniform(np.pi - 0.02, np.pi, n_at_pi)
    return r, phi, layer


def other_engine_warning():
    """The seeder's warning for a model whose card records other engine settings (or
    none): expected where a test changes them on purpose (warnings are errors). On a
    detector or field the network was not trained on (ColliderML's 3 T) the seeder says
    that instead, and runs without it."""
    return pytest.warns(UserWarning, match="was trained on windows of another|its card does not say"
                                           "|was not trained here")


def sigint_as_in_a_terminal():
    """``preexec_fn`` of a command a test stops with SIGINT: a suite started in the
    background (``cmd &`` in a script, nohup) inherits SIGINT ignored, and Python then
    leaves it ignored; the command gets it as a terminal would give it."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_DFL)
