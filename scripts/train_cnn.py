#!/usr/bin/env python
"""The CNN peak filter: windows from chain datasets, training, ONNX export, evaluation.

See ``acts_hough/training/cli.py`` (``python scripts/train_cnn.py -h``).
"""

import sys

from acts_hough.training.cli import main

if __name__ == "__main__":
    sys.exit(main())
