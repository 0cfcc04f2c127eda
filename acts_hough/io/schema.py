"""The event tables: ColliderML's Parquet layout, as read and as written here.

*One file per object type*, one row per event, ``event_id`` (int64) first, every
other column a list column (one entry per hit or per particle):

* ``tracker_hits`` (TRACKER_HITS): x, y, z (measured, mm), particle_id (0 = noise),
  volume_id, layer_id; ColliderML adds true_x, true_y, true_z, time, detector,
  surface_id, the chain (acts_hough.acts) space_point_index;
* ``particles`` (PARTICLES): particle_id, px, py, pz (GeV), vz (mm), charge, and
  ColliderML's other columns; the chain adds pt, eta, phi, num_hits, selected.

A ColliderML file holds *measurements*: its long-strip hits are 1D, at the strip
centre (acts_hough.io.strips). The chain writes the seeder's *space points*
(``space_point_index``). Readers accept any numeric width of a column; the
dtypes below are ColliderML's (the toy shards of acts_hough.io.synthetic use them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acts_hough.edm import Particles, SpacePoints


@dataclass(frozen=True)
class Column:
    name: str
    dtype: str  # as ColliderML stores it
    #: 0: not read; else the reader takes it, in this order (the required ones first)
    read: int = 0
    required: bool = False  # a file without it is not read


TRACKER_HITS = (
    Column("x", "float64", read=1, required=True),
    Column("y", "float64", read=2, required=True),
    Column("z", "float64", read=3, required=True),
    Column("true_x", "float64", read=7),
    Column("true_y", "float64", read=8),
    Column("true_z", "float64", read=9),
    Column("time", "float64"),
    Column("particle_id", "uint64", read=6),
    Column("detector", "uint8"),
    Column("volume_id", "uint8", read=4, required=True),
    Column("layer_id", "uint16", read=5, required=True),
    Column("surface_id", "uint32"),
    Column("space_point_index", "int64", read=10),  # the chain's
)

PARTICLES = (
    Column("particle_id", "uint64", read=1, required=True),
    Column("pdg_id", "int64", read=7),
    Column("mass", "float64"),
    Column("energy", "float64"),
    Column("charge", "float32", read=6),
    Column("vx", "float64", read=8),
    Column("vy", "float64", read=9),
    Column("vz", "float64", read=5, required=True),
    Column("time", "float64"),
    Column("px", "float64", read=2, required=True),
    Column("py", "float64", read=3, required=True),
    Column("pz", "float64", read=4, required=True),
    Column("perigee_d0", "float64"),
    Column("perigee_z0", "float64"),
    Column("vertex_primary", "uint16"),
    Column("parent_id", "int64"),
    Column("primary", "bool", read=10),
)


def required(table) -> tuple[str, ...]:
    """The columns a file of ``table`` must have, in the reader's order."""
    return tuple(c.name for c in sorted(table, key=lambda c: c.read) if c.required)


def optional(table) -> tuple[str, ...]:
    """The other columns the reader takes when present, in its order."""
    return tuple(c.name for c in sorted(table, key=lambda c: c.read) if c.read and not c.required)


def dtypes(table) -> dict[str, np.dtype]:
    """{name: ColliderML's dtype} of a table's columns."""
    return {c.name: np.dtype(c.dtype) for c in table}


#: what a shard's hits are (EventData.layout)
LAYOUT_MEASUREMENTS = "measurements"
LAYOUT_SPACE_POINTS = "space_points"


class ShardError(Exception):
    """A shard that cannot be read: ``str()`` is 'file: reason'."""

    def __init__(self, path, reason: str):
        self.path = str(path)
        self.reason = reason
        super().__init__(f"{self.path}: {reason}")


@dataclass
class EventData:
    """One event as read: hit columns (numpy, TRACKER_HITS names), its truth particles if any."""

    event_id: int
    hits: dict
    particles: Particles | None = None
    layout: str = LAYOUT_MEASUREMENTS

    @property
    def n_hits(self) -> int:
        return len(self.hits["x"])

    def space_points(self) -> SpacePoints:
        """Every hit as a space point, as stored: for the chain's datasets, whose hits
        are the seeder's space points (acts_hough.io.events treats measurements)."""
        h = self.hits
        return SpacePoints(h["x"], h["y"], h["z"], h["volume_id"], h["layer_id"],
                           particle_id=h.get("particle_id"))


def particles_from_columns(cols: dict) -> Particles:
    """Particles of one event from its PARTICLES columns: pT, eta, phi of the momentum
    (eta +-50 along the beam), charge 0 when the file has none."""
    px = np.asarray(cols["px"], np.float64)
    py = np.asarray(cols["py"], np.float64)
    pz = np.asarray(cols["pz"], np.float64)
    pt = np.hypot(px, py)
    safe = np.where(pt > 0, pt, 1.0)
    eta = np.where(pt > 0, np.arcsinh(pz / safe), np.copysign(50.0, pz))
    charge = cols.get("charge")
    return Particles(
        particle_id=particle_ids(cols["particle_id"]),
        pt=pt,
        eta=eta,
        phi=np.arctan2(py, px),
        vz=np.asarray(cols["vz"], np.float64),
        charge=np.zeros(len(pt)) if charge is None else np.asarray(charge, np.float64),
    )


def integer_ids(values, what: str, low: int | None = 0) -> np.ndarray:
    """An id column as integers (int64, or uint64 where it is so stored): ValueError
    naming ``what`` and the first bad value when one is null or NaN (a Parquet null
    reads as NaN), fractional (an event 1.2 is neither 1 nor 2) or below ``low``."""
    v = np.asarray(values)
    if v.dtype.kind == "f":
        bad = ~np.isfinite(v) | (v != np.round(v))
        if bad.any():
            first = v[bad][0]
            shown = "null or NaN" if np.isnan(first) else repr(float(first))
            raise ValueError(f"{what} must hold integers, got {shown} ({int(bad.sum())} value(s))")
        v = v.astype(np.int64)
    elif v.dtype.kind not in "iu":
        if v.size:
            raise ValueError(f"{what} must hold integers, got {v.dtype} values such as {v.ravel()[0]!r}")
        v = v.astype(np.int64)
    if low is not None and v.dtype.kind == "i" and np.any(v < low):
        raise ValueError(f"{what} must be >= {low}, got {v[v < low][0]} ({int(np.sum(v < low))} value(s))")
    return v


def particle_ids(values) -> np.ndarray:
    """The particle ids of hits as uint64; negative ids (noise in some writers) become
    0, the noise id; ValueError when one is null, NaN or fractional."""
    v = integer_ids(values, "particle_id", low=None)
    if v.dtype.kind == "i":
        v = np.where(v < 0, 0, v)
    return v.astype(np.uint64)


def particle_table_ids(values) -> np.ndarray:
    """The ids of a particle table as uint64: integers >= 0, each once (a repeated id
    would count one particle's hits twice); 0 is the hits' noise id, no particle."""
    v = integer_ids(values, "particle_id", low=0).astype(np.uint64)
    ids, counts = np.unique(v[v != 0], return_counts=True)
    if np.any(counts > 1):
        raise ValueError(f"particle_id {ids[counts > 1][0]} appears {counts[counts > 1][0]} times "
                         f"({int(np.sum(counts > 1))} repeated id(s)); each particle must be listed once")
    return v
