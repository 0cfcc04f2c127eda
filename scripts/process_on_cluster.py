"""``acts-hough process`` on a batch system through Dask (docs/cluster.md).

    python scripts/process_on_cluster.py --system slurm --jobs 50 --cores 8 \\
        --venv /shared/venv --walltime-min 240 -- /shared/colliderml/ttbar_pu200 -o /shared/out/proc
    python scripts/process_on_cluster.py --system slurm --cores 8 --venv /shared/venv --print-job-script
    python scripts/process_on_cluster.py --system local --cores 2 -- DATA -o out/proc   # the stand-in

It starts a Dask scheduler here (on the submit node, which must reach the worker
nodes), submits ``--jobs`` batch jobs of ``--cores`` single-threaded workers each
(acts_hough.dataset.jobqueue), and runs ``acts-hough process ARGS --scheduler`` on
them; the jobs end with it. ``--system local``: the same on a LocalCluster of
``--cores`` workers on this machine. The exit code is that of ``process``.
"""

from __future__ import annotations

import argparse
import sys


def parser():
    from acts_hough.dataset.jobqueue import MEMORY_PER_WORKER_GB, SYSTEMS

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--system", choices=(*SYSTEMS, "local"), required=True)
    ap.add_argument("--jobs", type=int, default=1, help="batch jobs (default 1)")
    ap.add_argument("--cores", type=int, default=8, help="cores (= worker processes) per job (default 8)")
    ap.add_argument("--memory-per-worker-gb", type=float, default=MEMORY_PER_WORKER_GB,
                    help=f"memory per worker process (default {MEMORY_PER_WORKER_GB:g})")
    ap.add_argument("--walltime-min", type=int, default=240, help="wall time of a job in minutes")
    ap.add_argument("--venv", help="virtual environment with acts-hough, on the shared file system")
    ap.add_argument("--container", help="apptainer image with acts-hough (instead of --venv)")
    ap.add_argument("--bind", action="append", default=[], help="apptainer --bind (repeatable)")
    ap.add_argument("--local-directory", default="$TMPDIR", help="node-local scratch of the workers")
    ap.add_argument("--log-directory", help="the jobs' logs (shared file system)")
    ap.add_argument("--queue", help="SLURM partition")
    ap.add_argument("--account", help="SLURM account")
    ap.add_argument("--disk-gb", type=float, default=10.0, help="HTCondor disk per job")
    ap.add_argument("--print-job-script", action="store_true", help="print the job script and exit")
    ap.add_argument("process_args", nargs=argparse.REMAINDER,
                    help="after --: the arguments of acts-hough process (inputs, -o ...)")
    return ap


def make_cluster(args):
    if args.system == "local":
        import distributed

        return distributed.LocalCluster(n_workers=args.cores, threads_per_worker=1, processes=True,
                                        dashboard_address=None)
    from acts_hough.dataset.jobqueue import batch_cluster

    return batch_cluster(args.system, cores=args.cores, memory_per_worker_gb=args.memory_per_worker_gb,
                         walltime_min=args.walltime_min, venv=args.venv, container=args.container,
                         bind=tuple(args.bind), local_directory=args.local_directory,
                         log_directory=args.log_directory, queue=args.queue, account=args.account,
                         disk_gb=args.disk_gb)


def main(argv=None) -> int:
    args = parser().parse_args(argv)
    rest = args.process_args[1:] if args.process_args[:1] == ["--"] else args.process_args
    if args.print_job_script:
        if args.system == "local":
            print("--print-job-script: only for a batch system", file=sys.stderr)
            return 2
        with make_cluster(args) as cluster:
            print(cluster.job_script())
        return 0
    if not rest:
        print("the arguments of acts-hough process after --, e.g. -- DATA -o OUT", file=sys.stderr)
        return 2
    if "--scheduler" in rest or "-j" in rest or "--jobs" in rest:
        print("--scheduler and -j are this script's to set", file=sys.stderr)
        return 2
    from acts_hough.cli import main as acts_hough

    with make_cluster(args) as cluster:
        if args.system != "local":
            cluster.scale(jobs=args.jobs)
        return acts_hough(["process", *rest, "--scheduler", cluster.scheduler_address])


if __name__ == "__main__":
    sys.exit(main())
