"""The paper's numbers against ours, one row per quantity the other sections compared."""

from __future__ import annotations

import csv

HEADERS = ["quantity", "paper (figure)", "paper", "ours", "difference (ours − paper)"]
CSV_HEADERS = ["quantity", "paper_reference", "paper", "ours", "difference"]


def add_side_by_side_section(report) -> None:
    d = report.doc
    d.h(2, "The paper and ours, side by side")
    if not report.side_by_side:
        d.note("nothing to compare: no input runs.")
        return
    d.table(HEADERS, [list(row) for row in report.side_by_side])
    d.p("Differences of principle: our detector is the ODD rebuilt in Python with Fatras and Gaussian "
        "smearing (the paper: DD4hep ODD, Geant4); our samples are smaller (see the inputs), and the "
        "filtering stage reflects whichever CNN the run used.")
    p = report.table_path("side_by_side.csv")
    with p.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(CSV_HEADERS)
        w.writerows(report.side_by_side)
    report.written["tables"].append(p)
