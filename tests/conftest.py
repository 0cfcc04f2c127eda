import pathlib

import numpy as np
import pytest

from acts_hough import HoughConfig, HoughSeeder

REPO = pathlib.Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
GEOMETRY_JSON = SHARED / "data" / "odd_tracker_geometry.json"


@pytest.fixture(scope="session")
def seeder():
    return HoughSeeder(HoughConfig())


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)
