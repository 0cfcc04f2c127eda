"""Windows files: a WindowSet's ``.npz`` and the JSON beside it that names the chain
datasets it was built from (the model card quotes them)."""

from __future__ import annotations

import json
import time
from pathlib import Path

from acts_hough.training.config import engine_config
from acts_hough.training.data import WindowSet, build_windows


def sidecar(windows_file) -> Path:
    """The JSON beside a windows file: its summary and its datasets."""
    return Path(windows_file).with_suffix(".json")


def write_windows(datasets, output, detector: str = "odd", max_events: int | None = None,
                  fake_fraction: float = 1.0, seed: int = 0, peaks: str = "all") -> dict:
    """Build the windows of ``datasets`` ((name, folder) pairs) into ``output`` and its
    sidecar; returns the sidecar's content."""
    t0 = time.perf_counter()
    from acts_hough.hough.provenance import trained_on

    config = engine_config(detector)
    ws = build_windows(dict(datasets), config, max_events,
                       fake_fraction=fake_fraction, seed=seed, peaks=peaks)
    ws.save(output)
    s = ws.summary()
    s["build_s"] = time.perf_counter() - t0
    s["datasets"] = {k: str(v) for k, v in datasets}
    s["trained_on"] = trained_on(config)  # the detector and field of the windows' seeder
    sidecar(output).write_text(json.dumps(s, indent=2) + "\n")
    return s


def _files(windows_files) -> list:
    return [windows_files] if isinstance(windows_files, (str, Path)) else list(windows_files)


def load_windows(files) -> WindowSet:
    """One WindowSet from one or more windows files (joined in this order)."""
    sets = [WindowSet.load(f) for f in _files(files)]
    return sets[0] if len(sets) == 1 else WindowSet.concatenate(sets)


def windows_trained_on(windows_files) -> dict | None:
    """The detector and field the windows files' seeder ran with (their sidecars; None:
    not recorded); windows of different detectors or fields are refused."""
    if windows_files is None:
        return None
    seen = []
    for f in _files(windows_files):
        where = json.loads(sidecar(f).read_text()).get("trained_on") if sidecar(f).is_file() else None
        if where is not None and where not in seen:
            seen.append(where)
    if len(seen) > 1:
        raise ValueError(f"windows files of different detectors or fields: {seen}; train one network per detector")
    return seen[0] if seen else None


def built_from(windows_files) -> dict:
    """The chain outputs windows files were built from (their sidecars), if known."""
    if windows_files is None:
        return {}
    files = _files(windows_files)
    datasets = {}
    for f in files:
        if sidecar(f).is_file():
            datasets.update(json.loads(sidecar(f).read_text()).get("datasets") or {})
    if not datasets:
        return {}
    return {"file": Path(files[0]).name if len(files) == 1 else [Path(f).name for f in files],
            "datasets": datasets}
