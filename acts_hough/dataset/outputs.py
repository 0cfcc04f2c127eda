"""The outputs of one shard, in ``OUT/shards/``:

* ``NAME.seeds.parquet``: one row per event: event_id, seed_hits (list of lists:
  rows of the event's tracker_hits lists, innermost first), seed_qpt (e/GeV),
  seed_phi (rad), seed_slice, seed_score, seed_peak (index into the peaks);
* ``NAME.peaks.parquet``: event_id, peak_slice, peak_qpt, peak_phi, peak_n_layers,
  peak_score, peak_kept, peak_hits, and peak_particle (the truth particle holding
  > 50% of the bin's hits, 0 for fakes) when truth is present;
* ``NAME.perf.npz``: the PeakPerformance arrays of acts_hough.hough.metrics (finding
  and filtering) when truth is present, so the run summary is computed exactly;
* ``NAME.done.json``: counts, timings, failed events, input fingerprint; written
  last, it is what marks a shard done (resume).

Every file is written to a temporary name and moved into place (os.replace).
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import fields
from pathlib import Path

import numpy as np

from acts_hough.atomic import atomic_output
from acts_hough.dataset.options import FORMAT_VERSION, ProcessOptions
from acts_hough.dataset.resume import output_record, verify_outputs
from acts_hough.hough.metrics import PeakPerformance
from acts_hough.io.shards import Shard

#: the metric stages of the perf files and of the summary
STAGES = ("finding", "filtering")


def new_stats() -> dict:
    """The counts of a shard's done record (and of the summary's totals), all zero."""
    return dict(events=0, hits=0, hits_used=0, hits_dropped=0, seeds=0, peaks=0,
                strips_paired=0, strips_unpaired=0, seed_s=0.0, truth_events=0,
                # CPU time of the worker's process over the shard (time.process_time:
                # reading, seeding, writing; every thread of the process)
                cpu_s=0.0,
                # events of a shard with a particles file that found no particles in it
                events_without_particles=0)


def shard_paths(out_dir, name) -> dict:
    d = Path(out_dir) / "shards"
    return {k: d / f"{name}.{k}.{ext}" for k, ext in
            (("seeds", "parquet"), ("peaks", "parquet"), ("perf", "npz"), ("done", "json"))}


def is_done(shard: Shard, out_dir, options: ProcessOptions) -> dict | None:
    """The done record of a shard when its outputs match these inputs and options and
    are the files it vouches for (size and checksum): else the shard is redone."""
    paths = shard_paths(out_dir, shard.name)
    try:
        rec = json.loads(paths["done"].read_text())
    except (OSError, ValueError):
        return None
    if not isinstance(rec, dict) or rec.get("format") != FORMAT_VERSION:
        return None
    if rec.get("options") != options.fingerprint() or rec.get("inputs") != _jsonable(shard.fingerprint()):
        return None
    required = ("seeds", "peaks", "perf") if rec.get("stats", {}).get("truth_events") else ("seeds", "peaks")
    if verify_outputs(paths, rec.get("outputs", {}), required) is not None:
        return None
    return rec


def done_record(shard: Shard, options: ProcessOptions, paths: dict, stats: dict, failed_events: list,
                t_start: float) -> dict:
    """The record ``NAME.done.json`` holds, of outputs already in place; ``t_start``: the
    shard's start (time.perf_counter)."""
    return {
        "status": "done",
        "format": FORMAT_VERSION,
        "name": shard.name,
        "file": shard.hits,
        "particles_file": shard.particles,
        "options": options.fingerprint(),
        "inputs": _jsonable(shard.fingerprint()),
        "outputs": output_record({k: paths[k] for k in ("seeds", "peaks", "perf")}),
        "stats": stats,
        "failed_events": failed_events,
        "wall_s": time.perf_counter() - t_start,
        "worker": f"{os.uname().nodename}:{os.getpid()}",
    }


def _jsonable(x):
    return json.loads(json.dumps(x))


def write_perf(path, perfs):
    """``perfs``: {stage: [PeakPerformance of each event]}."""
    arrays = {}
    for s in STAGES:
        p = PeakPerformance.concatenate(perfs[s])
        for f in fields(PeakPerformance):
            arrays[f"{s}__{f.name}"] = np.asarray(getattr(p, f.name))
    with atomic_output(path, suffix=".npz") as tmp:
        np.savez(tmp, **arrays)


def read_perf(path) -> dict[str, PeakPerformance]:
    with np.load(path) as z:
        out = {}
        for s in STAGES:
            kw = {f.name: z[f"{s}__{f.name}"] for f in fields(PeakPerformance)}
            kw["n_events"] = int(kw["n_events"])
            out[s] = PeakPerformance(**kw)
        return out
