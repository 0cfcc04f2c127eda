"""The paper's Table 3: average peaks per event in each eta slice, ours and the paper's."""

from __future__ import annotations

import csv

import numpy as np

from acts_hough import histograms as H
from acts_hough.hough.slicing import PAPER_SLICE_CENTRES
from acts_hough.report import paper, stats
from acts_hough.report.document import Doc
from acts_hough.report.labels import NO_CNN

N_SLICES = len(PAPER_SLICE_CENTRES)
HEADERS = ["# slice", "finding: total peaks", "finding: true peaks", "filtering: total peaks",
           "filtering: true peaks"]
#: the columns: (stage, summary key of the per-event average, per-event key of the counts)
COLUMNS = tuple((stage, key, pe_key) for stage in (H.FINDING, H.FILTERING)
                for key, pe_key in (("peaks_per_event_by_slice", "peaks_by_slice"),
                                    ("true_peaks_per_event_by_slice", "true_peaks_by_slice")))
CSV_NAMES = ("finding_total", "finding_true", "filtering_total", "filtering_true")
TOTAL_NAMES = ("total peaks at finding", "true peaks at finding", "total peaks after filtering",
               "true peaks after filtering")


def table3_rows(run):
    """[(slice, (mean, err) x 4, (mean, spread err) x 4)] + total row, from summary.json."""
    n_ev = run.events
    cols = []
    for stage, key, pe_key in COLUMNS:
        s = run.peaks.get(stage, {})
        per_ev = np.asarray(s.get(key) or [np.nan] * N_SLICES, float)
        counts = per_ev * n_ev
        mean, err = stats.poisson_per_event(np.append(counts, counts.sum()), n_ev)
        pe = (s.get("per_event") or {}).get(pe_key)
        if pe:
            arr = np.asarray(pe, float)
            arr = np.hstack([arr, arr.sum(axis=1, keepdims=True)])
            _, spread = stats.per_event_mean(arr)
        else:
            spread = np.full(N_SLICES + 1, np.nan)
        cols.append((mean, err, spread))
    return [("Total" if i == N_SLICES else i, [(c[0][i], c[1][i], c[2][i]) for c in cols])
            for i in range(N_SLICES + 1)]


def _paper_row(sl):
    return paper.TABLE3_TOTAL if sl == "Total" else paper.TABLE3[sl]


def paper_busiest_slices(n=2) -> list[int]:
    """The paper's ``n`` slices with the most peaks at finding, in slice order."""
    finding_total = {sl: row[0][0] for sl, row in paper.TABLE3.items()}
    return sorted(sorted(finding_total, key=finding_total.get, reverse=True)[:n])


def add_table3_section(report) -> None:
    d = report.doc
    d.h(2, "Average number of peaks per event in each η slice (Table 3)")
    run = report.inputs.ttbar
    if run is None or not run.peaks:
        d.note("skipped: no ttbar run with the Hough seeder.")
        report.missing.append("Table 3: no ttbar run")
        return
    rows = table3_rows(run)
    md_rows = [[f"**{sl}**"] + [f"{m:.1f} ± {e:.1f}" for m, e, _ in vals] for sl, vals in rows]
    d.table(HEADERS, md_rows, caption=(
        f"Ours: average peaks per event over {run.events} {run.sample} events; ± √N / events "
        "(the paper's convention). " + ("" if run.has_filter else "No CNN in this run: filtering = finding.")))
    cmp_rows = []
    for sl, vals in rows:
        cells = [f"**{sl}**"]
        for (m, _e, _s), (p, _pe) in zip(vals, _paper_row(sl), strict=True):
            cells.append(f"{p:.1f} / {m:.1f} ({m / p:.2f}×)" if p else "n/a")
        cmp_rows.append(cells)
    d.table(HEADERS, cmp_rows, caption=f"Paper / ours (ours ÷ paper) per slice; the paper: {paper.TABLE3_EVENTS} "
            "events, Geant4 simulation, real ODD")
    _write_tables(report, run, rows, md_rows)
    tot = rows[N_SLICES][1]
    spread = tot[0][2]
    text = "Tables as [CSV](tables/peaks_per_slice.csv)"
    if np.isfinite(spread):
        text += (f" (with the spread across events as a second uncertainty: e.g. total peaks at "
                 f"finding ± {spread:.1f} from the event-to-event spread against ± {tot[0][1]:.1f} "
                 "from √N, the difference being the event-to-event variation of the pile-up)")
    d.p(text + " and [Markdown](tables/peaks_per_slice.md).")
    _reading(report, run, rows)


def _write_tables(report, run, rows, md_rows) -> None:
    """tables/peaks_per_slice.csv (both uncertainties, the paper's values) and .md."""
    csv_path = report.table_path("peaks_per_slice.csv")
    with csv_path.open("w", newline="") as f:
        w = csv.writer(f)
        header = ["slice", "eta_centre"]
        for nme in CSV_NAMES:
            header += [nme, f"{nme}_err_poisson", f"{nme}_err_events", f"paper_{nme}", f"paper_{nme}_err"]
        w.writerow(header)
        for sl, vals in rows:
            line = [sl, "" if sl == "Total" else round(PAPER_SLICE_CENTRES[sl], 3)]
            for (m, e, s), (p, pe) in zip(vals, _paper_row(sl), strict=True):
                line += [f"{m:.4f}", f"{e:.4f}", "" if not np.isfinite(s) else f"{s:.4f}", p, pe]
            w.writerow(line)
    md_path = report.table_path("peaks_per_slice.md")
    sub = Doc(report.out)
    sub.table(HEADERS, md_rows, caption=f"Average peaks per event, {run.events} events")
    md_path.write_text(sub.markdown())
    report.written["tables"] += [csv_path, md_path]


def _reading(report, run, rows) -> None:
    """The busiest slices and the true fraction against the paper's; the side-by-side rows."""
    tot = rows[N_SLICES][1]
    fin = np.array([v[0][0] for _, v in rows[:N_SLICES]])
    busiest = np.argsort(fin)[::-1][:2]
    theirs = paper_busiest_slices(2)
    theirs_total = [paper.TABLE3[sl][0][0] for sl in theirs]
    paper_true, paper_total = paper.TABLE3_TOTAL[1][0], paper.TABLE3_TOTAL[0][0]
    report.doc.p(
        f"The busiest slices are {busiest[0]} and {busiest[1]} ({fin[busiest[0]]:.0f} and "
        f"{fin[busiest[1]]:.0f} peaks per event; the paper: {theirs[0]} and {theirs[1]} with "
        f"{theirs_total[0] / 1e3:.1f}k and {theirs_total[1] / 1e3:.1f}k, at "
        f"|η| ≈ {abs(PAPER_SLICE_CENTRES[theirs[0]]):.2f} where the strip barrel meets the end caps). "
        f"True peaks are {tot[1][0] / tot[0][0]:.1%} of the peaks at finding (paper: {paper_true / paper_total:.1%}).")
    for j, (name, pv) in enumerate(zip(TOTAL_NAMES, paper.TABLE3_TOTAL, strict=True)):
        m, e, _ = tot[j]
        extra = "" if run.has_filter or j < 2 else " (no CNN)"
        report.compare_with_paper(f"ttbar: {name} per event", paper.TAB_PEAKS, f"{pv[0]:.1f} ± {pv[1]:.1f}",
                                  f"{m:.1f} ± {e:.1f}{extra}",
                                  f"{m - pv[0]:+.1f} ({m / pv[0]:.2f}×)" if not extra else NO_CNN)
    report.compare_with_paper("ttbar: two busiest slices (finding)", paper.TAB_PEAKS,
                              f"{theirs[0]} and {theirs[1]} ({theirs_total[0]:.1f}, {theirs_total[1]:.1f})",
                              f"{busiest[0]} and {busiest[1]} ({fin[busiest[0]]:.1f}, {fin[busiest[1]]:.1f})",
                              "same slices" if set(busiest.tolist()) == set(theirs) else "different slices")
