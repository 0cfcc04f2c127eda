"""The commands that make the report's runs and the report again."""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path


def add_reproduce_section(report) -> None:
    d = report.doc
    inp = report.inputs
    runs = [r for r in [inp.muon, inp.ttbar] if r is not None]
    runs += [r for _, r in inp.compare if r not in runs]
    if not runs:
        return
    d.h(2, "Reproduce")
    cmds = [f"`{reproduce_command(r)}`" for r in runs]
    paths = " ".join(shown_path(r.path) for r in [inp.muon, inp.ttbar] if r is not None)
    comp = " ".join(f"{lab}={shown_path(r.path)}" for lab, r in inp.compare)
    cmds.append(f"`acts-hough report {paths} -o {shown_path(report.out)}"
                + (f" --compare {comp}" if comp else "") + "`")
    d.bullets(cmds)
    commit = _git_commit()
    if commit:
        d.p(f"Report built at acts-hough commit `{commit}`.")


def reproduce_command(run) -> str:
    """The full_chain_odd.py command line that makes a run like ``run`` (from its summary)."""
    s = run.summary
    args = ["python scripts/full_chain_odd.py"]
    if run.kind == "ttbar":
        args.append("--ttbar")
        if run.pileup != 200:  # the chain's default ttbar pile-up
            args.append(f"--ttbar-pu {run.pileup:g}")
    else:
        m = re.search(r"\((\d+) per event", run.sample)
        if m:
            args.append(f"--gun-particles {m.group(1)}")
        if run.pileup:
            args.append(f"--gun-pu {run.pileup:g}")
    args.append(f"-n {run.events}")
    kinds = list(dict.fromkeys(e.get("seeder", name) for name, e in run.seeders.items()))
    configs = list(dict.fromkeys(e["config"] for e in run.seeders.values() if "config" in e))
    args.append("--seeding " + (",".join(kinds) if kinds else "both"))
    if configs and configs != ["default"]:
        args.append("--triplet-config " + " ".join(configs))
    if s.get("threads") is not None:
        args.append(f"-j {s['threads']}")
    if s.get("seed") is not None and s.get("seed") != 42:  # the chain's default seed
        args.append(f"--seed {s['seed']}")
    if run.classifier:
        args.append(f"--model {run.classifier}")
    args.append(f"-o {shown_path(run.path)}")
    return " ".join(args)


def shown_path(path) -> str:
    """The path relative to the working directory when below it, else out/NAME (no machine paths)."""
    rel = os.path.relpath(Path(path).resolve(), Path.cwd().resolve())
    return Path(rel).as_posix() if not rel.startswith("..") else f"out/{Path(path).name}"


def _git_commit() -> str | None:
    try:
        res = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip() or None if res.returncode == 0 else None
