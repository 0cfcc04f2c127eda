"""The torch (GPU) accumulator against the numba CPU path, on whatever device is present."""

import numpy as np
import pytest

from acts_hough import AccumulatorConfig
from acts_hough.edm import PeakPoints, PointColumns
from acts_hough.hough.fill import fill_and_find_maxima
from acts_hough.hough.plane import qpt_bin_edges

from .conftest import NEEDS_TRAIN, layered_points

pytestmark = pytest.mark.extra
torch = pytest.importorskip("torch", reason=NEEDS_TRAIN)

from acts_hough.hough.torchfill import TorchAccumulator, default_device  # noqa: E402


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


def test_the_finder_after_the_torch_accumulator_is_the_cpu_finder(rng):
    """Plateaux, the r-z test and ridge merging run on the accumulator's output: fed the
    torch path's maxima and points they give the CPU path's peaks."""
    from acts_hough.edm import csr_take
    from acts_hough.hough.plateaux import cluster_plateaux
    from acts_hough.hough.ridges import merge_ridges
    from acts_hough.hough.rzcheck import rz_consistent

    cfg = AccumulatorConfig()
    r, phi, layer = layered_points(rng, 2500, 9, 100.0, 30.0, n_at_pi=60)
    z = rng.uniform(-300, 300, len(r))
    edges = qpt_bin_edges(cfg)
    centres = 0.5 * (edges[1:] + edges[:-1])

    def finder(out):
        plane, qi, pj, offsets, rows = out
        rep, _ = cluster_plateaux(plane, qi, pj)
        qi, pj = qi[rep], pj[rep]
        offsets, rows = csr_take(offsets, rows, rep)
        # rows of one bin in a canonical order (the two paths group them differently)
        rows = np.concatenate([np.sort(rows[offsets[k]:offsets[k + 1]]) for k in range(len(qi))])
        ok, on_line = rz_consistent(PeakPoints(offsets, rows, centres[qi], np.zeros(len(qi))),
                                    PointColumns(r, z, np.zeros(len(r)), layer, None), (-0.23, 0.23), 150.0,
                                    cfg.curvature_constant, 4)
        into = merge_ridges(qi, pj, on_line.astype(np.int64) * 256 + plane[qi, pj], offsets, rows,
                            edges, cfg.n_phi)
        return qi, pj, ok, into

    cpu = finder(fill_and_find_maxima(phi, r, layer, edges, cfg, 4, 1))
    dev = finder(TorchAccumulator(cfg, device=default_device()).run(phi, r, layer, edges, 4, 1))
    for a, b in zip(cpu, dev, strict=True):
        assert np.array_equal(a, b)
    assert len(cpu[0]) > 20
