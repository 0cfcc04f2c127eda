"""The chain's dataset (acts_hough.acts): ``OUT/dataset/tracker_hits.parquet`` and
``particles.parquet`` (acts_hough.io.schema), one row per event, the hits being the
seeder's space points with their truth particle."""

from __future__ import annotations

from itertools import islice
from pathlib import Path

from acts_hough.io.description import description_metadata
from acts_hough.io.schema import ShardError
from acts_hough.io.shards import discover_shards, read_shard
from acts_hough.io.writer import write_event_table


def read_dataset(folder, max_events: int | None = None):
    """Iterate the EventData, with truth, of the dataset in ``folder`` (``OUT/dataset``
    or the run folder ``OUT``): at most ``max_events`` events."""
    folder = Path(folder)
    if (folder / "dataset").is_dir():
        folder = folder / "dataset"
    (shard,) = discover_shards([folder / "tracker_hits.parquet"])
    if shard.particles is None:
        raise ShardError(folder / "particles.parquet", "particles file not found")
    yield from islice(read_shard(shard), max_events)


def write_dataset(folder, rows: dict, description: dict | None = None) -> dict:
    """``particles.parquet`` and ``tracker_hits.parquet`` in ``folder``; ``rows``: {event:
    (particle columns, hit columns or None)}, each a dict of per-event arrays. A table
    some event has no columns for is not written. ``description``: what the events are
    (acts_hough.io.description), recorded in both tables. Returns {table: path written}."""
    folder = Path(folder)
    metadata = description_metadata(description)
    events = sorted(rows)
    written = {}
    for which, idx in (("particles", 0), ("tracker_hits", 1)):
        per_event = [rows[e][idx] for e in events]
        if not per_event or any(p is None for p in per_event):
            continue
        path = write_event_table(folder / f"{which}.parquet",
                                 ({"event_id": e, **p} for e, p in zip(events, per_event, strict=True)), metadata)
        written[which] = str(path)
    return written
