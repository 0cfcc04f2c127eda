#!/usr/bin/env python3
"""Validate the ODD replica against the real ODD: ``acts-hough validate`` (its module,
acts_hough/acts/validate.py, says what it checks). ``--help`` for the options."""

import sys
from pathlib import Path

# run from a checkout without installing the package
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from acts_hough.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["validate", *sys.argv[1:]]))
