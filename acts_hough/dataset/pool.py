"""The shards on this machine: in this process (one job) or in a pool of worker
processes that report their events' progress through a queue."""

from __future__ import annotations

import os
import time

from acts_hough.dataset.worker import process_shard


def run_local(shards, out_dir, options, jobs, finished, event_bar):
    """``finished(report)`` of each shard, as it ends; ``event_bar.update(n)``: progress."""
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
                    rep = worker_failed(sh, e)
                finished(rep)
        _drain(ticks, event_bar, queue.Empty)


def worker_failed(shard, e) -> dict:
    """The report of a shard whose worker died or raised."""
    return {"status": "failed", "name": shard.name, "file": shard.hits,
            "reason": f"worker failed: {type(e).__name__}: {e}"}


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
