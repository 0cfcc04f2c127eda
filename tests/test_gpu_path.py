"""The torch (GPU) accumulator against the numba CPU path, on whatever device is present."""

import numpy as np
import pytest

from acts_hough import AccumulatorConfig, qpt_bin_edges
from acts_hough.accumulator import fill_and_find_maxima

from .conftest import NEEDS_TRAIN, layered_points

pytestmark = pytest.mark.extra
torch = pytest.importorskip("torch", reason=NEEDS_TRAIN)

from acts_hough.gpu import TorchAccumulator, default_device  # noqa: E402


@pytest.mark.parametrize("cfg", [AccumulatorConfig(), AccumulatorConfig(exact=False, phi_extension=1)])
def test_torch_accumulator_matches_the_cpu_kernels(rng, cfg):
    r, phi, layer = layered_points(rng, 2500, 9, 100.0, 30.0, n_at_pi=60)
    edges = qpt_bin_edges(cfg)
    cpu = fill_and_find_maxima(phi, r, layer, edges, cfg, 4, 1)
    dev = TorchAccumulator(cfg, device=default_device()).run(phi, r, layer, edges, 4, 1)
    assert np.array_equal(cpu[0], dev[0])  # the planes, bin for bin
    assert np.array_equal(cpu[1], dev[1]) and np.array_equal(cpu[2], dev[2]) and len(cpu[1]) > 20
    assert np.array_equal(cpu[3], dev[3])
    for k in range(len(cpu[1])):
        a = sorted(cpu[4][cpu[3][k]:cpu[3][k + 1]])
        b = sorted(dev[4][dev[3][k]:dev[3][k + 1]])
        assert a == b


def test_empty_slice():
    out = TorchAccumulator(device="cpu").run(np.zeros(0), np.zeros(0), np.zeros(0, int), qpt_bin_edges(), 5)
    assert out[0].shape == (256, 7000) and len(out[1]) == 0
