"""The report's resolved tracks: both branches after ACTS's greedy ambiguity resolution."""

from __future__ import annotations

from acts_hough import histograms as H
from acts_hough.report.numbers import fmt
from acts_hough.report.sections.tracking import branch_efficiency_figures


def add_resolved_section(report) -> None:
    d = report.doc
    run = report.inputs.with_both_seeders()
    d.h(2, "Resolved tracks (greedy ambiguity resolution after the CKF)")
    if run is None or not all("resolved" in run.seeders.get(b, {}) for b in ("hough", "triplet")):
        d.note("skipped: needs a run with both seeders and the ambiguity resolution (chain default; "
               "not with --no-ambiguity or runs older than it).")
        report.missing.append("resolved tracks: no run with both seeders and --ambiguity")
        return
    info = f"{run.path.name}: {run.sample}, {run.events} events"
    d.figures(branch_efficiency_figures(report, run, H.RESOLVED, "resolved_eff", "Resolved-track efficiency", info))
    rows = []
    for branch in ("hough", "triplet"):
        e = run.seeders[branch]
        tr, rs = e.get("tracking", {}), e["resolved"]
        rows.append([branch, fmt(tr.get("efficiency"), 4), fmt(rs.get("efficiency"), 4),
                     fmt(tr.get("duplicate_ratio"), 3), fmt(rs.get("duplicate_ratio"), 4),
                     fmt(rs.get("fake_ratio"), 4), fmt(tr.get("tracks_per_event"), 0),
                     fmt(rs.get("tracks_per_event"), 0), fmt(rs.get("time_per_event_s"), 4)])
    d.table(["seeds", "CKF efficiency", "resolved efficiency", "CKF duplicate ratio", "resolved duplicate ratio",
             "resolved fake ratio", "CKF tracks/event", "resolved tracks/event", "resolution s/event"], rows,
            caption="From summary.json (ACTS performance writers; particles_selected; greedy resolution with "
                    "maximumSharedHits 3, nMeasurementsMin 7, as ACTS's full_chain_odd.py)")

