"""``acts-hough process --scheduler`` on real Dask LocalClusters of worker processes
(the ``dask`` extra): a worker killed mid-run, the worker plugin, the job scripts of
the cluster recipe (docs/cluster.md)."""

import os
import pathlib
import signal
import threading

import pyarrow.parquet as pq
import pytest

from acts_hough.dataset.options import ProcessOptions
from acts_hough.dataset.outputs import shard_paths
from acts_hough.dataset.process import run
from acts_hough.io.shards import discover_shards
from acts_hough.io.synthetic import write_toy_shard
from acts_hough.seeder_config import build_config

from .conftest import NEEDS_DASK

pytestmark = pytest.mark.extra

#: one event per batch: a shard ticks after each event, so a worker can be caught mid-shard
OPTIONS = ProcessOptions(build_config(preset_name="colliderml"), batch_events=1)


def _shards(folder, n, events):
    # pile-up enough that a shard takes about a second: a kill lands inside one
    return [write_toy_shard(folder, f"toy{k}", n_events=events, seed=k, first_event=100 * k,
                            n_muons=8, n_pileup=300) for k in range(n)]


def _tables(out):
    return {p.name: pq.read_table(p) for p in sorted((pathlib.Path(out) / "shards").glob("*.parquet"))}


class _Bar:
    n = 0

    def update(self, k):
        self.n += k


@pytest.mark.slow
@pytest.mark.skipif(not hasattr(signal, "SIGKILL"), reason="kills a worker with SIGKILL")
def test_a_worker_killed_mid_run_every_shard_ends_once_outputs_identical(tmp_path):
    distributed = pytest.importorskip("distributed", reason=NEEDS_DASK)
    from acts_hough.dataset.cluster import run_dask
    from acts_hough.dataset.dask_plugin import PROGRESS_TOPIC

    _shards(tmp_path / "in", n=6, events=6)
    undisturbed = run([tmp_path / "in"], tmp_path / "pool", OPTIONS, jobs=1, progress=False)
    assert undisturbed["shards"]["done"] == 6
    shards = discover_shards([tmp_path / "in"])
    out = tmp_path / "dask"
    killed = {}
    lock = threading.Lock()

    def kill_at_first_event(event):  # on the test's own client: the first shard that ticks
        _, msg = event
        with lock:
            if killed:
                return
            killed.update(pid=msg["pid"], shard=msg["shard"],
                          done_before=shard_paths(out, msg["shard"])["done"].exists())
        os.kill(msg["pid"], signal.SIGKILL)

    with distributed.LocalCluster(n_workers=3, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as watcher:
        watcher.subscribe_topic(PROGRESS_TOPIC, kill_at_first_event)
        ended, bar = [], _Bar()
        run_dask(cluster.scheduler_address, shards, out, OPTIONS, ended.append, bar)
        watcher.unsubscribe_topic(PROGRESS_TOPIC)
        assert killed and not killed["done_before"], "no worker was killed in the middle of a shard"
        # every shard ended exactly once, done; the events on the bar counted once
        assert sorted(r["name"] for r in ended) == sorted(sh.name for sh in shards)
        assert {r["status"] for r in ended} == {"done"}
        assert bar.n == 36
        # the killed worker's shard was done again, by another process
        rec = next(r for r in ended if r["name"] == killed["shard"])
        assert not rec["worker"].endswith(f":{killed['pid']}")
        # the outputs are those of the undisturbed run, byte for byte in content
        a, b = _tables(tmp_path / "pool"), _tables(out)
        assert a.keys() == b.keys() and len(a) == 12
        for k in a:
            assert a[k].equals(b[k]), k
        # and a rerun on the cluster finds every shard done (valid records, checksums)
        # and leaves none of the killed worker's temporary files behind
        again = run([tmp_path / "in"], out, OPTIONS, scheduler=cluster.scheduler_address, progress=False)
    assert again["shards"] == {"total": 6, "done": 0, "skipped": 6, "failed": 0}
    assert again["metrics"] == undisturbed["metrics"]
    assert not list((out / "shards").glob(".*.tmp-*"))


def test_the_worker_plugin_readies_every_worker_restores_malloc_stops_the_profiler(tmp_path):
    distributed = pytest.importorskip("distributed", reason=NEEDS_DASK)
    from acts_hough.dataset.malloc import MMAP_THRESHOLD

    _shards(tmp_path / "in", n=2, events=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        # Dask's nanny fixes glibc's thresholds in the workers' environment
        assert set(client.run(os.environ.get, "MALLOC_TRIM_THRESHOLD_").values()) == {"65536"}
        summary = run([tmp_path / "in"], tmp_path / "out", OPTIONS, scheduler=cluster.scheduler_address,
                      progress=False)
        assert summary["shards"]["done"] == 2 and summary["throughput"]["workers"] == 2
        # after the run: each worker holds the run's seeder, and its malloc keeps a
        # freed 1 MiB block (an mmap'ed one would be faulted in again on each reuse)
        built = client.run(_seeders)
        assert all(OPTIONS.fingerprint() in keys for keys in built.values()), built
        faults = client.run(_faults_of_reused_block, MMAP_THRESHOLD // 32)
        # and its statistical profiler no longer samples the tasks' stacks
        assert set(client.run(_profiler_running).values()) == {False}
    assert all(f < 16 for f in faults.values()), faults


def _profiler_running(dask_worker):
    return dask_worker.periodic_callbacks["profile"].is_running()


def _seeders():
    from acts_hough.dataset.event import _SEEDERS

    return sorted(_SEEDERS)


def _faults_of_reused_block(nbytes):
    """Minor page faults of 20 allocations, writes and frees of ``nbytes``."""
    import resource

    import numpy as np

    np.ones(nbytes // 8)  # one first, that may grow the heap
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(20):
        a = np.ones(nbytes // 8)
        del a
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before


# ------------------------------------------------ the cluster recipe (docs/cluster.md)
def _script(*argv, timeout=300):
    import subprocess
    import sys

    from .conftest import REPO

    return subprocess.run([sys.executable, str(REPO / "scripts" / "process_on_cluster.py"), *argv],
                          capture_output=True, text=True, timeout=timeout)


def test_the_slurm_job_script_runs_single_threaded_workers_from_the_venv():
    pytest.importorskip("dask_jobqueue", reason=NEEDS_DASK)
    res = _script("--system", "slurm", "--cores", "8", "--memory-per-worker-gb", "2", "--walltime-min", "240",
                  "--venv", "/shared/venv", "--queue", "short", "--account", "hep", "--print-job-script")
    assert res.returncode == 0, res.stderr
    job = res.stdout
    for line in ("#SBATCH -p short", "#SBATCH -A hep", "#SBATCH --cpus-per-task=8", "#SBATCH --mem=15G",
                 "#SBATCH -t 04:00:00", "source /shared/venv/bin/activate",
                 "export NUMBA_CACHE_DIR=$TMPDIR/acts-hough-numba"):
        assert line in job.splitlines(), (line, job)
    worker = next(w for w in job.splitlines() if "dask_worker" in w)
    assert worker.startswith("python -m distributed.cli.dask_worker ")  # the venv's python
    for arg in ("--nworkers 8", "--nthreads 1", "--memory-limit 1.86GiB", "--local-directory $TMPDIR",
                "--lifetime 225m"):
        assert arg in worker, (arg, worker)


def test_the_htcondor_job_runs_the_workers_in_the_container():
    pytest.importorskip("dask_jobqueue", reason=NEEDS_DASK)
    res = _script("--system", "htcondor", "--cores", "4", "--container", "/cvmfs/img/acts-hough.sif",
                  "--bind", "/shared", "--walltime-min", "120", "--print-job-script")
    assert res.returncode == 0, res.stderr
    job = res.stdout
    for line in ("MY.DaskWorkerCores = 4", "MY.DaskWorkerMemory = 16000000000", "+MaxRuntime = 7200"):
        assert line in job.splitlines(), (line, job)
    assert "apptainer exec --bind /shared /cvmfs/img/acts-hough.sif python -m distributed.cli.dask_worker" in job
    assert "--nworkers 4" in job and "--nthreads 1" in job and "--lifetime 105m" in job


def test_bad_cluster_settings_are_refused_before_any_job():
    from acts_hough.dataset.jobqueue import job_settings

    with pytest.raises(ValueError, match="batch system 'pbs'"):
        job_settings("pbs")
    with pytest.raises(ValueError, match="not both"):
        job_settings("slurm", venv="/v", container="/c.sif")
    with pytest.raises(ValueError, match="wall time"):
        job_settings("slurm", walltime_min=10)


@pytest.mark.slow
def test_the_local_stand_in_runs_process_end_to_end(tmp_path):
    pytest.importorskip("distributed", reason=NEEDS_DASK)
    import json

    _shards(tmp_path / "in", n=2, events=2)
    res = _script("--system", "local", "--cores", "2", "--", str(tmp_path / "in"), "-o", str(tmp_path / "out"),
                  "-q", "--batch-events", "1")
    assert res.returncode == 0, res.stderr[-3000:]
    s = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert s["shards"]["done"] == 2 and s["throughput"]["workers"] == 2
    assert s["throughput"]["scheduler"].startswith("tcp://")
    assert s["tracking_latency"]["process_events_per_cpu_s"] > 0
