"""CSR tables: groups of rows (the points of each peak, of each seed) as offsets + rows."""

from __future__ import annotations

import numpy as np


def csr_take(offsets, rows, idx):
    """The CSR sub-table of the groups ``idx`` (in that order)."""
    idx = np.asarray(idx, dtype=np.int64)
    starts = offsets[idx]
    lengths = offsets[idx + 1] - starts
    new_offsets = np.zeros(len(idx) + 1, dtype=np.int64)
    np.cumsum(lengths, out=new_offsets[1:])
    gather = np.repeat(starts - new_offsets[:-1], lengths) + np.arange(new_offsets[-1])
    return new_offsets, rows[gather]
