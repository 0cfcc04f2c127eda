"""Shards: the units of work of ``acts-hough process`` and what reads them.

A shard is one ``tracker_hits`` Parquet file; its particles are the file at the same
path with ``tracker_hits`` replaced by ``particles`` (directory and file name, as in
ColliderML's ``.../ttbar_pu200_tracker_hits/...tracker_hits.events0-999.parquet`` and
the chain's ``tracker_hits.parquet`` / ``particles.parquet``), matched by ``event_id``;
without it the shard has no truth particles. A ColliderML event-display JSON file
(acts_hough.io.event_display) is a shard of one event.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass, field
from pathlib import Path

from acts_hough.io import event_display, parquet
from acts_hough.io.schema import ShardError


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


def discover_shards(inputs, skip_folders_with: str | None = None, skip=()) -> list[Shard]:
    """Shards of the given files and folders (folders are searched recursively).

    A Parquet file whose path names ``particles`` and not ``tracker_hits`` is a
    particles file, used as the partner of a hits file; every other Parquet file
    is a hits shard (so a malformed one is reported, not silently skipped);
    ``*.json`` files are ColliderML event-display events. The search leaves out the
    folders ``skip`` and those that hold a file named ``skip_folders_with`` (an
    output folder inside the inputs, whose summary and seeds are no events).
    """
    skipped = {Path(f).resolve() for f in skip}
    verdict: dict[Path, bool] = {}  # per folder: skipped (once per folder, not per file)

    def is_skipped(folder: Path) -> bool:
        if folder not in verdict:
            verdict[folder] = folder.resolve() in skipped or bool(
                skip_folders_with and (folder / skip_folders_with).exists())
        return verdict[folder]

    def outside_skipped(q: Path, root: Path) -> bool:
        for folder in q.parents:
            if is_skipped(folder):
                return False
            if folder == root:
                return True
        return True

    files = []
    for item in inputs:
        p = Path(item)
        if p.is_dir():
            files += sorted(q for q in p.rglob("*") if q.suffix in (".parquet", ".json") and q.is_file()
                            and outside_skipped(q, p))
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


def schema_problem(shard: Shard):
    """The ShardError of a shard whose files are unusable as a whole (not Parquet, a
    required column missing or not a list column), else None; an event display is
    checked as it is read (it is one small event)."""
    if shard.kind == "display":
        return None
    try:
        parquet.check_schema(shard.hits, shard.particles)
    except ShardError as e:
        return e
    return None


def read_shard(shard: Shard, batch_events: int = 16):
    """Iterate the EventData of a shard; ShardError when the shard is unusable."""
    if shard.kind == "display":
        yield event_display.read_event_display(shard.hits)
        return
    yield from parquet.read_parquet(shard.hits, shard.particles, batch_events)


def event_ids(shard: Shard) -> list[int]:
    """The event ids of a shard, in order."""
    if shard.kind == "display":
        return [event_display.read_event_display(shard.hits).event_id]
    return parquet.event_ids(shard.hits)
