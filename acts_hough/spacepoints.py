"""Columnar space-point input of the engine."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .detector import check_id_range


@dataclass
class SpacePoints:
    """Space points of one event, one entry per point.

    x, y, z are global positions in mm; (volume_id, layer_id) is the ACTS layer key;
    ``source_index`` is the index of each point in the container it came from (so seeds
    can point back into it; defaults to 0..n-1); ``particle_id`` is the optional truth
    particle of each point (0 = no particle, noise).
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    volume_id: np.ndarray
    layer_id: np.ndarray
    source_index: np.ndarray | None = None
    particle_id: np.ndarray | None = None
    r: np.ndarray = field(init=False, repr=False)
    phi: np.ndarray = field(init=False, repr=False)

    def __post_init__(self):
        self.x = _float_column("x", self.x)
        self.y = _float_column("y", self.y)
        self.z = _float_column("z", self.z)
        n = len(self.x)
        self.volume_id = _int_column("volume_id", self.volume_id, np.int32, check_id_range)
        self.layer_id = _int_column("layer_id", self.layer_id, np.int32, check_id_range)
        if self.source_index is None:
            self.source_index = np.arange(n, dtype=np.int64)
        else:
            self.source_index = _int_column("source_index", self.source_index, np.int64)
        if self.particle_id is not None:
            self.particle_id = _int_column("particle_id", self.particle_id, np.uint64)
        lengths = {
            name: len(getattr(self, name))
            for name in ("x", "y", "z", "volume_id", "layer_id", "source_index", "particle_id")
            if getattr(self, name) is not None
        }
        if len(set(lengths.values())) > 1:
            detail = ", ".join(f"{k}={v}" for k, v in lengths.items())
            raise ValueError(f"space point columns have different lengths: {detail}")
        for name in ("x", "y", "z"):
            col = getattr(self, name)
            bad = ~np.isfinite(col)
            if bad.any():
                first = int(np.flatnonzero(bad)[0])
                raise ValueError(
                    f"space point column {name!r} has {int(bad.sum())} non-finite values "
                    f"(NaN or inf), first at row {first}"
                )
        self.r = np.hypot(self.x, self.y)
        self.phi = np.arctan2(self.y, self.x)

    def __len__(self) -> int:
        return len(self.x)

    @property
    def has_truth(self) -> bool:
        return self.particle_id is not None

    def take(self, rows) -> SpacePoints:
        """A new SpacePoints with the selected rows (source indices are kept)."""
        return SpacePoints(
            self.x[rows],
            self.y[rows],
            self.z[rows],
            self.volume_id[rows],
            self.layer_id[rows],
            self.source_index[rows],
            None if self.particle_id is None else self.particle_id[rows],
        )


def _column(name, values):
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise ValueError(f"space point column {name!r} must be 1-dimensional, got shape {arr.shape}")
    return arr


def _float_column(name, values):
    arr = _column(name, values)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"space point column {name!r} must be numeric, got dtype {arr.dtype}")
    return np.ascontiguousarray(arr, dtype=np.float64)


def _int_column(name, values, dtype, check_range=None):
    arr = _column(name, values)
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise ValueError(f"space point column {name!r} must hold integers")
    elif arr.dtype.kind not in "iub" and arr.size:
        raise ValueError(f"space point column {name!r} must hold integers, got dtype {arr.dtype}")
    if check_range is not None:  # before the cast, which would wrap
        check_range(f"space point column {name!r}", arr)
    return np.ascontiguousarray(arr.astype(dtype, copy=False))
