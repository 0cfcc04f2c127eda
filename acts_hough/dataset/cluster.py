"""The shards on a Dask distributed cluster (``acts-hough process --scheduler``): the
output folder must be on a file system the workers share.

* each worker is readied once when it joins (acts_hough.dataset.dask_plugin.SeederPlugin:
  glibc's malloc thresholds, which Dask's nanny fixes low, restored; the seeder and its
  model built and cached for every shard the worker then runs);
* each shard is one task, with ``retries``: a worker that dies (killed, out of memory,
  its node gone) has its shard rerun elsewhere by the scheduler (up to
  ``distributed.scheduler.allowed-failures`` deaths), and a shard whose outputs could
  not be written is retried ``retries`` times; a shard's outputs appear atomically and
  its ``done.json`` last, so a rerun shard ends exactly once;
* the events are counted on the client as the workers write them (Worker.log_event);
* the summary is written once, at the end, by the caller (acts_hough.dataset.process).
"""

from __future__ import annotations

import threading
import time
import uuid

from acts_hough.dataset.pool import worker_failed

#: retries of a shard task that raised (its outputs could not be written); a dead
#: worker's task is rescheduled by the scheduler itself, independently of these
RETRIES = 2
#: how often the run asks the scheduler for its workers (the summary's rates are per
#: the most worker threads seen), in s
WORKERS_POLL_S = 5.0
#: how long to wait for a first worker (a batch system may start them late), in s
WORKER_WAIT_S = 600.0


def run_dask(address, shards, out_dir, options, finished, event_bar, retries=RETRIES,
             worker_wait_s=WORKER_WAIT_S) -> int:
    """``finished(report)`` of each shard, as it ends; returns the number of worker
    threads (the most seen during the run), which the summary's rates are per."""
    from acts_hough.extras import require

    distributed = require("distributed", "acts-hough process --scheduler")
    from acts_hough.dataset.dask_plugin import (
        PROGRESS_TOPIC,
        SeederPlugin,
        TransientShardFailure,
        shard_task,
    )

    run_token = uuid.uuid4().hex[:12]  # keys of this run only: another client's shards are others
    ticks = _Ticks(run_token)
    with distributed.Client(address) as client:
        try:
            client.wait_for_workers(1, timeout=worker_wait_s)
        except TimeoutError:
            raise RuntimeError(f"no Dask worker joined the scheduler at {address} in "
                               f"{worker_wait_s:.0f} s") from None
        client.register_plugin(SeederPlugin(options))
        client.subscribe_topic(PROGRESS_TOPIC, ticks.handler)
        slots = _threads(client)
        futures = {
            client.submit(shard_task, sh, str(out_dir), options, run_token, pure=False,
                          key=f"acts-hough-shard-{sh.name}-{run_token}", retries=retries): sh
            for sh in shards
        }
        todo = set(futures)
        asked = time.monotonic()
        try:
            while todo:
                done = {f for f in todo if f.done()}
                if not done:
                    time.sleep(0.2)
                todo -= done
                event_bar.update(ticks.take())
                if time.monotonic() - asked > WORKERS_POLL_S:  # a round trip to the scheduler
                    slots, asked = max(slots, _threads(client)), time.monotonic()
                for f in done:
                    sh = futures[f]
                    try:
                        rep = f.result()
                    except TransientShardFailure as e:  # no retry left
                        rep = e.report
                    except Exception as e:  # KilledWorker: its workers died on it, every try
                        rep = worker_failed(sh, e)
                    # the bar settled with the shard's report (a rerun shard ticked its
                    # events twice; a failed one's ticks are taken back)
                    events = rep["stats"]["events"] if rep["status"] == "done" else 0
                    event_bar.update(events - ticks.close(sh.name))
                    finished(rep)
        except BaseException:  # Ctrl-C: the cluster stops this run's shards, not the others
            client.cancel(list(todo), force=True)
            raise
        finally:
            try:
                client.unsubscribe_topic(PROGRESS_TOPIC)
            except Exception:  # the scheduler gone: nothing to unsubscribe from
                pass
    return slots


def _threads(client) -> int:
    """The worker threads the scheduler knows now (all of them: scheduler_info lists
    only a few workers unless told otherwise)."""
    try:
        info = client.scheduler_info(n_workers=-1)
    except TypeError:  # distributed before 2025.4
        info = client.scheduler_info()
    return max(sum(int(w.get("nthreads", 1)) for w in info.get("workers", {}).values()), 1)


class _Ticks:
    """The events the workers report (on the client's event-loop thread), taken by the
    run's loop for the bar and settled per shard against its report."""

    def __init__(self, run_token):
        self.run = run_token
        self.lock = threading.Lock()
        self.pending: dict[str, int] = {}  # ticked, not shown yet
        self.shown: dict[str, int] = {}  # on the bar
        self.closed: set[str] = set()

    def handler(self, event):
        _, msg = event
        if not isinstance(msg, dict) or msg.get("run") != self.run:
            return
        with self.lock:
            if msg["shard"] not in self.closed:  # not a late tick of a shard counted already
                self.pending[msg["shard"]] = self.pending.get(msg["shard"], 0) + int(msg["events"])

    def take(self) -> int:
        with self.lock:
            n = 0
            for shard, k in self.pending.items():
                self.shown[shard] = self.shown.get(shard, 0) + k
                n += k
            self.pending.clear()
            return n

    def close(self, shard) -> int:
        """The events of ``shard`` on the bar; its later ticks are dropped."""
        with self.lock:
            self.closed.add(shard)
            self.pending.pop(shard, None)
            return self.shown.pop(shard, 0)
