#!/usr/bin/env python
"""The CNN peak filter: windows from chain datasets, training, ONNX export, evaluation:
``acts-hough train`` (acts_hough/training/cli.py; ``python scripts/train_cnn.py -h``)."""

import sys
from pathlib import Path

# run from a checkout without installing the package
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from acts_hough.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["train", *sys.argv[1:]]))
