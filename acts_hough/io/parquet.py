"""Readers of ColliderML-layout Parquet shards (and of the chain's datasets).

See the package docstring for the layout. Shards are read in batches of events
(never a whole 1000-event PU200 file at once); the particles file is read by row
group, only the row groups holding the events of the current batch.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acts_hough.edm import Particles

HITS_REQUIRED = ("x", "y", "z", "volume_id", "layer_id")
HITS_OPTIONAL = ("particle_id", "true_x", "true_y", "true_z", "space_point_index")
PARTICLES_REQUIRED = ("particle_id", "px", "py", "pz", "vz")
PARTICLES_OPTIONAL = ("charge", "pdg_id", "vx", "vy", "primary")

#: The chain writes space points (``space_point_index``); ColliderML writes
#: measurements, whose long-strip hits are 1D (see strips.py).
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
    """Hit columns of one event (numpy), its truth particles if any."""

    event_id: int
    hits: dict
    particles: Particles | None = None
    layout: str = LAYOUT_MEASUREMENTS

    @property
    def n_hits(self) -> int:
        return len(self.hits["x"])


@dataclass(frozen=True)
class Shard:
    """One unit of work: a hits file, its particles file (or None), its kind."""

    hits: str
    particles: str | None = None
    kind: str = "parquet"  # or "display" (event-display JSON)
    name: str = field(default="", compare=False)

    def fingerprint(self) -> dict:
        """Size and modification time of the input files (for resume)."""
        out = {}
        for role in ("hits", "particles"):
            p = getattr(self, role)
            if p is None:
                continue
            try:
                st = os.stat(p)
                out[role] = [str(p), st.st_size, st.st_mtime_ns]
            except OSError:
                out[role] = [str(p), None, None]
        return out


def shard_name(path) -> str:
    """Output name of a shard: the file's stem and a hash of its absolute path."""
    p = Path(path).resolve()
    stem = p.name
    for suffix in (".parquet", ".json"):
        if stem.endswith(suffix):
            stem = stem[: -len(suffix)]
    digest = hashlib.sha1(str(p).encode()).hexdigest()[:8]
    return f"{stem}.{digest}"


def _partner(path: Path) -> Path:
    parts = [q.replace("tracker_hits", "particles") for q in path.parts]
    return Path(*parts)


def discover_shards(inputs) -> list[Shard]:
    """Shards of the given files and folders (folders are searched recursively).

    A Parquet file whose path names ``particles`` and not ``tracker_hits`` is a
    particles file, used as the partner of a hits file; every other Parquet file
    is a hits shard (so a malformed one is reported, not silently skipped);
    ``*.json`` files are ColliderML event-display events.
    """
    files = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            files += sorted(q for q in p.rglob("*") if q.suffix in (".parquet", ".json") and q.is_file())
        else:
            files.append(p)
    seen = set()
    shards = []
    for f in files:
        key = str(f.resolve()) if f.exists() else str(f)
        if key in seen:
            continue
        seen.add(key)
        if f.suffix == ".json":
            shards.append(Shard(str(f), None, "display", shard_name(f)))
            continue
        name = f.name
        if "particles" in name and "tracker_hits" not in name:
            continue
        partner = _partner(f)
        particles = str(partner) if partner != f and partner.is_file() else None
        shards.append(Shard(str(f), particles, "parquet", shard_name(f)))
    return shards


# ---------------------------------------------------------------------- Parquet


def _open(path, required, what):
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        pf = pq.ParquetFile(path)
    except FileNotFoundError:
        raise ShardError(path, f"{what} file not found") from None
    except (pa.ArrowException, OSError) as e:
        raise ShardError(path, f"not a readable Parquet file ({e})") from None
    names = pf.schema_arrow.names
    missing = [c for c in ("event_id", *required) if c not in names]
    if missing:
        raise ShardError(path, f"{what}: missing column(s) {', '.join(missing)}")
    for c in names:
        if c == "event_id":
            continue
        t = pf.schema_arrow.field(c).type
        if c in required and not (pa.types.is_list(t) or pa.types.is_large_list(t)):
            raise ShardError(path, f"{what}: column {c!r} is {t}, expected a list column (one row per event)")
    return pf


def _list_columns(table, names, path, what):
    """{name: (offsets, values)} of list columns; all rows must have equal lengths."""
    out = {}
    ref = None
    for n in names:
        col = table.column(n).combine_chunks()
        if col.null_count:
            raise ShardError(path, f"{what}: column {n!r} has null rows")
        offsets = np.asarray(col.offsets, dtype=np.int64)
        values = col.flatten().to_numpy(zero_copy_only=False)
        if ref is None:
            ref = (n, offsets)
        elif not np.array_equal(offsets - offsets[0], ref[1] - ref[1][0]):
            raise ShardError(path, f"{what}: columns {ref[0]!r} and {n!r} differ in length per event")
        out[n] = (offsets - offsets[0], values)
    return out


def _present(pf, names):
    have = set(pf.schema_arrow.names)
    return [n for n in names if n in have]


class _ParticleSource:
    """Particles of any event of a file, read one row group at a time."""

    def __init__(self, path):
        self.path = path
        self.pf = _open(path, PARTICLES_REQUIRED, "particles")
        self.columns = list(PARTICLES_REQUIRED) + _present(self.pf, PARTICLES_OPTIONAL)
        md = self.pf.metadata
        sizes = [md.row_group(i).num_rows for i in range(md.num_row_groups)]
        self.group_start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
        ids = self.pf.read(columns=["event_id"]).column("event_id").to_numpy()
        _check_unique_events(ids, path, "particles")
        self.row_of = {int(e): i for i, e in enumerate(ids)}
        self._group = None
        self._cache = None

    def get(self, event_id) -> Particles | None:
        row = self.row_of.get(int(event_id))
        if row is None:
            return None
        g = int(np.searchsorted(self.group_start, row, side="right") - 1)
        if g != self._group:
            table = self.pf.read_row_group(g, columns=self.columns)
            self._cache = _list_columns(table, self.columns, self.path, "particles")
            self._group = g
        k = row - int(self.group_start[g])
        cols = {n: v[off[k] : off[k + 1]] for n, (off, v) in self._cache.items()}
        return particles_from_columns(cols)


def _check_unique_events(ids, path, what):
    """ShardError when an event_id has several rows (its counts would be doubled)."""
    values, counts = np.unique(np.asarray(ids), return_counts=True)
    if np.any(counts > 1):
        dup = values[counts > 1]
        shown = ", ".join(str(int(v)) for v in dup[:5]) + (f" and {len(dup) - 5} more" if len(dup) > 5 else "")
        raise ShardError(path, f"{what}: event_id {shown} appear(s) in more than one row; "
                               "one row per event is expected")


def particles_from_columns(cols: dict) -> Particles:
    px = np.asarray(cols["px"], np.float64)
    py = np.asarray(cols["py"], np.float64)
    pz = np.asarray(cols["pz"], np.float64)
    pt = np.hypot(px, py)
    safe = np.where(pt > 0, pt, 1.0)
    eta = np.where(pt > 0, np.arcsinh(pz / safe), np.copysign(50.0, pz))
    charge = cols.get("charge")
    return Particles(
        particle_id=_particle_ids(cols["particle_id"]),
        pt=pt,
        eta=eta,
        phi=np.arctan2(py, px),
        vz=np.asarray(cols["vz"], np.float64),
        charge=np.zeros(len(pt)) if charge is None else np.asarray(charge, np.float64),
    )


def _particle_ids(values) -> np.ndarray:
    v = np.asarray(values)
    if v.dtype.kind == "i":
        v = np.where(v < 0, 0, v)  # negative ids (noise in some writers) -> 0
    return v.astype(np.uint64)


def read_shard(shard: Shard, batch_events: int = 16):
    """Iterate the EventData of a shard; ShardError when the shard is unusable."""
    if shard.kind == "display":
        from acts_hough.io.event_display import read_event_display

        yield read_event_display(shard.hits)
        return
    pf = _open(shard.hits, HITS_REQUIRED, "tracker_hits")
    columns = list(HITS_REQUIRED) + _present(pf, HITS_OPTIONAL)
    layout = LAYOUT_SPACE_POINTS if "space_point_index" in columns else LAYOUT_MEASUREMENTS
    particles = _ParticleSource(shard.particles) if shard.particles else None
    truth = "particle_id" in columns and particles is not None
    import pyarrow as pa

    try:
        _check_unique_events(pf.read(columns=["event_id"]).column("event_id").to_numpy(), shard.hits,
                             "tracker_hits")
        batches = pf.iter_batches(batch_size=batch_events, columns=["event_id", *columns])
        for batch in batches:
            table = pa.Table.from_batches([batch])
            ids = table.column("event_id").to_numpy()
            cols = _list_columns(table, columns, shard.hits, "tracker_hits")
            for k, event_id in enumerate(ids):
                hits = {n: v[off[k] : off[k + 1]] for n, (off, v) in cols.items()}
                if "particle_id" in hits:
                    hits["particle_id"] = _particle_ids(hits["particle_id"])
                parts = particles.get(event_id) if truth else None
                yield EventData(int(event_id), hits, parts, layout)
    except ShardError:
        raise
    except (pa.ArrowException, OSError) as e:
        raise ShardError(shard.hits, f"unreadable ({e})") from None
