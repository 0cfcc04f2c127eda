"""The event data model: the engine's input and output as columns of numpy arrays.

Space points in, peaks and seeds out, the classifier's windows between; groups of
rows (the points of a peak, of a seed) as CSR tables (offsets + rows).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: PointColumns.coarse: what a point's position does not measure. A strip hit kept at
#: its strip's centre (a barrel strip along z) has a coarse z; an end-cap strip pair's
#: crossing, computed as if the track kept its phi between the module's two sides, a
#: coarse r (the cleaning's SeedConfig.coarse_z_mm and coarse_r_mm).
PRECISE, COARSE_Z, COARSE_R = 0, 1, 2


@dataclass
class SpacePoints:
    """Space points of one event, one entry per point.

    x, y, z are global positions in mm; (volume_id, layer_id) is the ACTS layer key;
    ``source_index`` is the index of each point in the container it came from (so seeds
    can point back into it; defaults to 0..n-1); ``particle_id`` is the optional truth
    particle of each point (0 = no particle, noise). ``coarse_z`` (optional, bool) marks
    the points whose z is known only to a strip's length (1D strip hits kept at their
    strip centre): the seed cleaning lets them neither set a seed's direction nor spoil
    it (SeedConfig.coarse_z_mm). ``coarse_r`` (optional, bool) marks the points whose r
    is known to SeedConfig.coarse_r_mm (end-cap strip pairs); the cleaning takes them
    alike, the other stages as precise. A point is not both.
    """

    x: np.ndarray
    y: np.ndarray
    z: np.ndarray
    volume_id: np.ndarray
    layer_id: np.ndarray
    source_index: np.ndarray | None = None
    particle_id: np.ndarray | None = None
    coarse_z: np.ndarray | None = None
    coarse_r: np.ndarray | None = None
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
        if self.coarse_z is not None:
            self.coarse_z = _int_column("coarse_z", self.coarse_z, bool)
        if self.coarse_r is not None:
            self.coarse_r = _int_column("coarse_r", self.coarse_r, bool)
        lengths = {
            name: len(getattr(self, name))
            for name in ("x", "y", "z", "volume_id", "layer_id", "source_index", "particle_id", "coarse_z",
                         "coarse_r")
            if getattr(self, name) is not None
        }
        if len(set(lengths.values())) > 1:
            detail = ", ".join(f"{k}={v}" for k, v in lengths.items())
            raise ValueError(f"space point columns have different lengths: {detail}")
        if self.coarse_z is not None and self.coarse_r is not None and np.any(self.coarse_z & self.coarse_r):
            raise ValueError("space points marked coarse both in z and in r: a point measures one of them")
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
            None if self.coarse_z is None else self.coarse_z[rows],
            None if self.coarse_r is None else self.coarse_r[rows],
        )

    def coarse_kinds(self) -> np.ndarray | None:
        """PRECISE, COARSE_Z or COARSE_R per point (PointColumns.coarse); None: all precise."""
        if self.coarse_z is None and self.coarse_r is None:
            return None
        kinds = np.full(len(self), PRECISE, np.uint8)
        if self.coarse_z is not None:
            kinds[self.coarse_z] = COARSE_Z
        if self.coarse_r is not None:
            kinds[self.coarse_r] = COARSE_R
        return kinds


def _column(name, values):
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise ValueError(f"space point column {name!r} must be 1-dimensional, got shape {arr.shape}")
    return arr


def _float_column(name, values):
    arr = _column(name, values)
    if arr.dtype.kind not in "fiu":
        raise ValueError(f"space point column {name!r} must be numeric, got dtype {arr.dtype}")
    return _kernel_array(arr, np.float64)


def _kernel_array(arr, dtype):
    """``arr`` as the one array type the engine's kernels are compiled for: contiguous and
    writeable. numba compiles a kernel once per array type, and a read-only array (zero-copy
    from Arrow) is another type: the whole engine would compile a second time for it."""
    arr = np.ascontiguousarray(arr, dtype=dtype)
    return arr if arr.flags.writeable else arr.copy()


def _int_column(name, values, dtype, check_range=None):
    arr = _column(name, values)
    if arr.dtype.kind == "f":
        if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise ValueError(f"space point column {name!r} must hold integers")
    elif arr.dtype.kind not in "iub" and arr.size:
        raise ValueError(f"space point column {name!r} must hold integers, got dtype {arr.dtype}")
    if check_range is not None:  # before the cast, which would wrap
        check_range(f"space point column {name!r}", arr)
    return _kernel_array(arr, dtype)


# ---------------------------------------------------------------- layer keys

#: volume and layer ids share one int64 key, 16 bits each (ACTS uses 8 and 12)
MAX_ID = 0xFFFF


def check_id_range(name: str, values) -> None:
    """ValueError when an id cannot be keyed without aliasing another layer."""
    values = np.asarray(values)
    if values.size == 0 or values.dtype.kind == "b":
        return
    bad = (values < 0) | (values > MAX_ID)
    if np.any(bad):
        flat = np.flatnonzero(np.ravel(bad))
        raise ValueError(f"{name} out of range [0, {MAX_ID}]: {np.ravel(values)[flat[0]]} "
                         f"({len(flat)} value(s), first at row {flat[0]})")


def layer_key(volume_id, layer_id):
    """One integer per (volume, layer): volume in the high bits."""
    check_id_range("volume_id", volume_id)
    check_id_range("layer_id", layer_id)
    return (np.asarray(volume_id, dtype=np.int64) << 16) | np.asarray(layer_id, dtype=np.int64)


# ---------------------------------------------------------------- CSR tables

def csr_take(offsets, rows, idx):
    """The CSR sub-table of the groups ``idx`` (in that order)."""
    idx = np.asarray(idx, dtype=np.int64)
    starts = offsets[idx]
    lengths = offsets[idx + 1] - starts
    new_offsets = np.zeros(len(idx) + 1, dtype=np.int64)
    np.cumsum(lengths, out=new_offsets[1:])
    gather = np.repeat(starts - new_offsets[:-1], lengths) + np.arange(new_offsets[-1])
    return new_offsets, rows[gather]


def concat_offsets(parts):
    """The offsets of CSR tables laid end to end."""
    sizes = np.concatenate([np.diff(o) for o in parts]).astype(np.int64)
    offsets = np.zeros(len(sizes) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    return offsets


# ---------------------------------------------------------------- between the stages


@dataclass
class PointColumns:
    """The columns of an event's points that the stages after the fill read: r, z and
    phi, the dense layer index (the detector profile's) and what each point's position
    leaves coarse (PRECISE, COARSE_Z, COARSE_R)."""

    r: np.ndarray
    z: np.ndarray
    phi: np.ndarray
    layer: np.ndarray
    coarse: np.ndarray

    def __post_init__(self):
        self.r = _kernel_array(self.r, np.float64)
        self.z = _kernel_array(self.z, np.float64)
        self.phi = _kernel_array(self.phi, np.float64)
        self.layer = _kernel_array(self.layer, np.int64)
        n = len(self.r)
        self.coarse = np.zeros(n, np.uint8) if self.coarse is None else _kernel_array(self.coarse, np.uint8)
        if not len(self.z) == len(self.phi) == len(self.layer) == n:
            raise ValueError("point columns have different lengths")
        if len(self.coarse) != n:
            raise ValueError(f"coarse_z has {len(self.coarse)} entries for {n} points")

    @classmethod
    def of(cls, points: SpacePoints, layer) -> PointColumns:
        return cls(points.r, points.z, points.phi, layer, points.coarse_kinds())

    def as_tuple(self):
        """(layer, r, z, phi, coarse): the form the numba kernels take."""
        return self.layer, self.r, self.z, self.phi, self.coarse


@dataclass
class PeakPoints:
    """Candidate peaks of one slice: the event rows of each one's points (CSR) and
    its (q/pT, phi) at the bin centre."""

    offsets: np.ndarray
    rows: np.ndarray
    qpt: np.ndarray
    phi: np.ndarray

    def __post_init__(self):
        self.offsets = _kernel_array(self.offsets, np.int64)
        self.rows = _kernel_array(self.rows, np.int64)
        self.qpt = _kernel_array(self.qpt, np.float64)
        self.phi = _kernel_array(self.phi, np.float64)

    def __len__(self) -> int:
        return len(self.offsets) - 1


# ---------------------------------------------------------------- engine output

@dataclass
class Peaks:
    """All peaks of an event, slice by slice, with the event rows of their points.

    ``score`` is the classifier's output (1 when none ran) and ``kept`` whether the
    peak passed it; the points of peak k are ``rows[offsets[k]:offsets[k+1]]``.
    """

    slice: np.ndarray
    qpt_bin: np.ndarray
    phi_bin: np.ndarray
    qpt: np.ndarray
    phi: np.ndarray
    n_layers: np.ndarray
    plateau_size: np.ndarray
    offsets: np.ndarray
    rows: np.ndarray
    score: np.ndarray
    kept: np.ndarray

    def __len__(self) -> int:
        return len(self.slice)

    def points_of(self, k: int) -> np.ndarray:
        return self.rows[self.offsets[k] : self.offsets[k + 1]]


@dataclass
class Seeds:
    """Seeds as CSR: the points of seed k are ``rows[offsets[k]:offsets[k+1]]``.

    ``rows`` index the event's SpacePoints (innermost first); ``peak`` is the index
    of the peak each seed came from. ``fallback`` marks the seeds of maxima merged
    into that peak's ridge (acts_hough.hough.ridges): they follow its own seed, for the CKF
    to try when that one fails (None: none is).
    """

    offsets: np.ndarray
    rows: np.ndarray
    peak: np.ndarray
    fallback: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.peak)

    def points_of(self, k: int) -> np.ndarray:
        return self.rows[self.offsets[k] : self.offsets[k + 1]]

    def sizes(self) -> np.ndarray:
        return np.diff(self.offsets)

    @staticmethod
    def empty() -> Seeds:
        return Seeds(np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64))


@dataclass
class WindowBatch:
    """Classifier input: images (N, size, size) of layer counts, and q/pT (N,) float32.

    The seeder's images are its plane's uint8 counts, not copied: a classifier takes
    them to its own input type (any numeric images are accepted).

    ``peak`` is the index of each window's peak in the event's Peaks (None when
    the batch is not tied to an event); ``features`` (N, F) are the peaks' seed
    features (acts_hough.hough.features; None when not computed).
    """

    images: np.ndarray
    qpt: np.ndarray
    peak: np.ndarray | None = None
    features: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.qpt)

    @staticmethod
    def concatenate(batches, size: int = 32) -> WindowBatch:
        batches = list(batches)
        if not batches:
            return WindowBatch(np.zeros((0, size, size), np.uint8), np.zeros(0, np.float32))
        with_features = all(b.features is not None for b in batches)
        return WindowBatch(
            np.concatenate([b.images for b in batches]),
            np.concatenate([b.qpt for b in batches]).astype(np.float32, copy=False),
            features=np.concatenate([b.features for b in batches]).astype(np.float32, copy=False)
            if with_features else None,
        )


# ---------------------------------------------------------------- truth

@dataclass
class Particles:
    """Truth particles of one event: ids start at 1 (0 means no particle); what the
    truth metrics (acts_hough.hough.metrics) read."""

    particle_id: np.ndarray
    charge: np.ndarray
    pt: np.ndarray
    eta: np.ndarray
    phi: np.ndarray
    vz: np.ndarray

    def __len__(self):
        return len(self.particle_id)
