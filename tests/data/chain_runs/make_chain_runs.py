"""Make the chain runs of tests/data/chain_runs/ with the project's own chain.

    python tests/data/chain_runs/make_chain_runs.py     # from the repository root

Two tiny runs, both seeders: ``gun`` (2 muon-gun events, <mu> = 0, seed 3, no dataset)
and ``ttbar`` (1 ttbar event at <mu> = 3, seed 5, with its dataset, whose plane the
report's pictures redraw). Of each output folder it keeps what the report and show
read (summary.json, performance.root, timing.csv, dataset/), not the generated HepMC3
files; a model file under the repository's models/ is written as the shipped model's
name (resolve_model reads it back), so that the files hold no machine path.
"""

from __future__ import annotations

import json
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
sys.path.insert(0, str(REPO))

from acts_hough.cli import main  # noqa: E402
from acts_hough.hough.classifier import MODEL_NAMES, models_dir  # noqa: E402

RUNS = {
    "gun": ["--gun-particles", "2", "-n", "2", "--seed", "3", "--no-dataset"],
    "ttbar": ["--ttbar", "--ttbar-pu", "3", "-n", "1", "--seed", "5"],
}
KEPT = ("summary.json", "performance.root", "timing.csv", "dataset")


def shipped_names(value):
    """``value`` with every path of a shipped model replaced by the model's name."""
    if isinstance(value, dict):
        return {k: shipped_names(v) for k, v in value.items()}
    if isinstance(value, list):
        return [shipped_names(v) for v in value]
    if isinstance(value, str):
        for name in MODEL_NAMES:
            if value == str(models_dir() / f"peak_cnn_{name}.onnx"):
                return name
    return value


def make(name: str, options: list, work: Path) -> None:
    out = work / name
    rc = main(["chain", *options, "--seeding", "both", "-j", "1", "-q", "-o", str(out),
               "--cache-dir", str(work / "cache")])
    if rc != 0:
        raise SystemExit(f"the {name} chain failed (exit {rc})")
    target = HERE / name
    shutil.rmtree(target, ignore_errors=True)
    target.mkdir()
    for kept in KEPT:
        if (out / kept).is_dir():
            shutil.copytree(out / kept, target / kept)
        elif (out / kept).is_file():
            shutil.copy2(out / kept, target / kept)
    summary = shipped_names(json.loads((out / "summary.json").read_text()))
    (target / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")


if __name__ == "__main__":
    with tempfile.TemporaryDirectory() as tmp:
        for run_name, run_options in RUNS.items():
            make(run_name, run_options, Path(tmp))
