"""What runs on the Dask workers of ``acts-hough process --scheduler`` (imported only
with the ``dask`` extra installed): the worker plugin that readies each worker once,
and the task of one shard.

Where the Dask path lost its time (issue 30, ``distributed.performance_report``):
not in scheduling or transfers (6 tasks, 28.0 s of compute in a 28.5 s run) but inside
the tasks, which ran 15-25% slower than the same shards in the local pool. The
nanny starts every worker with ``MALLOC_TRIM_THRESHOLD_=65536``
(``distributed.nanny.pre-spawn-environ``), and setting any of glibc's malloc
thresholds turns off its dynamic mmap threshold: every array above 128 KiB (most
of the engine's per-event buffers) is then mmap'ed and unmapped again, each page
faulted in and zeroed anew. ``restore_glibc_malloc`` (acts_hough.dataset.malloc)
gives the worker glibc's thresholds as they stand once grown (32 MiB mmap, 64 MiB trim).
"""

from __future__ import annotations

import logging
import os

from distributed.diagnostics.plugin import WorkerPlugin

from acts_hough.dataset.event import cached_seeder
from acts_hough.dataset.malloc import restore_glibc_malloc
from acts_hough.dataset.worker import process_shard

log = logging.getLogger(__name__)

#: the topic the tasks report their events on (Worker.log_event -> Client.subscribe_topic)
PROGRESS_TOPIC = "acts-hough-process-events"


#: the worker's statistical profiler (for the dashboard's profile page): every 10 ms
#: it takes the GIL and walks the task's stack, 2.4% of a core beside a seeding task
#: (issue 30: the worker's event-loop thread spent 1.21 s of CPU on 20 events with
#: it, 0.56 s without); ``ACTS_HOUGH_DASK_PROFILE=1`` keeps it
PROFILER_CALLBACKS = ("profile", "profile-cycle")


def stop_statistical_profiler(worker) -> bool:
    """Stop the worker's profiler callbacks unless ACTS_HOUGH_DASK_PROFILE=1; True when stopped."""
    if os.environ.get("ACTS_HOUGH_DASK_PROFILE") == "1":
        return False
    stopped = False
    for name in PROFILER_CALLBACKS:
        pc = getattr(worker, "periodic_callbacks", {}).get(name)
        if pc is not None:
            pc.stop()
            stopped = True
    return stopped


class SeederPlugin(WorkerPlugin):
    """Readies a worker once, when it joins (also the workers that join later, as a
    batch system starts them): glibc's malloc restored, the statistical profiler
    stopped, the seeder and its model built
    (kept in acts_hough.dataset.event's per-process cache, which every shard's task
    then reuses). A model that fails here fails again in each shard, where it is
    reported per shard."""

    def __init__(self, options):
        self.options = options
        self.name = f"acts-hough-seeder-{options.fingerprint()}"

    def setup(self, worker):
        restored = restore_glibc_malloc()
        stop_statistical_profiler(worker)
        try:
            cached_seeder(self.options)
        except Exception as e:  # reported by each shard's task, with the shard's name
            log.warning("acts-hough: the seeder could not be built on %s: %s", worker.address, e)
        log.info("acts-hough: worker %s ready (malloc thresholds restored: %s)", worker.address, restored)


class TransientShardFailure(Exception):
    """A shard that failed for a reason another try may not meet (its outputs could
    not be written): raised so that Dask retries the task; ``report`` is the failure
    reported when no retry is left."""

    def __init__(self, report):
        super().__init__(report["reason"])
        self.report = report


def shard_task(shard, out_dir, options, run_token: str) -> dict:
    """One shard on a worker: its report, events reported as they are written."""
    from distributed import get_worker

    restore_glibc_malloc()  # idempotent; also where the plugin did not run (a worker without a nanny)
    worker = get_worker()
    pid = os.getpid()

    def progress(n):  # the process too: which worker a shard runs on, for a look (or a kill test)
        worker.log_event(PROGRESS_TOPIC, {"run": run_token, "shard": shard.name, "events": int(n),
                                          "pid": pid, "worker": worker.address})

    rep = process_shard(shard, out_dir, options, progress=progress)
    if rep["status"] == "failed" and rep.get("transient"):
        raise TransientShardFailure(rep)
    return rep
