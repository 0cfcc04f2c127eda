"""One event to look at, from the outputs the project writes: no new format.

* a chain output folder (``acts-hough chain``): its ``dataset/`` holds the space points
  the seeder saw, ``summary.json`` the seeder's config (``hough_config``);
* a ``process`` output folder: its shards' ``done.json`` name the input files,
  ``summary.json`` the seeder's config and how the events were read;
* a shard itself: a ``tracker_hits`` Parquet file (its particles beside it) or a
  ColliderML event-display JSON, seeded with the ``process`` options given.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from acts_hough.edm import SpacePoints
from acts_hough.hough.config import HoughConfig
from acts_hough.io.description import shards_description
from acts_hough.seeder_config import build_config, build_data_config, config_from_dict, preset


class SourceError(ValueError):
    """A path that holds no event to show, or not the one asked for."""


@dataclass
class EventInput:
    points: SpacePoints
    particles: object | None  # acts_hough.edm.Particles
    config: HoughConfig
    event_id: int
    label: str  # what the event is, for titles
    source: Path


def open_event(path, event: int | None = None, *, preset_name: str | None = None, named=None,
               settings=()) -> EventInput:
    """The event ``event`` (an event_id; None: the first) of a run folder or shard.

    The seeder is acts_hough.seeder_config.build_config's: for a run folder its
    recorded config (summary.json's ``hough_config``) in place of the defaults, for a
    bare shard what its data say of themselves, else the preset ``preset_name`` (as
    ``acts-hough process``: seeder_config.build_data_config); then the named
    options ``named`` ({dest: value}, e.g. {"model": "none"}) and the --set ``settings``.
    """
    path = Path(path)
    if not path.exists():
        raise SourceError(f"{path}: no such file or folder")
    if path.is_dir():
        summary = _summary(path)
        base = _recorded_config(path, summary)
        if "seeders" in summary:
            shard, long_strips, coarse_z, kind = _chain_run(path, summary), "auto", False, "chain run"
        elif "shards" in summary and "options" in summary:
            shards, long_strips, coarse_z = _process_run(path, summary)
            shard, kind = _shard_with(shards, event), "process run"
        else:
            raise SourceError(f"{path}/summary.json is neither a chain's nor a process run's")
        config = build_config(base=base, named=named, settings=settings)
    else:
        shard = _shard_of_file(path)
        config, preset_name = build_data_config(shards_description([shard]), preset_name=preset_name, named=named,
                                                settings=settings)
        long_strips, kind, coarse_z = "auto", "shard", preset(preset_name).coarse_z
    ev = _read_event(shard, event)
    from acts_hough.io.events import event_space_points

    points, _, _ = event_space_points(ev, config.profile, long_strips, coarse_z)
    label = f"{Path(shard.hits).name} event {ev.event_id} ({kind})"
    return EventInput(points, ev.particles, config, ev.event_id, label, path)


def _recorded_config(folder: Path, summary: dict) -> HoughConfig:
    """The HoughConfig a run's seeder ran with, from its summary.json."""
    recorded = summary.get("hough_config")
    if recorded is None:
        if "seeders" in summary and "hough" not in summary["seeders"]:
            raise SourceError(f"{folder}: a triplet-only chain run; show needs the Hough seeder's run")
        raise SourceError(f"{folder}/summary.json records no hough_config (an older acts-hough wrote "
                          "it): rerun the run, or show its dataset's shard with the run's options")
    try:
        return config_from_dict(recorded)
    except (TypeError, ValueError) as e:
        raise SourceError(f"{folder}/summary.json: its hough_config is not a seeder's ({e})") from None


def _summary(folder: Path) -> dict:
    try:
        return json.loads((folder / "summary.json").read_text())
    except FileNotFoundError:
        raise SourceError(f"{folder}: no summary.json; give a chain or process output folder, "
                          "or a shard file") from None
    except ValueError as e:
        raise SourceError(f"{folder}/summary.json is not valid JSON ({e})") from None


def _chain_run(folder: Path, summary: dict):
    """The shard of a chain run's dataset."""
    from acts_hough.io.shards import discover_shards

    hits = folder / "dataset" / "tracker_hits.parquet"
    if not hits.is_file():
        raise SourceError(f"{folder}: the chain wrote no dataset (rerun it without --no-dataset)")
    return discover_shards([hits])[0]


def _process_run(folder: Path, summary: dict):
    """The shards a process run read (those still there), how it read them."""
    from acts_hough.io.shards import discover_shards

    opts = summary["options"]
    files = []
    for done in sorted((folder / "shards").glob("*.done.json")):
        rec = json.loads(done.read_text())
        files.append(rec["file"])
    shards = discover_shards([f for f in files if Path(f).exists()])
    if not shards:
        raise SourceError(f"{folder}: none of the input files its shards name is still there")
    return shards, opts.get("long_strips", "auto"), bool(opts["coarse_z"])


def _shard_of_file(path: Path):
    from acts_hough.io.shards import discover_shards

    shards = discover_shards([path])
    if not shards:
        raise SourceError(f"{path}: not a tracker_hits Parquet file or an event display")
    return shards[0]


def _shard_with(shards, event):
    from acts_hough.io.schema import ShardError
    from acts_hough.io.shards import event_ids

    if event is None:
        return shards[0]
    for sh in shards:
        try:
            if event in event_ids(sh):
                return sh
        except ShardError as e:
            raise SourceError(str(e)) from None
    raise SourceError(f"no shard of this run holds event {event}")


def _read_event(shard, event):
    from acts_hough.io.schema import ShardError
    from acts_hough.io.shards import event_ids, read_shard

    try:
        for ev in read_shard(shard):
            if event is None or ev.event_id == event:
                return ev
    except ShardError as e:
        raise SourceError(str(e)) from None
    ids = event_ids(shard)
    shown = ", ".join(map(str, ids[:10])) + (" ..." if len(ids) > 10 else "")
    raise SourceError(f"{shard.hits} has no event {event}; its events: {shown}")
