"""The work on one shard: a pure function of the shard, the output folder and the
options, which the local process pool and a Dask cluster both map over the shards
(so they write the same files)."""

from __future__ import annotations

import time
import traceback
from pathlib import Path

from acts_hough.atomic import write_json
from acts_hough.dataset.event import cached_seeder, process_event
from acts_hough.dataset.options import ProcessOptions
from acts_hough.dataset.outputs import (
    STAGES,
    done_record,
    is_done,
    new_stats,
    shard_paths,
    write_perf,
)
from acts_hough.io.schema import ShardError
from acts_hough.io.shards import Shard, read_shard
from acts_hough.io.writer import EventTableWriter
from acts_hough.signals import raise_if_stopped


def process_shard(shard: Shard, out_dir, options: ProcessOptions, progress=None) -> dict:
    """Seed every event of a shard and write its outputs; a report dict, never raises.

    ``progress``: optional callable (or queue with ``put``) told the number of events done.
    """
    rec = is_done(shard, out_dir, options)
    if rec is not None:
        return {**rec, "status": "skipped"}
    t_start = time.perf_counter()
    cpu_start = time.process_time()
    paths = shard_paths(out_dir, shard.name)
    writers = {k: EventTableWriter(paths[k]) for k in ("seeds", "peaks")}
    tally = _Tally()
    try:
        seeder = cached_seeder(options)  # in the try: a model that fails in a worker fails its shard
        _seed_events(shard, seeder, options, writers, tally, getattr(progress, "put", progress))
        for w in writers.values():
            w.commit()
        if tally.stats["truth_events"]:
            write_perf(paths["perf"], tally.perfs)
        else:
            paths["perf"].unlink(missing_ok=True)
        tally.stats["cpu_s"] = time.process_time() - cpu_start
        rec = done_record(shard, options, paths, tally.stats, tally.failed_events, t_start)
        write_json(paths["done"], rec)
    except ShardError as e:
        _abort(writers)
        return {"status": "failed", "name": shard.name, "file": e.path, "reason": e.reason,
                "failed_events": tally.failed_events}
    except OSError as e:  # a full disk, a folder gone: this shard fails, the others are tried
        _abort(writers)
        # transient: another try (a Dask retry, on another worker) may succeed
        return {"status": "failed", "name": shard.name, "file": shard.hits, "transient": True,
                "reason": f"cannot write its outputs: {e.strerror or e} ({e.filename or paths['done'].parent})"}
    except Exception as e:  # a bug or an unexpected file: report it, keep the others going
        _abort(writers)
        # a stop signal taken inside a compiled kernel surfaces as a SystemError: stop, as below
        raise_if_stopped()
        where = traceback.extract_tb(e.__traceback__)[-1]
        return {"status": "failed", "name": shard.name, "file": shard.hits,
                "reason": f"{type(e).__name__}: {e} (at {Path(where.filename).name}:{where.lineno})"}
    except BaseException:  # Ctrl-C: no temporary file left behind, then stop
        _abort(writers)
        raise
    return rec


class _Tally:
    """Counts, truth metrics and failed events of the events seeded so far."""

    def __init__(self):
        self.stats = new_stats()
        self.perfs = {s: [] for s in STAGES}
        self.failed_events = []

    def add(self, counts: dict, perf):
        for k, v in counts.items():
            self.stats[k] += v
        if perf is not None:
            self.stats["truth_events"] += 1
            for s in STAGES:
                self.perfs[s].append(perf[s])
        self.stats["events"] += 1


def _seed_events(shard, seeder, options, writers, tally: _Tally, tick):
    """Seed the events into ``writers``, flushed (and ``tick`` told) every batch;
    ShardError when every event failed (nothing to vouch for: retried next run)."""
    pending = 0
    n_read = 0
    for ev in read_shard(shard, options.batch_events):
        n_read += 1
        try:
            rows, perf, counts = process_event(ev, seeder, options)
        except ValueError as e:
            tally.failed_events.append({"event_id": ev.event_id, "reason": str(e)})
            continue
        raise_if_stopped()  # a signal a library swallowed during the event
        for k in ("seeds", "peaks"):
            writers[k].add(rows[k])
        tally.add(counts, perf)
        if shard.particles is not None and ev.particles is None:
            tally.stats["events_without_particles"] += 1
        pending += 1
        if pending >= options.batch_events:
            for w in writers.values():
                w.flush()
            if tick is not None:
                tick(pending)
            pending = 0
    if tick is not None and pending:
        tick(pending)
    if n_read and not tally.stats["events"]:
        first = tally.failed_events[0]
        raise ShardError(shard.hits, f"all {n_read} events failed; the first: event "
                                     f"{first['event_id']}: {first['reason']}")


def _abort(writers):
    for w in writers.values():
        w.abort()
