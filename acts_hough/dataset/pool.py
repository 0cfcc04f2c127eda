"""The shards on this machine: in this process (one job) or in a pool of worker
processes that report their shards' starts and their events' progress through a queue.

A worker that dies (the OOM killer, a ``kill``) breaks the whole pool: every shard in
it fails with BrokenProcessPool, the queued ones too. So a broken pool is rebuilt for
the shards that had not started, and the shards that were running when it broke are
retried once each, alone in a pool of one worker: the shard that kills its worker
fails, the ones that only ran beside it are done.
"""

from __future__ import annotations

import contextlib
import os
import signal
import time

from acts_hough.dataset.worker import process_shard

#: the reason of a shard whose worker died on it twice
DIED_TWICE = ("its worker died twice while processing it (killed, or out of memory?); "
              "the other shards went on")


#: pools that may break in a row before any shard starts (a worker killed as it starts)
MAX_FRUITLESS_POOLS = 2


def run_local(shards, out_dir, options, jobs, finished, event_bar):
    """``finished(report)`` of each shard, as it ends; ``event_bar.update(n)``: progress.
    KeyboardInterrupt (Ctrl-C) stops the workers at once and propagates."""
    if jobs <= 1:
        for sh in shards:
            finished(process_shard(sh, out_dir, options, progress=event_bar.update))
        return
    waiting = list(shards)
    fruitless = 0  # pools in a row that broke before any shard started
    while waiting:
        before = len(waiting)
        died, waiting = _run_pool(waiting, out_dir, options, min(jobs, len(waiting)), finished, event_bar)
        for sh in died:  # each alone: a second death is its own
            again, _ = _run_pool([sh], out_dir, options, 1, finished, event_bar)
            for lost in again:
                finished(worker_failed(lost, DIED_TWICE))
        fruitless = fruitless + 1 if waiting and not died and len(waiting) == before else 0
        if fruitless > MAX_FRUITLESS_POOLS:  # workers that die on start: no rebuild helps
            for sh in waiting:
                finished(worker_failed(sh, f"{fruitless} worker pools in a row broke before any shard started"))
            return


def _run_pool(shards, out_dir, options, jobs, finished, event_bar):
    """Run ``shards`` in a pool of ``jobs`` workers until all have reported or the pool
    breaks; returns (the shards that were running when it broke, those not started)."""
    import multiprocessing as mp
    import queue
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    from concurrent.futures.process import BrokenProcessPool

    ctx = mp.get_context("spawn")
    # the progress queue reaches the workers through their initializer (no manager
    # process that could outlive this one)
    messages = ctx.Queue()
    pool = ProcessPoolExecutor(max_workers=jobs, mp_context=ctx, initializer=_worker_init,
                               initargs=(messages, os.getpid()))
    started, reported = set(), set()
    broken = False
    try:
        with _sigint_blocked():  # the workers start in submit()
            todo = {pool.submit(_worker_shard, sh, out_dir, options): sh for sh in shards}
        while todo:
            done, _ = wait(todo, timeout=0.25, return_when=FIRST_COMPLETED)
            _drain(messages, event_bar, started, queue.Empty)
            for f in done:
                sh = todo.pop(f)
                try:
                    rep = f.result()
                except BrokenProcessPool:
                    broken = True
                    continue
                except Exception as e:  # the call itself failed (its arguments would not pickle)
                    rep = worker_failed(sh, e)
                reported.add(sh.name)
                finished(rep)
        _drain(messages, event_bar, started, queue.Empty)
    except BaseException:  # Ctrl-C: the workers go now, not after every queued shard
        pool.shutdown(wait=False, cancel_futures=True)
        _terminate(ctx)
        raise
    pool.shutdown(wait=True)
    if not broken:
        return [], []
    lost = [sh for sh in shards if sh.name not in reported]
    return [sh for sh in lost if sh.name in started], [sh for sh in lost if sh.name not in started]


@contextlib.contextmanager
def _sigint_blocked():
    """SIGINT blocked in this thread meanwhile: the workers started meanwhile inherit
    the mask (across exec too), so a Ctrl-C while one imports gives no traceback there.
    A SIGINT meanwhile reaches this process when the block ends."""
    if not hasattr(signal, "pthread_sigmask"):
        yield
        return
    signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _terminate(ctx):
    """End this process's pool workers (SIGTERM) and wait for them, briefly."""
    children = ctx.active_children()
    for p in children:
        p.terminate()
    for p in children:
        p.join(timeout=2.0)


def worker_failed(shard, reason) -> dict:
    """The report of a shard whose worker died or raised (``reason``: text or exception)."""
    if isinstance(reason, BaseException):
        reason = f"{type(reason).__name__}: {reason}"
    return {"status": "failed", "name": shard.name, "file": shard.hits, "reason": f"worker failed: {reason}"}


_WORKER_MESSAGES = None


def _worker_init(messages, parent_pid):
    """In each worker: the message queue; glibc's malloc thresholds at their grown
    values (acts_hough.dataset.malloc); SIGINT ignored (a Ctrl-C reaches the whole
    process group: the parent decides, and ends the workers); and a watchdog that ends
    the worker when its parent is gone (killed with ``kill -9``), instead of leaving it
    idle for good."""
    global _WORKER_MESSAGES
    _WORKER_MESSAGES = messages
    import threading

    from acts_hough.dataset.malloc import restore_glibc_malloc

    restore_glibc_malloc(force=True)  # two workers faulting in fresh pages every event share the memory bus

    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch():
        while True:
            time.sleep(0.5)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="parent-watchdog").start()


def _worker_shard(shard, out_dir, options):
    _WORKER_MESSAGES.put(("started", shard.name))
    return process_shard(shard, out_dir, options, lambda n: _WORKER_MESSAGES.put(("events", n)))


def _drain(messages, bar, started: set, empty):
    """Take the workers' messages: events done (to the bar), shards started."""
    n = 0
    while True:
        try:
            kind, value = messages.get_nowait()
        except empty:
            break
        if kind == "events":
            n += value
        else:
            started.add(value)
    if n:
        bar.update(n)
