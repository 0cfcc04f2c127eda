"""The track reconstruction (CKF) on Hough seeds and on triplet seeds."""

from __future__ import annotations

import numpy as np

from acts_hough import histograms as H
from acts_hough.report import figures as F
from acts_hough.report import numbers as N
from acts_hough.report import paper, stats
from acts_hough.report.binned import worst_bin
from acts_hough.report.labels import ETA_LABEL, PT_LABEL, hough_label, run_info, variable_symbol

C = paper.CLAIMS
#: the lowest-efficiency eta bin is taken among bins with at least this many particles
MIN_PARTICLES_PER_BIN = 5


def _writer_efficiencies(run, label, var):
    """The Hough and the triplet efficiency of ACTS's ``label`` writer vs ``var``."""
    return (run.hist(H.writer_efficiency(H.HOUGH, label, var)),
            run.hist(H.writer_efficiency(H.TRIPLET, label, var)))


def branch_efficiency_figures(report, run, label, fig, ylabel, info, extra=()) -> list:
    """Hough against triplet efficiency of ACTS's ``label`` writer vs eta and pT (and the
    Hough curves of ``extra`` runs); [(png, caption)]."""
    figs = []
    for var, xlabel, logx in (("eta", ETA_LABEL, False), ("LogPt", PT_LABEL, True)):
        read = var  # the variable of the histograms read
        hh, ht = _writer_efficiencies(run, label, read)
        if (hh is None or ht is None) and var == "LogPt":  # runs without log(pT) histograms
            read, logx = "pT", False
            hh, ht = _writer_efficiencies(run, label, read)
        if hh is None or ht is None:
            continue
        series = [F.Series.efficiency("triplet seeds (ACTS GridTriplet)", ht, **F.FINDING),
                  F.Series.efficiency(hough_label(run), hh, **F.FILTERING)]
        for j, r in enumerate(extra):
            he = r.hist(H.writer_efficiency(H.HOUGH, label, read))
            if he is not None and len(he.total) == len(hh.total):
                series.append(F.Series.efficiency(hough_label(r), he, **F.PALETTE[2 + j]))
        png = report.plot(f"{fig}_vs_{var.lower()}", series, xlabel=xlabel, ylabel=ylabel,
                          ratio_label="Hough / triplet", logx=logx, info=info, hline=1.0)
        figs.append((png, f"{ylabel} vs {variable_symbol(var)}"))
    return figs


def add_tracking_section(report) -> None:
    d = report.doc
    d.h(2, "Track reconstruction performance (CKF on Hough seeds and on triplet seeds)")
    inp = report.inputs
    run = inp.with_both_seeders()
    if run is not None and run is not inp.ttbar:
        d.note(f"no ttbar run with both seeders; using {run.path.name} ({run.sample}).")
    if run is None:
        d.note("skipped: needs a run with `--seeding both`.")
        report.missing.append("full chain: no run with both seeders")
        return
    # other runs of the same sample and events with a different classifier (e.g. none):
    # their Hough curve is drawn too
    extra = [r for r in inp.others + [c for _, c in inp.compare]
             if r is not run and r.kind == run.kind and r.sample == run.sample and r.events == run.events
             and "hough" in r.seeders and r.classifier != run.classifier]
    extra = list({(r.classifier or ""): r for r in extra}.values())[:2]
    d.figures(branch_efficiency_figures(report, run, H.TRACK, "tracking_trackeff",
                                        "CKF technical efficiency", run_info(run), extra))
    rows = []
    for name, r in [("hough", run), ("triplet", run)] + [("hough", r) for r in extra]:
        e = r.seeders.get(name, {})
        sd, tr = e.get("seeding", {}), e.get("tracking", {})
        rows.append([hough_label(r) if name == "hough" else "triplet (GridTriplet)",
                     N.fmt(sd.get("seeds_per_event"), 0), N.fmt(sd.get("efficiency"), 4),
                     N.fmt(tr.get("efficiency"), 4), N.fmt(tr.get("fake_ratio"), 4),
                     N.fmt(tr.get("duplicate_ratio"), 3), N.fmt(tr.get("tracks_per_event"), 0),
                     N.fmt(sd.get("time_per_event_s"), 3), N.fmt(tr.get("time_per_event_s"), 3)])
    d.table(["seeder", "seeds/event", "seed efficiency", "CKF efficiency", "fake ratio", "duplicate ratio",
             "tracks/event", "seeding s/event", "CKF s/event"], rows,
            caption="From summary.json (ACTS performance writers; particles_selected)")
    _reading(report, run)


def _reading(report, run) -> None:
    """The CKF efficiency against the paper's: everywhere, in the worst eta bin, at low pT."""
    eff_min, low_pt = C["ckf_eff_min"], C["ckf_eff_low_pt"]
    heff = run.seeders.get("hough", {}).get("tracking", {}).get("efficiency")
    teff = run.seeders.get("triplet", {}).get("tracking", {}).get("efficiency")
    text = [f"CKF technical efficiency {N.fmt(heff, 3)} with Hough seeds and {N.fmt(teff, 3)} with triplet seeds."]
    hh = run.hist(H.writer_efficiency(H.HOUGH, H.TRACK, "eta"))
    if hh is not None and (w := worst_bin(hh, min_total=MIN_PARTICLES_PER_BIN)):
        at = f"{N.bin_value(w)} at η ∈ {N.bin_range(w)}"
        text.append(f"Lowest η bin with Hough seeds (≥ {MIN_PARTICLES_PER_BIN} particles): {at} "
                    f"(paper: above {eff_min:.2f} everywhere).")
        report.compare_with_paper("full chain: lowest CKF efficiency bin vs η (Hough seeds)", paper.FIG_TRACKS,
                                  f"> {eff_min:.2f}", at, N.difference(w[0], eff_min, f"vs {eff_min:.2f}"))
    hp = run.hist(H.writer_efficiency(H.HOUGH, H.TRACK, "LogPt")) or run.hist(
        H.writer_efficiency(H.HOUGH, H.TRACK, "pT"))
    if hp is not None and (ok := hp.total > 0).any():
        i = int(np.argmax(ok))
        e, lo, hi = stats.efficiency(hp.passed[i], hp.total[i])
        text.append(f"Lowest p_T bin [{hp.edges[i]:.2g}, {hp.edges[i + 1]:.2g}] GeV: {float(e):.3f} "
                    f"(paper: about {low_pt:.2f} at low p_T).")
        report.compare_with_paper("full chain: CKF efficiency, lowest p_T bin (Hough seeds)", paper.FIG_TRACKS,
                                  f"≈ {low_pt:.2f}", f"{float(e):.3f} (+{float(hi):.3f}/−{float(lo):.3f}) in "
                                  f"[{hp.edges[i]:.2g}, {hp.edges[i + 1]:.2g}] GeV", N.difference(float(e), low_pt))
    report.compare_with_paper("full chain: CKF technical efficiency, Hough seeds", paper.FIG_TRACKS,
                              f"> {eff_min:.2f} everywhere", N.fmt(heff, 4),
                              N.difference(heff, eff_min, f"vs {eff_min:.2f}"))
    report.compare_with_paper("full chain: CKF technical efficiency, triplet seeds", paper.FIG_TRACKS,
                              "not quoted (shown, ≈ Hough)", N.fmt(teff, 4),
                              N.difference(heff, teff, "Hough − triplet")
                              if heff is not None and teff is not None else "")
    report.doc.p(" ".join(text) + " The ACTS performance writer selects particles with its own cuts "
                 "(`particles_selected`), not the paper's reconstructable selection; the paper's CKF was not tuned "
                 "for Hough seeds either.")
