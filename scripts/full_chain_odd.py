#!/usr/bin/env python3
"""Full ACTS chain with the Hough seeder and/or ACTS's GridTriplet seeder: ``acts-hough chain``.

Examples:
    python scripts/full_chain_odd.py --ttbar -n 5 --seeding both -o out/ttbar_pu200
    python scripts/full_chain_odd.py --gun-particles 4 -n 10 --seeding hough
See ``--help`` for all options. The chain is acts_hough/acts/chain.py (its stages in
acts_hough/acts/), its options and outputs acts_hough/acts/fullchain.py and summary.py.
"""

import sys
from pathlib import Path

# run from a checkout without installing the package
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from acts_hough.cli import main  # noqa: E402

if __name__ == "__main__":
    sys.exit(main(["chain", *sys.argv[1:]]))
