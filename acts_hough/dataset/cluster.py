"""The shards on a Dask distributed cluster (``acts-hough process --scheduler``): the
output folder must be on a file system the workers share."""

from __future__ import annotations

from acts_hough.dataset.pool import worker_failed
from acts_hough.dataset.worker import process_shard


def run_dask(address, shards, out_dir, options, finished, event_bar) -> int:
    """``finished(report)`` of each shard, as it ends; returns the number of workers."""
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
                rep = worker_failed(sh, e)
            if rep["status"] == "done":
                event_bar.update(rep["stats"]["events"])
            finished(rep)
    return n_workers
