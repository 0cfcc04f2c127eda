"""``acts-hough report``: arguments and entry point."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _label_run(s: str):
    if "=" not in s:
        raise argparse.ArgumentTypeError(f"expected LABEL=RUN_DIR, got {s!r}")
    label, path = s.split("=", 1)
    if not label or not path:
        raise argparse.ArgumentTypeError(f"expected LABEL=RUN_DIR, got {s!r}")
    return label, Path(path)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR",
                   help="output folders of scripts/full_chain_odd.py (single muons at <mu>=0 and/or ttbar); "
                        "each is recognised from its summary.json")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="REPORT_DIR",
                   help="report folder (report.md, report.html, figures/, tables/)")
    p.add_argument("--ttbar", type=Path, default=None, metavar="RUN_DIR",
                   help="the ttbar run of the seeding, Table 3, full-chain and timing sections "
                        "(default: among RUN_DIRs, the highest pile-up, most events, with a CNN)")
    p.add_argument("--muons", type=Path, default=None, metavar="RUN_DIR",
                   help="the single-muon <mu>=0 run (default: among RUN_DIRs, the most events)")
    p.add_argument("--compare", nargs="+", type=_label_run, default=None, metavar="LABEL=RUN_DIR",
                   help="runs for the model comparison, e.g. nominal=RUN1 medium=RUN2 small=RUN3 "
                        "(default: the ttbar RUN_DIRs with distinct classifier models)")


def main(args) -> int:
    from acts_hough.report.build import build_report
    from acts_hough.report.runs import RunError

    extra = [p for p in (args.ttbar, args.muons) if p is not None]
    for p in list(args.runs) + extra + [p for _, p in (args.compare or [])]:
        if not Path(p).is_dir():
            print(f"acts-hough report: no such folder: {p}", file=sys.stderr)
            return 2
    from acts_hough.atomic import output_folder_problem

    if (problem := output_folder_problem(args.output)) is not None:
        print(f"acts-hough report: --output: {problem}", file=sys.stderr)
        return 2
    try:
        res = build_report(args.runs, args.output, compare=args.compare, ttbar=args.ttbar, muons=args.muons)
    except RunError as exc:
        print(f"acts-hough report: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {res['markdown']} and {res['html']} ({len(res['figures'])} figures, "
          f"{len(res['tables'])} tables)")
    return 0
