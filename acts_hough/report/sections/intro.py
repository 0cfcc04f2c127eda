"""The report's opening: the input runs and the definitions of what it measures."""

from __future__ import annotations

from acts_hough import figure_style
from acts_hough.report import paper


def add_intro_section(report) -> None:
    d = report.doc
    inp = report.inputs
    runs = [("single muons", inp.muon), ("ttbar", inp.ttbar)]
    runs += [(f"model {lab}", r) for lab, r in inp.compare]
    runs += [("other", r) for r in inp.others]
    d.p("Inputs (output folders of `scripts/full_chain_odd.py`):")
    d.bullets([f"**{what}**: {r.describe()}" for what, r in runs if r is not None]
              or ["no usable run"])
    d.h(2, "Definitions")
    d.bullets([
        f"**Reconstructable particle** (paper): {paper.SELECTION}.",
        "**Peak–particle association**: a peak's Hough bin belongs to the particle holding "
        "more than 50% of the bin's hits (pixel + short strip + long strip); at most one can.",
        "**Technical efficiency**: fraction of reconstructable particles with ≥ 1 associated peak.",
        "**Duplicate rate**: fraction of reconstructable particles with > 1 associated peak.",
        "**Fake rate**: fraction of peaks associated with no particle (vs the peak's φ and "
        "p_T = 1/|q/p_T| of its bin).",
        "**Peaks per particle**: mean number of peaks of the reconstructable particles that have "
        "at least one.",
        "**CKF technical efficiency**: fraction of ACTS-selected particles (`particles_selected`) "
        "matched by a track holding > 50% of its hits from them (ACTS performance writer).",
        "**Uncertainties**: efficiencies and rates: 68.3% Clopper–Pearson intervals; "
        "filtering/finding ratios of efficiency and duplicate rate: Clopper–Pearson on the "
        "nested counts (particles kept among those found); other ratios: independent "
        "propagation; means: standard error; Table 3: √N / events (the paper's convention) "
        "and the spread across events.",
        f"Plot style: {figure_style.style()}; peak finding = blue circles, peak filtering = red squares "
        "(the paper's convention).",
    ])
