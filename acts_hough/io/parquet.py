"""The Parquet reader of the event tables (acts_hough.io.schema).

Shards are read in batches of events (never a whole 1000-event PU200 file at once);
the particles file is read by row group, only the row groups holding the events of
the current batch.
"""

from __future__ import annotations

import numpy as np

from acts_hough.edm import Particles
from acts_hough.io.schema import (
    LAYOUT_MEASUREMENTS,
    LAYOUT_SPACE_POINTS,
    PARTICLES,
    TRACKER_HITS,
    EventData,
    ShardError,
    integer_ids,
    optional,
    particle_ids,
    particle_table_ids,
    particles_from_columns,
    required,
)

HITS_REQUIRED = required(TRACKER_HITS)
HITS_OPTIONAL = optional(TRACKER_HITS)
PARTICLES_REQUIRED = required(PARTICLES)
PARTICLES_OPTIONAL = optional(PARTICLES)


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
        ids = _event_ids(self.pf, path, "particles")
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
        try:
            ids = particle_table_ids(cols["particle_id"])
        except ValueError as e:
            raise ShardError(self.path, f"particles: event {event_id}: {e}") from None
        real = ids != 0  # rows of the noise id are no particle (they would be reconstructable)
        cols = {n: v[real] for n, v in cols.items()} | {"particle_id": ids[real]}
        return particles_from_columns(cols)


def _event_ids(pf, path, what) -> np.ndarray:
    """The event_id column of a file, checked: integers >= 0 (a fractional id would be
    truncated into another event's), no null, one row per event."""
    column = pf.read(columns=["event_id"]).column("event_id")
    if column.null_count:
        raise ShardError(path, f"{what}: event_id has {column.null_count} null row(s)")
    try:
        ids = integer_ids(column.to_numpy(), "event_id")
    except ValueError as e:
        raise ShardError(path, f"{what}: {e}") from None
    _check_unique_events(ids, path, what)
    return ids


def _check_unique_events(ids, path, what):
    """ShardError when an event_id has several rows (its counts would be doubled)."""
    values, counts = np.unique(np.asarray(ids), return_counts=True)
    if np.any(counts > 1):
        dup = values[counts > 1]
        shown = ", ".join(str(int(v)) for v in dup[:5]) + (f" and {len(dup) - 5} more" if len(dup) > 5 else "")
        raise ShardError(path, f"{what}: event_id {shown} appear(s) in more than one row; "
                               "one row per event is expected")


def read_parquet(hits_path, particles_path=None, batch_events: int = 16):
    """Iterate the EventData of a tracker_hits file (its particles from ``particles_path``,
    matched by event_id); ShardError when the files are unusable."""
    pf = _open(hits_path, HITS_REQUIRED, "tracker_hits")
    columns = list(HITS_REQUIRED) + _present(pf, HITS_OPTIONAL)
    layout = LAYOUT_SPACE_POINTS if "space_point_index" in columns else LAYOUT_MEASUREMENTS
    particles = _ParticleSource(particles_path) if particles_path else None
    truth = "particle_id" in columns and particles is not None
    import pyarrow as pa

    try:
        _event_ids(pf, hits_path, "tracker_hits")
        batches = pf.iter_batches(batch_size=batch_events, columns=["event_id", *columns])
        for batch in batches:
            table = pa.Table.from_batches([batch])
            ids = integer_ids(table.column("event_id").to_numpy(), "event_id")  # checked above
            cols = _list_columns(table, columns, hits_path, "tracker_hits")
            for k, event_id in enumerate(ids):
                hits = {n: v[off[k] : off[k + 1]] for n, (off, v) in cols.items()}
                if "particle_id" in hits:
                    try:
                        hits["particle_id"] = particle_ids(hits["particle_id"])
                    except ValueError as e:
                        raise ShardError(hits_path, f"tracker_hits: event {event_id}: {e}") from None
                parts = particles.get(event_id) if truth else None
                yield EventData(int(event_id), hits, parts, layout)
    except ShardError:
        raise
    except (pa.ArrowException, OSError) as e:
        raise ShardError(hits_path, f"unreadable ({e})") from None


def check_schema(hits_path, particles_path=None) -> None:
    """ShardError when a shard's files are no Parquet event tables with the columns the
    reader needs (their footers only: cheap enough for every shard before any work)."""
    _open(hits_path, HITS_REQUIRED, "tracker_hits")
    if particles_path:
        _open(particles_path, PARTICLES_REQUIRED, "particles")


def event_ids(path) -> list[int]:
    """The event_id column of a Parquet event table, checked as the reader checks it."""
    return [int(e) for e in _event_ids(_open(path, (), "tracker_hits"), path, "tracker_hits")]
