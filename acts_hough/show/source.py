"""One event to look at, from the outputs the project writes: no new format.

* a chain output folder (``acts-hough chain``): its ``dataset/`` holds the space points
  the seeder saw, ``summary.json`` the field, settings and model;
* a ``process`` output folder: its shards' ``done.json`` name the input files,
  ``summary.json`` the preset, field and settings;
* a shard itself: a ``tracker_hits`` Parquet file (its particles beside it) or a
  ColliderML event-display JSON, seeded with the ``process`` options given.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from pathlib import Path

from acts_hough.edm import SpacePoints
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.hough.config import HoughConfig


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


def open_event(path, event: int | None = None, *, preset: str = "colliderml", settings=(),
               bfield: float | None = None, model: str | None = None) -> EventInput:
    """The event ``event`` (an event_id; None: the first) of a run folder or shard.

    ``preset``, ``settings`` and ``bfield`` configure the seeder for a bare shard (as
    ``acts-hough process`` would); a run folder brings its own. ``model`` overrides
    the classifier ("none" turns it off).
    """
    from acts_hough.dataset.settings import build_config, preset_coarse_z

    path = Path(path)
    if not path.exists():
        raise SourceError(f"{path}: no such file or folder")
    if path.is_dir():
        summary = _summary(path)
        if "seeders" in summary:
            shard, config, long_strips, kind = _chain_run(path, summary)
            coarse_z = False
        elif "shards" in summary and "options" in summary:
            shards, config, long_strips = _process_run(path, summary)
            coarse_z = preset_coarse_z(summary["options"].get("preset", "colliderml"))
            shard = _shard_with(shards, event)
            kind = "process run"
        else:
            raise SourceError(f"{path}/summary.json is neither a chain's nor a process run's")
    else:
        shard = _shard_of_file(path)
        config = build_config(preset, bfield, None, 1, settings)
        long_strips, kind, coarse_z = "auto", "shard", preset_coarse_z(preset)
    if model is not None:
        config = replace(config, classifier=replace(config.classifier, model=None if model == "none" else model))
    ev = _read_event(shard, event)
    from acts_hough.io.events import event_space_points

    points, _, _ = event_space_points(ev, config.profile, long_strips, coarse_z)
    label = f"{Path(shard.hits).name} event {ev.event_id} ({kind})"
    return EventInput(points, ev.particles, config, ev.event_id, label, path)


def _summary(folder: Path) -> dict:
    try:
        return json.loads((folder / "summary.json").read_text())
    except FileNotFoundError:
        raise SourceError(f"{folder}: no summary.json; give a chain or process output folder, "
                          "or a shard file") from None
    except ValueError as e:
        raise SourceError(f"{folder}/summary.json is not valid JSON ({e})") from None


def _chain_run(folder: Path, summary: dict):
    from acts_hough.dataset.settings import apply_settings
    from acts_hough.io.shards import discover_shards

    hits = folder / "dataset" / "tracker_hits.parquet"
    if not hits.is_file():
        raise SourceError(f"{folder}: the chain wrote no dataset (rerun it without --no-dataset)")
    hough = summary["seeders"].get("hough")
    if hough is None:
        raise SourceError(f"{folder}: a triplet-only chain run; show needs the Hough seeder's run")
    engine = hough.get("engine", {})
    detector = "odd" if str(summary.get("detector", "odd")).startswith("odd") else summary["detector"]
    model = engine.get("classifier")
    cnn = ClassifierConfig(model=model, threshold=engine.get("classifier_threshold")) if model else ClassifierConfig()
    config = HoughConfig(detector=detector, classifier=cnn, classify=engine.get("classify") or "auto")
    config = apply_settings(config, summary.get("hough_settings", [])).with_field(float(summary["field_T"]))
    return discover_shards([hits])[0], config, "auto", "chain run"


def _process_run(folder: Path, summary: dict):
    from acts_hough.dataset.settings import build_config
    from acts_hough.io.shards import discover_shards

    opts = summary["options"]
    config = build_config(opts.get("preset", "colliderml"), opts.get("bfield_tesla"), opts.get("detector"), 1,
                          opts.get("settings", []))
    files = []
    for done in sorted((folder / "shards").glob("*.done.json")):
        rec = json.loads(done.read_text())
        files.append(rec["file"])
    shards = discover_shards([f for f in files if Path(f).exists()])
    if not shards:
        raise SourceError(f"{folder}: none of the input files its shards name is still there")
    return shards, config, opts.get("long_strips", "auto")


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
