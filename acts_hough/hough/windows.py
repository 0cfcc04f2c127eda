"""Windows: the 32 x 32 crop of the plane around each peak, the classifier's input.

The peak sits at row/column ``size // 2`` of its window (16, 16 for the default).
Rows run along q/pT and are zero-padded beyond the plane's q/pT edges; columns run
along phi and wrap around at +-pi, as the plane itself does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np


@dataclass(frozen=True)
class WindowConfig:
    size: int = 32

    def __post_init__(self):
        if self.size < 2:
            raise ValueError("window size must be at least 2")


@numba.njit(nogil=True, cache=True)
def _crop_kernel(plane, qi, pj, size, out):
    n_qpt, n_phi = plane.shape
    half = size // 2
    for k in range(len(qi)):
        j0 = pj[k] - half
        contiguous = j0 >= 0 and j0 + size <= n_phi
        for a in range(size):
            i = qi[k] - half + a
            if i < 0 or i >= n_qpt:
                out[k, a, :] = 0
            elif contiguous:
                # explicit unsigned loops: a slice assignment costs index arithmetic per bin
                src = plane[np.uint64(i)]
                dst = out[np.uint64(k), np.uint64(a)]
                for b in range(np.uint64(size)):
                    dst[b] = src[np.uint64(j0) + b]
            else:
                for b in range(size):
                    j = j0 + b
                    if j < 0:
                        j += n_phi
                    elif j >= n_phi:
                        j -= n_phi
                    out[k, a, b] = plane[i, j]


def extract_windows(plane: np.ndarray, qpt_bin, phi_bin, config: WindowConfig = WindowConfig()):
    """(N, size, size) crops of ``plane`` (same dtype) centred on the given bins."""
    qi = np.asarray(qpt_bin, dtype=np.int64)
    pj = np.asarray(phi_bin, dtype=np.int64)
    out = np.empty((len(qi), config.size, config.size), dtype=plane.dtype)
    _crop_kernel(plane, qi, pj, config.size, out)
    return out
