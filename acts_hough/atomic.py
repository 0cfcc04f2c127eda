"""Atomic outputs: write to a temporary file beside the target, then os.replace.

A crash or an interrupt never leaves a half-written file under the final name;
the temporary file is removed when the writing fails.
"""

from __future__ import annotations

import json
import math
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np


def temp_path(path: Path, suffix: str = "") -> Path:
    """A temporary name in the target's folder (created if needed)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path.with_name(f".{path.name}.tmp-{os.getpid()}{suffix}")


@contextmanager
def atomic_output(path, suffix: str = ""):
    """``with atomic_output(path) as tmp: write(tmp)``; ``path`` appears only when done.

    ``suffix`` keeps writers that insist on an extension (numpy's .npz, ROOT's
    .root) from renaming the temporary file.
    """
    path = Path(path)
    tmp = temp_path(path, suffix)
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def write_text(path, text: str) -> Path:
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return Path(path)


def write_json(path, data) -> Path:
    """JSON with numpy values made plain and NaN/inf written as null."""
    return write_text(path, json.dumps(json_safe(data), indent=2) + "\n")


def json_safe(x):
    """numpy to Python, NaN/inf to None, recursively."""
    if isinstance(x, dict):
        return {str(k): json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [json_safe(v) for v in x]
    if isinstance(x, np.ndarray):
        return json_safe(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, (float, np.floating)):
        x = float(x)
        return x if math.isfinite(x) else None
    return x


def output_folder_problem(path) -> str | None:
    """Why ``path`` cannot be (or become) an output folder, or None when it can.

    Tried, not guessed from permission bits (which say nothing for root or on
    network file systems): the folder is created if needed and a probe file is
    written to it and removed. ``-o README.md/out`` names a file as a parent.
    """
    path = Path(path)
    if path.exists() and not path.is_dir():
        return f"{path} exists and is not a folder"
    for parent in path.parents:
        if parent.exists():
            if not parent.is_dir():
                return f"{parent} is a file, so {path} cannot be a folder"
            break
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        return f"cannot create {path}: {e.strerror or e}"
    probe = path / f".write-probe-{os.getpid()}"
    try:
        probe.write_bytes(b"")
    except OSError as e:
        return f"cannot write to {path}: {e.strerror or e}"
    finally:
        try:
            probe.unlink(missing_ok=True)
        except OSError:
            pass
    return None
