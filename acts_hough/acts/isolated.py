"""Branches run in a process of their own: a seeder known to crash the process (a
segmentation fault in ACTS's C++) must not take the other branches with it. The child
is the same chain on the same generated events with that seeder alone; its summary
entry joins the parent's, or the reason it ended does."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

#: the seeders that run apart when others run too, and why
ISOLATED = {
    "adaptive-hough": "ACTS's AdaptiveHoughTransformSeeder ends the process with a segmentation fault on "
                      "events with pile-up (pyacts 48.1)",
}


def split_isolated(seeders) -> tuple[tuple, tuple]:
    """(the seeders of the main process, those run apart); a seeder alone runs in the main one."""
    apart = tuple(x for x in seeders if x in ISOLATED) if len(seeders) > 1 else ()
    return tuple(x for x in seeders if x not in apart), apart


def run_isolated(argv, name: str, out: Path, cache_dir: Path) -> dict:
    """The summary entry of branch ``name`` from a child chain (``argv``: the parent's
    options, overridden), or {"error": ...} with the way it ended."""
    folder = Path(out) / "isolated" / name
    cmd = [sys.executable, "-m", "acts_hough.cli", "chain", *argv, "--seeding", name, "-o", str(folder),
           "--cache-dir", str(cache_dir), "--no-dataset", "-q"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    summary = folder / "summary.json"
    if proc.returncode == 0 and summary.is_file():
        entry = json.loads(summary.read_text())["seeders"].get(name)
        if entry is not None:
            return {**entry, "isolated": {"output": str(folder.relative_to(out)), "why": ISOLATED[name]}}
    if proc.returncode < 0:
        ended = f"killed by {signal.Signals(-proc.returncode).name}"
    else:
        ended = f"exit code {proc.returncode}"
    said = [line for line in proc.stderr.strip().splitlines() if line and " INFO " not in line]
    tail = " | ".join(said[-3:]) or "no message"
    return {"error": f"{ended} in a process of its own ({ISOLATED[name]}); {tail}"[:600],
            "isolated": {"output": str(folder.relative_to(out)), "why": ISOLATED[name]}}
