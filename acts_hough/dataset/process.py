"""``acts-hough process``: seeds, peaks and truth metrics of Parquet datasets.

Work unit: one shard (reader.Shard). ``process_shard`` is a pure function of the
shard, the output folder and the options; the local process pool and a Dask
distributed cluster both just map it over the shards, so they write the same
files. Per shard, in ``OUT/shards/``:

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
``OUT/summary.json`` aggregates all shards of the inputs (also those done by
earlier runs) with the paper's metrics, the failed shards and the throughput.
With ``--scheduler`` OUT must be on a file system the workers share.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import sys
import time
import traceback
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from acts_hough.argtypes import positive_float, positive_int
from acts_hough.atomic import atomic_output, output_folder_problem
from acts_hough.dataset.resume import (
    FolderLock,
    output_record,
    remove_stale_temporaries,
    verify_outputs,
)
from acts_hough.dataset.settings import build_config, preset_coarse_z
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.metrics import PeakPerformance, associate, evaluate_peaks
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.io.colliderml import colliderml_config
from acts_hough.io.events import event_space_points
from acts_hough.io.parquet import Shard, ShardError, discover_shards, read_shard
from acts_hough.io.strips import LongStripMode
from acts_hough.io.writer import EventTableWriter, write_json

FORMAT_VERSION = 1
STAGES = ("finding", "filtering")


@dataclass(frozen=True)
class ProcessOptions:
    config: HoughConfig = colliderml_config()
    long_strips: str = LongStripMode.AUTO.value
    batch_events: int = 16
    #: how ``config`` was built (build_config), recorded in the summary so that a
    #: run's seeder can be rebuilt (acts-hough show); it also says whether the data's
    #: barrel long strips are coarse in z (settings.preset_coarse_z)
    preset: str = "colliderml"
    settings: tuple = ()

    def fingerprint(self) -> str:
        text = repr((FORMAT_VERSION, self.config, str(LongStripMode(self.long_strips).value),
                     preset_coarse_z(self.preset),
                     engine_fingerprint(self.config)))
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def engine_fingerprint(config: HoughConfig) -> str:
    """Hash of the engine's code and of the classifier model, if any: a resumed run
    redoes its shards after either changes, not only after an option does."""
    h = hashlib.sha1(_engine_code_hash().encode())
    if config.classifier.model is not None:
        from acts_hough.hough.classifier import resolve_model

        model = resolve_model(config.classifier.model)
        if model.is_file():
            h.update(model.read_bytes())
    return h.hexdigest()[:16]


@functools.cache
def _engine_code_hash() -> str:
    """The engine's modules, read once per process (the code does not change under it)."""
    h = hashlib.sha1()
    package = Path(__file__).resolve().parents[1]
    for module in sorted([package / "edm.py", *(package / "hough").glob("*.py")]):
        h.update(module.name.encode())
        h.update(module.read_bytes())
    return h.hexdigest()

# ---------------------------------------------------------------------- worker

_SEEDERS: dict = {}


def _seeder(options: ProcessOptions) -> HoughSeeder:
    key = options.fingerprint()
    s = _SEEDERS.get(key)
    if s is None:
        s = _SEEDERS[key] = HoughSeeder(options.config)
    return s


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


def _jsonable(x):
    return json.loads(json.dumps(x))


def process_shard(shard: Shard, out_dir, options: ProcessOptions, progress=None) -> dict:
    """Seed every event of a shard and write its outputs; a report dict, never raises.

    ``progress``: optional callable (or queue with ``put``) told the number of events done.
    """
    rec = is_done(shard, out_dir, options)
    if rec is not None:
        return {**rec, "status": "skipped"}
    t_start = time.perf_counter()
    tick = getattr(progress, "put", progress)
    paths = shard_paths(out_dir, shard.name)
    writers = {k: EventTableWriter(paths[k]) for k in ("seeds", "peaks")}
    seeder = _seeder(options)
    perfs = {s: [] for s in STAGES}
    stats = dict(events=0, hits=0, hits_used=0, hits_dropped=0, seeds=0, peaks=0,
                 strips_paired=0, strips_unpaired=0, seed_s=0.0, truth_events=0)
    failed_events = []
    pending = 0
    n_read = 0
    try:
        for ev in read_shard(shard, options.batch_events):
            n_read += 1
            try:
                rows, perf, st = _process_event(ev, seeder, options)
            except ValueError as e:
                failed_events.append({"event_id": ev.event_id, "reason": str(e)})
                continue
            for k in ("seeds", "peaks"):
                writers[k].add(rows[k])
            for k, v in st.items():
                stats[k] += v
            if perf is not None:
                stats["truth_events"] += 1
                for s in STAGES:
                    perfs[s].append(perf[s])
            stats["events"] += 1
            pending += 1
            if pending >= options.batch_events:
                for w in writers.values():
                    w.flush()
                if tick is not None:
                    tick(pending)
                pending = 0
        if tick is not None and pending:
            tick(pending)
        if n_read and not stats["events"]:  # nothing to vouch for: not done, retried next run
            raise ShardError(shard.hits, f"all {n_read} events failed; the first: event "
                                         f"{failed_events[0]['event_id']}: {failed_events[0]['reason']}")
        for w in writers.values():
            w.commit()
        if stats["truth_events"]:
            _write_perf(paths["perf"], perfs)
        else:
            paths["perf"].unlink(missing_ok=True)
        rec = {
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
        write_json(paths["done"], rec)
    except ShardError as e:
        _abort(writers)
        return {"status": "failed", "name": shard.name, "file": e.path, "reason": e.reason,
                "failed_events": failed_events}
    except OSError as e:  # a full disk, a folder gone: this shard fails, the others are tried
        _abort(writers)
        return {"status": "failed", "name": shard.name, "file": shard.hits,
                "reason": f"cannot write its outputs: {e.strerror or e} ({e.filename or paths['done'].parent})"}
    except Exception as e:  # a bug or an unexpected file: report it, keep the others going
        _abort(writers)
        where = traceback.extract_tb(e.__traceback__)[-1]
        return {"status": "failed", "name": shard.name, "file": shard.hits,
                "reason": f"{type(e).__name__}: {e} (at {Path(where.filename).name}:{where.lineno})"}
    return rec


def _abort(writers):
    for w in writers.values():
        w.abort()


def _process_event(ev, seeder: HoughSeeder, options: ProcessOptions):
    profile = seeder.profile
    points, n_pair, n_single = event_space_points(ev, profile, options.long_strips,
                                                 preset_coarse_z(options.preset))
    rows = points.source_index
    t0 = time.perf_counter()
    res = seeder.run(points)
    dt = time.perf_counter() - t0
    peaks, seeds = res.peaks, res.seeds
    src = points.source_index
    seed_rows = src[seeds.rows]
    peak_rows = src[peaks.rows]
    sp = seeds.peak
    seeds_row = {
        "event_id": ev.event_id,
        "seed_hits": (seeds.offsets, seed_rows.astype(np.int64)),
        "seed_qpt": peaks.qpt[sp].astype(np.float32),
        "seed_phi": peaks.phi[sp].astype(np.float32),
        "seed_slice": peaks.slice[sp].astype(np.int16),
        "seed_score": peaks.score[sp].astype(np.float32),
        "seed_peak": sp.astype(np.int32),
    }
    peaks_row = {
        "event_id": ev.event_id,
        "peak_slice": peaks.slice.astype(np.int16),
        "peak_qpt": peaks.qpt.astype(np.float32),
        "peak_phi": peaks.phi.astype(np.float32),
        "peak_n_layers": peaks.n_layers.astype(np.uint8),
        "peak_score": peaks.score.astype(np.float32),
        "peak_kept": peaks.kept.astype(bool),
        "peak_hits": (peaks.offsets, peak_rows.astype(np.int64)),
    }
    perf = None
    if points.has_truth:
        peaks_row["peak_particle"] = associate(peaks.offsets, peaks.rows, points.particle_id)
        if ev.particles is not None:
            perf = evaluate_peaks(res, points, ev.particles, profile)
    st = dict(hits=ev.n_hits, hits_used=res.n_points_used, hits_dropped=int(ev.n_hits - len(rows)),
              seeds=len(seeds), peaks=len(peaks), strips_paired=n_pair, strips_unpaired=n_single,
              seed_s=dt)
    return {"seeds": seeds_row, "peaks": peaks_row}, perf, st


def _write_perf(path, perfs):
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


# ---------------------------------------------------------------------- driver


def run(inputs, out_dir, options: ProcessOptions = ProcessOptions(), jobs=None, scheduler=None,
        progress=True, log=sys.stderr) -> dict:
    """Process all shards of ``inputs`` into ``out_dir``; returns (and writes) the summary.

    FolderBusy when another run works in ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    shards = discover_shards(inputs)
    if not shards:
        raise ValueError(f"no Parquet or event-display files in {', '.join(map(str, inputs))}")
    with FolderLock(out_dir):
        remove_stale_temporaries(out_dir / "shards")
        return _run_locked(shards, out_dir, options, jobs, scheduler, progress, log)


def _run_locked(shards, out_dir, options, jobs, scheduler, progress, log) -> dict:
    from tqdm import tqdm

    t0 = time.perf_counter()
    bars = [
        tqdm(total=len(shards), desc="shards", unit="shard", position=0, disable=not progress, file=log),
        tqdm(desc="events", unit="event", position=1, disable=not progress, file=log),
    ]
    reports = {}

    def finished(rep):
        reports[rep["name"]] = rep
        bars[0].update(1)
        if rep["status"] == "failed":
            tqdm.write(f"FAILED {rep['file']}: {rep['reason']}", file=log)
        elif rep["status"] == "skipped":
            bars[1].update(rep["stats"]["events"])
        if rep.get("failed_events"):
            for fe in rep["failed_events"][:5]:
                tqdm.write(f"event {fe['event_id']} of {rep['file']} skipped: {fe['reason']}", file=log)

    if scheduler:
        n_workers = _run_dask(scheduler, shards, out_dir, options, finished, bars[1])
    else:
        n_workers = jobs or min(len(shards), os.cpu_count() or 1)
        _run_local(shards, out_dir, options, n_workers, finished, bars[1])
    for b in bars:
        b.close()
    wall = time.perf_counter() - t0
    summary = summarize(shards, reports, out_dir, options, wall, n_workers, scheduler)
    write_json(out_dir / "summary.json", summary)
    return summary


def _run_local(shards, out_dir, options, jobs, finished, event_bar):
    if jobs <= 1:
        for sh in shards:
            finished(process_shard(sh, out_dir, options, progress=event_bar.update))
        return
    import multiprocessing as mp
    import queue
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

    ctx = mp.get_context("spawn")
    # the progress queue reaches the workers through their initializer (no manager
    # process that could outlive this one)
    ticks = ctx.Queue()
    with ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_worker_init,
                             initargs=(ticks, os.getpid())) as pool:
        todo = {pool.submit(_worker_shard, sh, out_dir, options): sh for sh in shards}
        while todo:
            done, _ = wait(todo, timeout=0.25, return_when=FIRST_COMPLETED)
            _drain(ticks, event_bar, queue.Empty)
            for f in done:
                sh = todo.pop(f)
                try:
                    rep = f.result()
                except Exception as e:  # a worker that died
                    rep = {"status": "failed", "name": sh.name, "file": sh.hits,
                           "reason": f"worker failed: {type(e).__name__}: {e}"}
                finished(rep)
        _drain(ticks, event_bar, queue.Empty)


_WORKER_TICKS = None


def _worker_init(ticks, parent_pid):
    """In each worker: the progress queue, and a watchdog that ends the worker when
    its parent is gone (killed with ``kill -9``), instead of leaving it idle for good."""
    global _WORKER_TICKS
    _WORKER_TICKS = ticks
    import threading

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="parent-watchdog").start()


def _worker_shard(shard, out_dir, options):
    return process_shard(shard, out_dir, options, _WORKER_TICKS)


def _drain(q, bar, empty):
    n = 0
    while True:
        try:
            n += q.get_nowait()
        except empty:
            break
    if n:
        bar.update(n)


def _run_dask(address, shards, out_dir, options, finished, event_bar) -> int:
    from acts_hough.extras import require

    distributed = require("distributed", "acts-hough process --scheduler")
    Client, as_completed = distributed.Client, distributed.as_completed
    with Client(address) as client:
        n_workers = max(len(client.scheduler_info().get("workers", {})), 1)
        futures = [
            client.submit(process_shard, sh, str(out_dir), options, pure=False, key=f"shard-{sh.name}")
            for sh in shards
        ]
        by_key = {f.key: sh for f, sh in zip(futures, shards, strict=True)}
        for f in as_completed(futures):
            sh = by_key[f.key]
            try:
                rep = f.result()
            except Exception as e:
                rep = {"status": "failed", "name": sh.name, "file": sh.hits,
                       "reason": f"worker failed: {type(e).__name__}: {e}"}
            if rep["status"] == "done":
                event_bar.update(rep["stats"]["events"])
            finished(rep)
    return n_workers


def summarize(shards, reports, out_dir, options, wall, n_workers, scheduler) -> dict:
    totals = dict(events=0, hits=0, hits_used=0, hits_dropped=0, seeds=0, peaks=0,
                  strips_paired=0, strips_unpaired=0, seed_s=0.0, truth_events=0)
    perfs = {s: [] for s in STAGES}
    new_events = 0
    worker_s = 0.0
    failed, failed_events = [], []
    status = {"done": 0, "skipped": 0, "failed": 0}
    for sh in shards:
        rep = reports.get(sh.name, {"status": "failed", "name": sh.name, "file": sh.hits,
                                    "reason": "no report"})
        status[rep["status"]] += 1
        if rep["status"] == "failed":
            failed.append({"file": rep["file"], "reason": rep["reason"]})
            continue
        for k in totals:
            totals[k] += rep["stats"][k]
        failed_events += [{"file": rep["file"], **fe} for fe in rep.get("failed_events", [])]
        if rep["status"] == "done":
            new_events += rep["stats"]["events"]
            worker_s += rep["wall_s"]
        if rep["stats"]["truth_events"]:
            # is_done checked it against its checksum; it may only have gone since
            p = read_perf(shard_paths(out_dir, sh.name)["perf"])
            for s in STAGES:
                perfs[s].append(p[s])
    n_slices = options.config.slices.n_slices
    metrics = {}
    if perfs["finding"]:
        for s in STAGES:
            metrics[s] = PeakPerformance.concatenate(perfs[s]).summary(n_slices)
    ev = max(totals["events"], 1)
    throughput = {
        "workers": n_workers,
        "scheduler": scheduler or "local process pool",
        "wall_s": wall,
        "events_processed_now": new_events,
        "events_per_s": new_events / wall if wall > 0 else None,
        "events_per_s_per_worker": new_events / (wall * n_workers) if wall > 0 and n_workers else None,
        "events_per_worker_busy_s": new_events / worker_s if worker_s > 0 else None,
        "seeding_s_per_event": totals["seed_s"] / ev,
    }
    return {
        "format_version": FORMAT_VERSION,
        "options": {"fingerprint": options.fingerprint(), "long_strips": options.long_strips,
                    "bfield_tesla": options.config.accumulator.bfield_tesla,
                    "detector": options.config.profile.name, "preset": options.preset,
                    "settings": list(options.settings), "config": repr(options.config)},
        "shards": {"total": len(shards), **status},
        "failed_shards": failed,
        "failed_events": failed_events,
        "totals": totals,
        "per_event": {k: totals[k] / ev for k in ("hits", "hits_used", "seeds", "peaks")},
        "metrics": metrics,
        "throughput": throughput,
    }


# -------------------------------------------------------------------- command


def add_arguments(ap):
    ap.add_argument("inputs", nargs="+", metavar="INPUT",
                    help="Parquet shards (tracker_hits files, their particles beside them), "
                         "folders of them, or ColliderML event-display JSON files")
    ap.add_argument("-o", "--output", required=True, help="output folder")
    ap.add_argument("--preset", default="colliderml", choices=("colliderml", "none"),
                    help="colliderml: ODD ids, 3 T (default); none: HoughConfig() defaults (2 T)")
    ap.add_argument("--bfield", type=positive_float, default=None,
                    help="solenoid field in T (overrides the preset)")
    ap.add_argument("--detector", default=None, help="detector profile: odd or generic")
    ap.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                    help="seeder option, e.g. peaks.threshold=7 or slices.z0_max_mm=200 (repeatable)")
    ap.add_argument("--model", default=None,
                    help="CNN peak filter: a shipped network (default: the default one; nominal, "
                         "medium, small, fast), an .onnx path, or none (peak finding only); "
                         "the same as --set classifier.model=...")
    ap.add_argument("--long-strips", default="auto", choices=[m.value for m in LongStripMode],
                    help="end-cap long-strip hits: stereo crossing of the two sides (auto: for "
                         "measurements, not for space points) or strip centre")
    ap.add_argument("-j", "--jobs", type=positive_int, default=None,
                    help="local worker processes (default: cores)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="Dask distributed scheduler (tcp://host:8786) instead of the local pool")
    ap.add_argument("--threads", type=positive_int, default=1, help="threads per event (slices in parallel)")
    ap.add_argument("--batch-events", type=positive_int, default=16, help="events read and written at a time")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bars")


#: exit codes of ``acts-hough process``
EXIT_OK, EXIT_PARTIAL, EXIT_USAGE = 0, 1, 2


def main(args) -> int:
    """0: every event seeded; 1: done, but shards or events failed (listed in the
    summary); 2: nothing done (bad options, model or output folder)."""
    def fail(message):
        print(f"acts-hough process: {message}", file=sys.stderr)
        return EXIT_USAGE

    settings = list(args.settings)
    if getattr(args, "model", None) is not None:
        settings.append(f"classifier.model={args.model}")
    try:
        cfg = build_config(args.preset, args.bfield, args.detector, args.threads, settings)
    except ValueError as e:
        return fail(e)
    if (problem := output_folder_problem(args.output)) is not None:
        return fail(f"--output: {problem}")
    if cfg.classifier.model is not None:  # a broken model fails here, not once per shard
        try:
            cfg.classifier.build()
        except (OSError, ValueError) as e:
            return fail(f"classifier model: {e}")
    options = ProcessOptions(cfg, args.long_strips, args.batch_events, args.preset, tuple(settings))
    try:
        summary = run(args.inputs, args.output, options, args.jobs, args.scheduler, not args.quiet)
    except (ValueError, RuntimeError) as e:  # FolderBusy among them
        return fail(e)
    except OSError as e:  # the summary itself could not be written (a full disk)
        return fail(f"cannot write to {args.output}: {e.strerror or e}")
    print(format_summary(summary, Path(args.output) / "summary.json"))
    return EXIT_PARTIAL if summary["failed_shards"] or summary["failed_events"] else EXIT_OK


def format_summary(s, path) -> str:
    sh, t, tp = s["shards"], s["totals"], s["throughput"]
    lines = [
        f"shards: {sh['done']} processed, {sh['skipped']} already done, {sh['failed']} failed "
        f"(of {sh['total']}); events: {t['events']}, seeds/event {s['per_event']['seeds']:.1f}, "
        f"peaks/event {s['per_event']['peaks']:.1f}",
    ]
    for f in s["failed_shards"]:
        lines.append(f"  failed: {f['file']}: {f['reason']}")
    for stage, m in s["metrics"].items():
        if not m["reconstructable_particles"]:
            lines.append(f"{stage}: no reconstructable particle in the input (no particles table, or "
                         f"none passes the cuts), so no efficiency, duplicate or fake rate")
            continue
        lines.append(
            f"{stage}: technical efficiency {_fmt(m['technical_efficiency'])}, duplicate rate "
            f"{_fmt(m['duplicate_rate'])}, fake rate {_fmt(m['fake_rate'])}, peaks/particle "
            f"{_fmt(m['peaks_per_particle'])} ({m['reconstructable_particles']} reconstructable particles)"
        )
    eps = tp["events_per_s_per_worker"]
    lines.append(
        f"throughput: {tp['events_processed_now']} events in {tp['wall_s']:.1f} s on {tp['workers']} "
        f"worker(s) = {_fmt(eps, 2)} events/s/worker (seeding {1e3 * tp['seeding_s_per_event']:.1f} ms/event)"
    )
    lines.append(f"summary: {path}")
    return "\n".join(lines)


def _fmt(x, digits=4):
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}f}"
