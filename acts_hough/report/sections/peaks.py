"""The seeding performance of single muons and of ttbar (the paper's figures of the peak
finding and filtering): efficiency, duplicates, fakes and peaks per particle."""

from __future__ import annotations

from acts_hough import histograms as H
from acts_hough.report import figures as F
from acts_hough.report import paper
from acts_hough.report.binned import coarse, slice_fake_hist
from acts_hough.report.labels import (
    ETA_LABEL,
    PEAK_PT_LABEL,
    PHI_LABEL,
    PT_LABEL,
    SLICE_LABEL,
    filter_label,
    run_info,
    variable_symbol,
)
from acts_hough.report.sections.peak_numbers import add_peak_numbers, add_peaks_per_particle_numbers

TITLES = {
    "muon": "Seeding performance with single muons (⟨μ⟩ = 0)",
    "ttbar": f"Seeding performance in high pile-up (ttbar, ⟨μ⟩ = {paper.TTBAR_PILEUP})",
}
#: the paper's figures of each sample: the rates, the peaks per particle
PAPER_FIGURES = {"muon": (paper.FIG_MUON, paper.FIG_MUON_PPP), "ttbar": (paper.FIG_TTBAR, paper.FIG_TTBAR_PPP)}
#: the particle variables of the figures: (variable, axis label, log axis)
PARTICLE_AXES = (("eta", ETA_LABEL, False), ("pt", PT_LABEL, True))
RATIO_LABEL = "filtering / finding"


def add_peaks_section(report, which: str) -> None:
    """The section of the single-muon (``which`` = 'muon') or of the ttbar run."""
    d = report.doc
    run = report.inputs.muon if which == "muon" else report.inputs.ttbar
    title = TITLES[which]
    d.h(2, title)
    ref, ref_ppp = PAPER_FIGURES[which]
    if run is None or not run.peaks:
        what, example = (("single-muon ⟨μ⟩ = 0", "--gun-particles 10 -n 20") if which == "muon"
                         else ("ttbar", "--ttbar -n 20"))
        d.note(f"skipped: no {what} run with the Hough seeder among the inputs "
               f"(e.g. `full_chain_odd.py {example} --seeding both`).")
        report.missing.append(f"{title}: no input run")
        return
    if which == "ttbar" and run.pileup != paper.TTBAR_PILEUP:
        d.note(f"the ttbar run has ⟨μ⟩ = {run.pileup:g}, not {paper.TTBAR_PILEUP} as in the paper.")
    if not run.has_filter:
        d.note("this run has no CNN classifier (it ran with `--model none`): the filtering stage "
               "keeps every peak, so the red squares repeat the blue circles and the ratio is 1. "
               "The chain's default runs the shipped network.")
    figs = _rate_figures(report, run, which)
    if which == "ttbar":
        figs += _fake_figures(report, run, which)
    d.figures(figs)
    add_peak_numbers(report, run, which, ref)

    d.h(3, "Average peaks per truth particle" + (" (single muons)" if which == "muon" else " (ttbar)"))
    figs = _peaks_per_particle_figures(report, run, which)
    if not figs:
        d.note("skipped: this run has no `peaksperparticle_vs_*` histograms (written by the "
               "chain since the report was added; rerun the chain).")
        report.missing.append(f"{which}: peaks per particle vs eta/pT (old run)")
    d.figures(figs)
    add_peaks_per_particle_numbers(report, run, which, ref_ppp)


def _stage_pair(run, finding, filtering, series=F.Series.efficiency) -> list:
    """The finding (blue circles) and filtering (red squares) series of two histograms."""
    return [series("peak finding", finding, **F.FINDING), series(filter_label(run), filtering, **F.FILTERING)]


def _stage_hists(run, quantity, var):
    return run.peak_hist(H.FINDING, quantity, var), run.peak_hist(H.FILTERING, quantity, var)


def _rate_figures(report, run, which) -> list:
    """Efficiency and duplicate rate vs the particle's eta and pT, finding against filtering."""
    figs = []
    for quantity, ylabel in ((H.PEAK_EFFICIENCY, "Technical efficiency"), (H.PEAK_DUPLICATE, "Duplicate rate")):
        for var, xlabel, logx in PARTICLE_AXES:
            hf, hl = _stage_hists(run, quantity, var)
            if hf is None or hl is None:
                report.missing.append(f"{which}: no {quantity}_vs_{var} histograms")
                continue
            if var == "eta":
                hf, hl = coarse(hf, hl)
            png = report.plot(f"{which}_{quantity}_vs_{var}", _stage_pair(run, hf, hl), xlabel=xlabel,
                              ylabel=ylabel, ratio_label=RATIO_LABEL, logx=logx, info=run_info(run), nested=True,
                              hline=1.0 if quantity == H.PEAK_EFFICIENCY else None)
            figs.append((png, f"{ylabel} vs {variable_symbol(var)} ({which})"))
    return figs


def _fake_figures(report, run, which) -> list:
    """Fake rate vs the peak's phi and pT, and per eta slice (from the slice counts)."""
    figs = []
    info = run_info(run)
    for var, xlabel, logx in (("phi", PHI_LABEL, False), ("pt", PEAK_PT_LABEL, True)):
        hf, hl = _stage_hists(run, H.PEAK_FAKE, var)
        if hf is None or hl is None:
            continue
        png = report.plot(f"{which}_{H.PEAK_FAKE}_vs_{var}", _stage_pair(run, hf, hl), xlabel=xlabel,
                          ylabel="Fake rate", ratio_label=RATIO_LABEL, logx=logx, info=info, ylim=(0.0, 1.45))
        figs.append((png, f"Fake rate vs {'φ' if var == 'phi' else 'peak p_T'} ({which})"))
    hf, hl = slice_fake_hist(run, H.FINDING), slice_fake_hist(run, H.FILTERING)
    if hf is not None and hl is not None:
        png = report.plot(f"{which}_{H.PEAK_FAKE}_vs_slice", _stage_pair(run, hf, hl), xlabel=SLICE_LABEL,
                          ylabel="Fake rate", ratio_label=RATIO_LABEL, info=info, ylim=(0.0, 1.45))
        figs.append((png, f"Fake rate per η slice ({which}; not in the paper, from Table 3's counts)"))
    return figs


def _peaks_per_particle_figures(report, run, which) -> list:
    figs = []
    for var, xlabel, logx in PARTICLE_AXES:
        hf, hl = _stage_hists(run, H.PEAKS_PER_PARTICLE, var)
        if hf is None or hl is None or hf.sumsq is None:
            continue
        if var == "eta":
            hf, hl = coarse(hf, hl)
        png = report.plot(f"{which}_{H.PEAKS_PER_PARTICLE}_vs_{var}", _stage_pair(run, hf, hl, F.Series.mean),
                          xlabel=xlabel, ylabel="Peaks per particle", ratio_label=RATIO_LABEL, logx=logx,
                          info=run_info(run))
        figs.append((png, f"Average peaks per particle vs {variable_symbol(var)} ({which})"))
    return figs
