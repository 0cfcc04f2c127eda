"""The accumulator and the local maxima in torch, for GPUs (and the CPU as fallback).

The same arithmetic as the numba kernels of ``acts_hough.hough.fill`` (float64 curve
positions, the same series for asin, the same spans), written as tensor
operations so that a CUDA device runs them without any per-point loop:

* distinct-layer counting is an occupancy tensor (layer, q/pT, phi) of booleans
  filled by scatter, summed over layers;
* local maxima are a max-pool with circular padding in phi;
* the points of each maximum are a membership test of every (point, column,
  bin) update against the maxima's bin indices.

``torch`` is only needed here (the ``train`` extra installs it). The CPU path of
the engine stays the default; ``TorchAccumulator(device="cpu")`` is what the
tests compare with it when no GPU is present.
"""

from __future__ import annotations

import math

import numpy as np

from acts_hough.hough.fill import _with_wrap_copies
from acts_hough.hough.plane import AccumulatorConfig, _qpt_samples


def _torch():
    from acts_hough.extras import require

    return require("torch", "acts_hough.hough.torchfill (the torch accumulator)")


def default_device() -> str:
    torch = _torch()
    return "cuda" if torch.cuda.is_available() else "cpu"


class TorchAccumulator:
    """fill + local maxima + their points for one slice, on ``device``."""

    def __init__(self, config: AccumulatorConfig = AccumulatorConfig(), device: str | None = None):
        self.config = config
        self.device = device or default_device()

    def _positions(self, phi, r_a, qpt, pad, inv_dphi):
        """(n, n_samples) phi-bin coordinates, as _curve_position / fill._row_bins."""
        torch = _torch()
        x = r_a[:, None] * qpt[None, :]
        if self.config.exact:
            x2 = x * x
            series = x * (1.0 + x2 * (1.0 / 6.0 + x2 * (3.0 / 40.0 + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))))
            ax = x.abs()
            off = torch.where(ax < 0.6, series, torch.asin(x.clamp(-1.0, 1.0)))
            reachable = ax < 1.0
        else:
            off = x
            reachable = torch.ones_like(x, dtype=torch.bool)
        pos = (phi[:, None] + math.pi + off) * inv_dphi + pad
        return torch.where(reachable, pos, torch.full_like(pos, -1.0e9))

    def _updates(self, phi, r, layer):
        """Flattened (point, row, padded bin) of every update the fill makes."""
        torch = _torch()
        cfg = self.config
        phi_np, r_np, layer_np, source, pad = _with_wrap_copies(
            np.asarray(phi, np.float64), np.asarray(r, np.float64), np.asarray(layer, np.int64), cfg
        )
        dev = self.device
        phi_t = torch.as_tensor(phi_np, dtype=torch.float64, device=dev)
        r_a = torch.as_tensor(r_np, dtype=torch.float64, device=dev) * cfg.curvature_constant
        samples = torch.as_tensor(_qpt_samples(self._edges, cfg), dtype=torch.float64, device=dev)
        width = cfg.n_phi + 2 * pad
        inv_dphi = cfg.n_phi / (2.0 * math.pi)
        pos = self._positions(phi_t, r_a, samples, pad, inv_dphi)
        if cfg.line_mode == "centre":
            a = b = pos
        else:
            a, b = pos[:, :-1], pos[:, 1:]
        bad = (a < -1.0e8) | (b < -1.0e8)
        ext = cfg.phi_extension
        jlo = (torch.minimum(a, b).to(torch.int64) - ext).clamp(min=0)
        jhi = (torch.maximum(a, b).to(torch.int64) + ext).clamp(max=width - 1)
        span = int((jhi - jlo + 1).masked_fill(bad, 0).max())
        steps = torch.arange(max(span, 1), device=dev)
        j = jlo[..., None] + steps  # (n, rows, span)
        valid = (j <= jhi[..., None]) & ~bad[..., None]
        n, rows = jlo.shape
        point = torch.arange(n, device=dev)[:, None, None].expand(n, rows, len(steps))
        row = torch.arange(rows, device=dev)[None, :, None].expand(n, rows, len(steps))
        layer_t = torch.as_tensor(layer_np, device=dev)
        return (point[valid], row[valid], j[valid], layer_t, torch.as_tensor(source, device=dev),
                pad, width, rows)

    def run(self, phi, r, layer, qpt_edges, threshold: int, neighbourhood: int = 1):
        """(plane, qpt_bin, phi_bin, offsets, rows) as acts_hough.hough.fill.fill_and_find_maxima."""
        torch = _torch()
        cfg = self.config
        self._edges = np.asarray(qpt_edges, np.float64)
        n_qpt = len(qpt_edges) - 1
        if len(phi) == 0:
            empty = np.zeros(0, np.int32)
            return (np.zeros((n_qpt, cfg.n_phi), np.uint8), empty, empty,
                    np.zeros(1, np.int64), np.zeros(0, np.int64))
        point, row, j, layer_t, source, pad, width, rows = self._updates(phi, r, layer)
        n_layers = int(layer_t.max()) + 1
        occupied = torch.zeros(n_layers * rows * width, dtype=torch.bool, device=self.device)
        occupied[(layer_t[point] * rows + row) * width + j] = True
        padded = occupied.view(n_layers, rows, width).sum(0, dtype=torch.int32)
        plane = padded[:, pad : pad + cfg.n_phi]
        # local maxima: max-pool, circular in phi, -1 beyond the q/pT edges
        w = neighbourhood
        ext = torch.cat([plane[:, -w:], plane, plane[:, :w]], dim=1).to(torch.float32)
        pooled = torch.nn.functional.max_pool2d(
            ext[None, None], kernel_size=2 * w + 1, stride=1, padding=(w, 0)
        )[0, 0]
        is_max = (plane >= threshold) & (plane.to(torch.float32) >= pooled)
        qi, pj = torch.nonzero(is_max, as_tuple=True)  # row-major: the CPU scan order
        # points of each maximum: updates that land on a maximum's bin
        bin_of_max = torch.full((rows * width,), -1, dtype=torch.int64, device=self.device)
        bin_of_max[qi * width + pj + pad] = torch.arange(len(qi), device=self.device)
        hit = bin_of_max[row * width + j]
        sel = hit >= 0
        cand = hit[sel]
        pts = source[point[sel]]
        order = torch.argsort(cand * (len(phi) + 1) + pts)
        cand, pts = cand[order], pts[order]
        counts = torch.bincount(cand, minlength=len(qi))
        offsets = torch.zeros(len(qi) + 1, dtype=torch.int64, device=self.device)
        offsets[1:] = torch.cumsum(counts, 0)
        return (plane.to(torch.uint8).cpu().numpy(), qi.to(torch.int32).cpu().numpy(),
                pj.to(torch.int32).cpu().numpy(), offsets.cpu().numpy(), pts.cpu().numpy())
