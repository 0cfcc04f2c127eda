"""``acts-hough process``: seeds, peaks and truth metrics of Parquet datasets.

The shards of the inputs (acts_hough.io.shards) are mapped over by ``process_shard``
(acts_hough.dataset.worker), in this process, a local process pool (``pool``) or on a
Dask cluster (``cluster``); each writes its outputs (``outputs``) in ``OUT/shards/``,
``OUT/summary.json`` gathers them (``summary``). A run redoes only the shards whose
outputs are missing, damaged or made with other options (``options``, ``resume``).
"""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from acts_hough.argtypes import pool_size, positive_int
from acts_hough.atomic import output_folder_problem, write_json
from acts_hough.cli_options import add_preset_option, add_seeder_options
from acts_hough.dataset.cluster import run_dask
from acts_hough.dataset.event import cached_seeder
from acts_hough.dataset.options import ProcessOptions
from acts_hough.dataset.pool import run_local
from acts_hough.dataset.resume import LOCK_NAME, FolderLock, remove_stale_temporaries
from acts_hough.dataset.summary import format_summary, summarize
from acts_hough.io.description import shards_description
from acts_hough.io.shards import discover_shards, schema_problem
from acts_hough.io.strips import LongStripMode
from acts_hough.seeder_config import build_data_config, named_options, preset
from acts_hough.signals import raise_if_stopped

DEFAULT_OPTIONS = ProcessOptions()


def input_shards(inputs, out_dir) -> list:
    """The shards of ``inputs``: not its own outputs, nor another run's, where an output
    folder lies in the inputs."""
    return discover_shards(inputs, skip_folders_with=LOCK_NAME, skip=[Path(out_dir)])


def run(inputs, out_dir, options: ProcessOptions = DEFAULT_OPTIONS, jobs=None, scheduler=None,
        progress=True, log=sys.stderr, shards=None) -> dict:
    """Process all shards of ``inputs`` into ``out_dir``; returns (and writes) the summary.
    ``shards``: ``input_shards(inputs, out_dir)`` where the caller has them already (a
    walk of the inputs less).

    FolderBusy when another run works in ``out_dir``. Interrupted (KeyboardInterrupt,
    acts_hough.signals.Stopped), it writes the summary of what was done, then re-raises."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    if shards is None:
        shards = input_shards(inputs, out_dir)
    if not shards:
        raise ValueError(f"no Parquet or event-display files in {', '.join(map(str, inputs))}")
    # every file's schema before any work: the unusable shards are failed now, without
    # a worker; when none is usable, nothing is done
    unusable = {sh.name: problem for sh in shards if (problem := schema_problem(sh)) is not None}
    if len(unusable) == len(shards):
        shown = "; ".join(map(str, list(unusable.values())[:3]))
        more = f"; and {len(unusable) - 3} more" if len(unusable) > 3 else ""
        raise ValueError(f"no usable shard: {shown}{more}")
    with FolderLock(out_dir):
        remove_stale_temporaries(out_dir / "shards")
        return _run_locked(shards, unusable, out_dir, options, jobs, scheduler, progress, log)


def _run_locked(shards, unusable, out_dir, options, jobs, scheduler, progress, log) -> dict:
    """``unusable``: {name: ShardError} of the shards failed before any work."""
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

    for sh in shards:
        if sh.name in unusable:
            e = unusable[sh.name]
            finished({"status": "failed", "name": sh.name, "file": e.path, "reason": e.reason})
    usable = [sh for sh in shards if sh.name not in unusable]
    n_workers = min(jobs or os.cpu_count() or 1, len(usable))
    interrupted = False
    try:
        if scheduler:
            n_workers = run_dask(scheduler, usable, out_dir, options, finished, bars[1])
        else:
            run_local(usable, out_dir, options, n_workers, finished, bars[1])
        raise_if_stopped()  # one a library swallowed: the run is not complete
        # every shard has reported: what a killed worker (local or on the cluster) was
        # writing when it died is no output of any shard (the lock is still ours)
        remove_stale_temporaries(out_dir / "shards")
    except KeyboardInterrupt as stop:  # Ctrl-C, SIGTERM: the summary of what was done, then exit 128 + signal
        interrupted = stop
        remove_stale_temporaries(out_dir / "shards")  # the ended workers' (the lock is still ours)
        for sh in shards:
            if sh.name not in reports:
                reports[sh.name] = {"status": "failed", "name": sh.name, "file": sh.hits,
                                    "reason": INTERRUPTED}
    for b in bars:
        b.close()
    wall = time.perf_counter() - t0
    summary = summarize(shards, reports, out_dir, options, wall, n_workers, scheduler)
    summary["interrupted"] = bool(interrupted)
    write_json(out_dir / "summary.json", summary)
    if interrupted:  # on to the caller, once the summary is written (acts_hough.cli: one line)
        raise interrupted
    return summary


#: the reason of the shards an interrupted run did not finish (the next run does them)
INTERRUPTED = "not finished: the run was interrupted (Ctrl-C or a stop signal); a rerun does it"


def add_arguments(ap):
    ap.add_argument("inputs", nargs="+", metavar="INPUT",
                    help="Parquet shards (tracker_hits files, their particles beside them), "
                         "folders of them, or ColliderML event-display JSON files")
    ap.add_argument("-o", "--output", required=True, help="output folder")
    add_preset_option(ap)
    add_seeder_options(ap)
    ap.add_argument("--long-strips", default="auto", choices=[m.value for m in LongStripMode],
                    help="end-cap long-strip hits: stereo crossing of the two sides (auto: for "
                         "measurements, not for space points) or strip centre")
    ap.add_argument("-j", "--jobs", type=pool_size, default=None,
                    help="local worker processes (default: cores)")
    ap.add_argument("--scheduler", default=None, metavar="ADDRESS",
                    help="Dask distributed scheduler (tcp://host:8786) instead of the local pool")
    ap.add_argument("--batch-events", type=positive_int, default=16, help="events read and written at a time")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress bars")


def options_of(args, shards=None) -> ProcessOptions:
    """The run's options from the command line and what the inputs (``shards``, else
    found from ``args``) say of their events (a chain's dataset: its detector and
    field); ValueError names a bad one."""
    if shards is None:
        shards = input_shards(args.inputs, args.output)
    cfg, preset_name = build_data_config(shards_description(shards), preset_name=args.preset,
                                         named=named_options(args), settings=args.settings)
    return ProcessOptions(cfg, args.long_strips, args.batch_events, preset_name, tuple(args.settings),
                          preset(preset_name).coarse_z)


#: exit codes of ``acts-hough process`` (and 128 + the signal's number when stopped: acts_hough.signals)
EXIT_OK, EXIT_PARTIAL, EXIT_USAGE = 0, 1, 2


def main(args) -> int:
    """0: every event seeded; 1: done, but shards or events failed (listed in the
    summary); 2: nothing done (bad options, model or output folder)."""
    def fail(message):
        print(f"acts-hough process: {message}", file=sys.stderr)
        return EXIT_USAGE

    try:
        shards = input_shards(args.inputs, args.output)
        options = options_of(args, shards)
    except ValueError as e:
        return fail(e)
    if (problem := output_folder_problem(args.output)) is not None:
        return fail(f"--output: {problem}")
    try:  # the seeder and its model (file, card, inputs, a test batch): here, not once per shard
        cached_seeder(options)
    except (OSError, ValueError) as e:
        return fail(f"classifier model: {e}")
    try:
        summary = run(args.inputs, args.output, options, args.jobs, args.scheduler, not args.quiet, shards=shards)
    except (ValueError, RuntimeError) as e:  # FolderBusy among them
        return fail(e)
    except OSError as e:  # the summary itself could not be written (a full disk)
        return fail(f"cannot write to {args.output}: {e.strerror or e}")
    print(format_summary(summary, Path(args.output) / "summary.json"))
    return EXIT_PARTIAL if summary["failed_shards"] or summary["failed_events"] else EXIT_OK
