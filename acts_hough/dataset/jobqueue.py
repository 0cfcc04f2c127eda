"""Dask clusters on batch systems (dask-jobqueue: SLURM, HTCondor) for
``acts-hough process --scheduler``, with the settings the seeder wants (docs/cluster.md).

Each batch job runs ``cores`` worker processes of one thread each: an event is
seeded on one core, and threads would queue for the GIL in its Python parts (about
22 ms an event). Each worker process gets ``memory_per_worker`` (the peak per
process, measured, with a margin). The workers find the package in a virtual
environment on the shared file system (``venv``) or in a container image
(``container``, run with apptainer); the outputs go to the shared file system
(``process -o``), Dask's own scratch to the node (``local_directory``).
"""

from __future__ import annotations

import shlex

from acts_hough.extras import require

SYSTEMS = ("slurm", "htcondor")
#: memory of one worker process on ttbar PU200: a worker keeps its shard's truth
#: arrays until the shard's perf file is written, so its peak grows with the shard:
#: 0.87 GB on a 25-event shard, 1.15 GB on a 125-event one (``process -j 1``, peak
#: resident set, issue 30), about 2.9 MB an event, so about 3.7 GB on a shard of
#: 1,000 events (a ColliderML file); 4 GB covers that
MEMORY_PER_WORKER_GB = 4.0
#: a worker retires this long before its job's wall time ends, handing its shard back
#: to the scheduler instead of being killed in the middle of it
RETIRE_BEFORE_END_MIN = 15


def job_settings(system: str, *, cores: int = 8, memory_per_worker_gb: float = MEMORY_PER_WORKER_GB,
                 walltime_min: int = 240, venv: str | None = None, container: str | None = None,
                 bind: tuple = (), local_directory: str = "$TMPDIR", log_directory: str | None = None,
                 queue: str | None = None, account: str | None = None, disk_gb: float = 10.0) -> dict:
    """The keyword arguments of the dask-jobqueue cluster class of ``system``."""
    if system not in SYSTEMS:
        raise ValueError(f"batch system {system!r}: one of {', '.join(SYSTEMS)}")
    if cores < 1 or memory_per_worker_gb <= 0 or walltime_min <= RETIRE_BEFORE_END_MIN:
        raise ValueError(f"cores >= 1, memory per worker > 0 and a wall time of more than "
                         f"{RETIRE_BEFORE_END_MIN} min are needed (got {cores}, {memory_per_worker_gb}, "
                         f"{walltime_min})")
    if venv and container:
        raise ValueError("a virtual environment or a container, not both")
    prologue = [
        # one thread per worker: no library may start a pool of its own beside it
        "export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1",
        # the compiled kernels: cached per node, not on the shared file system
        f"export NUMBA_CACHE_DIR={local_directory}/acts-hough-numba",
    ]
    python = None
    if venv:  # the environment's python, not the submitting one's
        prologue.append(f"source {shlex.quote(venv)}/bin/activate")
        python = "python"
    if container:
        binds = "".join(f" --bind {shlex.quote(b)}" for b in bind)
        python = f"apptainer exec{binds} {shlex.quote(container)} python"
    life = walltime_min - RETIRE_BEFORE_END_MIN
    kw = dict(
        cores=cores, processes=cores, memory=f"{cores * memory_per_worker_gb:g}GB",
        job_script_prologue=prologue, local_directory=local_directory,
        # retire before the batch system's kill, staggered so the jobs do not all go at once
        worker_extra_args=["--lifetime", f"{life}m", "--lifetime-stagger", "4m"],
    )
    if python:
        kw["python"] = python
    if log_directory:
        kw["log_directory"] = log_directory
    if system == "slurm":
        kw.update(walltime=f"{walltime_min // 60:02d}:{walltime_min % 60:02d}:00")
        if queue:
            kw["queue"] = queue
        if account:
            kw["account"] = account
    else:
        kw.update(disk=f"{disk_gb:g}GB",
                  job_extra_directives={"+MaxRuntime": str(walltime_min * 60)})
    return kw


def batch_cluster(system: str, **settings):
    """A dask-jobqueue cluster (nothing submitted yet: ``cluster.scale(jobs=N)`` or
    ``cluster.adapt(...)`` does) with the settings of ``job_settings``."""
    kw = job_settings(system, **settings)  # before the import: a bad setting needs no extra
    jq = require("dask_jobqueue", "a batch-system Dask cluster")
    return {"slurm": jq.SLURMCluster, "htcondor": jq.HTCondorCluster}[system](**kw)
