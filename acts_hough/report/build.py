"""Build the report: the paper's Performance section, reproduced from chain outputs."""

from __future__ import annotations

import csv
import logging
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acts_hough.hough.classifier import DEFAULT_MODEL
from acts_hough.hough.slicing import PAPER_SLICE_CENTRES
from acts_hough.report import figures as F
from acts_hough.report import paper, stats
from acts_hough.report.document import Doc
from acts_hough.report.document import fmt as _fmt
from acts_hough.report.inside import add_inside_section
from acts_hough.report.resolved import add_resolved_section
from acts_hough.report.runs import Run, RunError, timing_by_branch

log = logging.getLogger("acts_hough.report")

ETA_LABEL = r"Truth particle $\eta$"
PT_LABEL = r"Truth particle $p_T$ [GeV]"
PHI_LABEL = r"Peak $\phi$ [rad]"
PEAK_PT_LABEL = r"Peak $p_T = 1/|q/p_T|$ [GeV]"
SLICE_LABEL = r"$\eta$ slice (centre $\pm$ half-width)"


@dataclass
class Inputs:
    muon: Run | None = None  # single muons, <mu> = 0
    ttbar: Run | None = None  # ttbar, <mu> = 200 (or the highest pile-up given)
    compare: list = field(default_factory=list)  # [(label, Run)] for the model comparison
    others: list = field(default_factory=list)


def select_inputs(runs, compare=None) -> Inputs:
    """Pick the single-muon <mu>=0 run and the ttbar run (highest pile-up, most events)."""
    inp = Inputs()
    muons = [r for r in runs if r.kind == "muon" and r.pileup == 0]
    # the ttbar run: highest pile-up, then most events, then one with a CNN (the default first)
    def rank(r):
        return (r.pileup, r.events, r.has_filter, r.model_label == DEFAULT_MODEL)

    ttbars = sorted((r for r in runs if r.kind == "ttbar"), key=rank, reverse=True)
    muons.sort(key=lambda r: (r.events, r.has_filter, r.model_label == DEFAULT_MODEL), reverse=True)
    if inp.ttbar is None and ttbars:
        inp.ttbar = ttbars[0]
    if muons and inp.ttbar is not None and inp.ttbar.has_filter:
        # the single-muon run with the same classifier as the ttbar run, when there is one
        same = [r for r in muons if r.classifier and Path(r.classifier).name == Path(inp.ttbar.classifier).name]
        muons = same + [r for r in muons if r not in same]
    inp.muon = muons[0] if muons else None
    if compare:
        inp.compare = list(compare)
    else:
        # ttbar runs with distinct classifier models, labelled from their summaries
        seen = {}
        for r in ttbars:
            if r.has_filter and r.model_label not in seen:
                seen[r.model_label] = r
        if len(seen) >= 2:
            inp.compare = list(seen.items())
    used = {id(inp.muon), id(inp.ttbar)} | {id(r) for _, r in inp.compare}
    inp.others = [r for r in runs if id(r) not in used]
    return inp


# ------------------------------------------------------------------------ helpers




def _pm(v, lo, hi=None, digits=3):
    if v is None or not np.isfinite(v):
        return "n/a"
    hi = lo if hi is None else hi
    if abs(lo - hi) < 0.5 * 10 ** (-digits):
        return f"{v:.{digits}f} ± {lo:.{digits}f}"
    return f"{v:.{digits}f} +{hi:.{digits}f}/−{lo:.{digits}f}"


def _eff_str(k, n, digits=3):
    if not n:
        return "n/a"
    e, lo, hi = stats.efficiency(k, n)
    return _pm(float(e), float(lo), float(hi), digits)


def _info(run: Run) -> str:
    if run.kind == "ttbar":
        s = r"$t\bar{t}$, $\langle\mu\rangle$ = " + f"{run.pileup:g}"
    elif run.kind == "muon":
        s = r"single $\mu$, $\langle\mu\rangle$ = " + f"{run.pileup:g}"
    else:
        s = run.sample
    return f"ODD (Python), Fatras, 2 T\n{s}, {run.events} events"


def _filter_label(run: Run) -> str:
    return f"peak filtering (CNN: {run.model_label})" if run.has_filter else "peak filtering (no CNN: = finding)"


def _sum_bins(h, mask):
    return float(np.sum(h.passed[mask])), float(np.sum(h.total[mask]))


def _worst_bin(h, min_total=1):
    """(efficiency, lo, hi, bin low edge, bin high edge) of the lowest-efficiency bin."""
    ok = h.total >= min_total
    if not ok.any():
        return None
    e, lo, hi = stats.efficiency(h.passed, h.total)
    e = np.where(ok, e, np.inf)
    i = int(np.argmin(e))
    return float(e[i]), float(lo[i]), float(hi[i]), float(h.edges[i]), float(h.edges[i + 1])


class Report:
    def __init__(self, inputs: Inputs, out: Path):
        self.inp = inputs
        self.out = Path(out)
        self.figdir = self.out / "figures"
        self.doc = Doc(self.out)
        self.side = []  # side-by-side rows: quantity, paper ref, paper, ours, difference
        self.missing = []
        self.written = {"figures": [], "tables": []}

    # --------------------------------------------------------------- plumbing
    def fig(self, name):
        return self.figdir / name

    def _plot(self, name, *args, **kw):
        png = F.ratio_plot(self.fig(name), *args, **kw)
        self.written["figures"].append(png)
        return png

    def _side(self, quantity, ref, paper_value, ours, diff=""):
        self.side.append((quantity, ref, paper_value, ours, diff))

    # ---------------------------------------------------------------- build
    def build(self) -> dict:
        F.style()
        d = self.doc
        d.h(1, "Hough transform + CNN seeding: the paper's Performance section, reproduced")
        self._intro()
        self._peaks_section(self.inp.muon, "muon")
        self._peaks_section(self.inp.ttbar, "ttbar")
        add_inside_section(self, self.inp.ttbar or self.inp.muon)
        self._table3()
        self._models()
        self._tracking()
        add_resolved_section(self, self.run_with_both_seeders())
        self._timing()
        self._side_by_side()
        self._reproduce()
        if self.missing:
            d.h(2, "Missing or skipped")
            d.bullets(self.missing)
        self.out.mkdir(parents=True, exist_ok=True)
        md = self.out / "report.md"
        md.write_text(d.markdown())
        html = self.out / "report.html"
        html.write_text(d.html("Hough + CNN seeding: performance report"))
        return {"markdown": md, "html": html, "side_by_side": self.side, **self.written}

    # ---------------------------------------------------------------- intro
    def _intro(self):
        d = self.doc
        runs = [("single muons", self.inp.muon), ("ttbar", self.inp.ttbar)]
        runs += [(f"model {lab}", r) for lab, r in self.inp.compare]
        runs += [("other", r) for r in self.inp.others]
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
            f"Plot style: {F.style()}; peak finding = blue circles, peak filtering = red squares "
            "(the paper's convention).",
        ])

    # ------------------------------------------------------ peaks: muon/ttbar
    def _peaks_section(self, run: Run | None, which: str):
        d = self.doc
        title = ("Seeding performance with single muons (⟨μ⟩ = 0)" if which == "muon"
                 else "Seeding performance in high pile-up (ttbar, ⟨μ⟩ = 200)")
        d.h(2, title)
        ref = paper.FIG_MUON if which == "muon" else paper.FIG_TTBAR
        ref_ppp = paper.FIG_MUON_PPP if which == "muon" else paper.FIG_TTBAR_PPP
        if run is None or not run.peaks:
            what = "single-muon ⟨μ⟩ = 0" if which == "muon" else "ttbar"
            d.note(f"skipped: no {what} run with the Hough seeder among the inputs "
                   f"(e.g. `full_chain_odd.py {'--gun-particles 10 -n 20' if which == 'muon' else '--ttbar -n 20'}"
                   f" --seeding both`).")
            self.missing.append(f"{title}: no input run")
            return
        if which == "ttbar" and run.pileup != 200:
            d.note(f"the ttbar run has ⟨μ⟩ = {run.pileup:g}, not 200 as in the paper.")
        if not run.has_filter:
            d.note("this run has no CNN classifier (it ran with `--model none`): the filtering stage "
                   "keeps every peak, so the red squares repeat the blue circles and the ratio is 1. "
                   "The chain's default runs the shipped network.")
        info = _info(run)
        pre = which
        fl = _filter_label(run)
        figs = []
        for kind, ylabel in (("eff", "Technical efficiency"), ("duplicate", "Duplicate rate")):
            for var, xlabel, logx in (("eta", ETA_LABEL, False), ("pt", PT_LABEL, True)):
                hf = run.hist(f"hough/peaks_finding/peak{kind}_vs_{var}")
                hl = run.hist(f"hough/peaks_filtering/peak{kind}_vs_{var}")
                if hf is None or hl is None:
                    self.missing.append(f"{which}: no peak{kind}_vs_{var} histograms")
                    continue
                if var == "eta":
                    hf, hl = _coarse(hf, hl)
                s1 = F.Series.efficiency("peak finding", hf, **F.FINDING)
                s2 = F.Series.efficiency(fl, hl, **F.FILTERING)
                png = self._plot(f"{pre}_peak{kind}_vs_{var}", [s1, s2], xlabel=xlabel, ylabel=ylabel,
                                 ratio_label="filtering / finding", logx=logx, info=info, nested=True,
                                 hline=1.0 if kind == "eff" else None)
                figs.append((png, f"{ylabel} vs {'η' if var == 'eta' else 'p_T'} ({which})"))
        if which == "ttbar":
            for var, xlabel, logx in (("phi", PHI_LABEL, False), ("pt", PEAK_PT_LABEL, True)):
                hf = run.hist(f"hough/peaks_finding/peakfake_vs_{var}")
                hl = run.hist(f"hough/peaks_filtering/peakfake_vs_{var}")
                if hf is None or hl is None:
                    continue
                s1 = F.Series.efficiency("peak finding", hf, **F.FINDING)
                s2 = F.Series.efficiency(fl, hl, **F.FILTERING)
                png = self._plot(f"{pre}_peakfake_vs_{var}", [s1, s2], xlabel=xlabel, ylabel="Fake rate",
                                 ratio_label="filtering / finding", logx=logx, info=info,
                                 ylim=(0.0, 1.45))
                figs.append((png, f"Fake rate vs {'φ' if var == 'phi' else 'peak p_T'} (ttbar)"))
            hf, hl = _slice_fake_hist(run, "finding"), _slice_fake_hist(run, "filtering")
            if hf is not None and hl is not None:
                s1 = F.Series.efficiency("peak finding", hf, **F.FINDING)
                s2 = F.Series.efficiency(fl, hl, **F.FILTERING)
                png = self._plot(f"{pre}_peakfake_vs_slice", [s1, s2], xlabel=SLICE_LABEL, ylabel="Fake rate",
                                 ratio_label="filtering / finding", info=info, ylim=(0.0, 1.45))
                figs.append((png, "Fake rate per η slice (ttbar; not in the paper, from Table 3's counts)"))
        d.figures(figs)
        self._peaks_reading(run, which, ref)

        # average peaks per particle
        d.h(3, "Average peaks per truth particle" + (" (single muons)" if which == "muon" else " (ttbar)"))
        figs = []
        for var, xlabel, logx in (("eta", ETA_LABEL, False), ("pt", PT_LABEL, True)):
            hf = run.hist(f"hough/peaks_finding/peaksperparticle_vs_{var}")
            hl = run.hist(f"hough/peaks_filtering/peaksperparticle_vs_{var}")
            if hf is None or hl is None or hf.sumsq is None:
                continue
            if var == "eta":
                hf, hl = _coarse(hf, hl)
            s1 = F.Series.mean("peak finding", hf, **F.FINDING)
            s2 = F.Series.mean(fl, hl, **F.FILTERING)
            png = self._plot(f"{pre}_peaksperparticle_vs_{var}", [s1, s2], xlabel=xlabel,
                             ylabel="Peaks per particle", ratio_label="filtering / finding",
                             logx=logx, info=info)
            figs.append((png, f"Average peaks per particle vs {'η' if var == 'eta' else 'p_T'} ({which})"))
        if not figs:
            d.note("skipped: this run has no `peaksperparticle_vs_*` histograms (written by the "
                   "chain since the report was added; rerun the chain).")
            self.missing.append(f"{which}: peaks per particle vs eta/pT (old run)")
        d.figures(figs)
        self._ppp_reading(run, which, ref_ppp)

    def _peaks_reading(self, run, which, ref):
        d = self.doc
        fi, fl = run.peaks.get("finding", {}), run.peaks.get("filtering", {})
        n = fi.get("reconstructable_particles", 0)
        pe_fi = fi.get("per_event", {})
        found_fi = sum(pe_fi.get("found_particles", [])) if pe_fi else round(fi.get("technical_efficiency", 0) * n)
        found_fl = sum(fl.get("per_event", {}).get("found_particles", [])) if fl.get("per_event") else round(
            (fl.get("technical_efficiency") or 0) * n)
        dup_fi = round((fi.get("duplicate_rate") or 0) * n)
        eff_fi, eff_fl = _eff_str(found_fi, n, 4), _eff_str(found_fl, n, 4)
        n_peaks_fi = round(fi.get("peaks_per_event", 0) * run.events)
        n_fake_fi = round((fi.get("fake_rate") or 0) * n_peaks_fi)
        n_peaks_fl = round(fl.get("peaks_per_event", 0) * run.events)
        n_fake_fl = round((fl.get("fake_rate") or 0) * n_peaks_fl)
        rows = [
            ("Technical efficiency", eff_fi, eff_fl),
            ("Duplicate rate", _eff_str(dup_fi, n, 4),
             _eff_str(round((fl.get("duplicate_rate") or 0) * n), n, 4)),
            ("Fake rate", _eff_str(n_fake_fi, n_peaks_fi, 4), _eff_str(n_fake_fl, n_peaks_fl, 4)),
            ("Peaks per particle", _fmt(fi.get("peaks_per_particle"), 2), _fmt(fl.get("peaks_per_particle"), 2)),
            ("Peaks per event", _fmt(fi.get("peaks_per_event"), 1), _fmt(fl.get("peaks_per_event"), 1)),
            ("Reconstructable particles", str(n), str(fl.get("reconstructable_particles", n))),
        ]
        d.table(["", "peak finding", _filter_label(run)], rows,
                caption=f"Integrated over the sample ({run.events} events, from summary.json)")
        # worst bins
        worst = {}
        for var in ("eta", "pt"):
            for stage in ("finding", "filtering"):
                h = run.hist(f"hough/peaks_{stage}/peakeff_vs_{var}")
                if h is not None:
                    worst[(stage, var)] = _worst_bin(h)
        wf = [w for (s, _), w in worst.items() if s == "finding" and w]
        reading = []
        if which == "muon":
            reading.append(
                f"Peak finding finds {found_fi} of {n} reconstructable muons (efficiency {eff_fi}); "
                f"the paper finds an efficiency consistent with 1 everywhere.")
            if wf:
                w = min(wf)
                reading.append(f"The lowest bin is {w[0]:.3f} (+{w[2]:.3f}/−{w[1]:.3f}) in [{w[3]:g}, {w[4]:g}].")
            reading.append(
                f"{n_fake_fi} of {n_peaks_fi} peaks are fake at peak finding"
                + (" (the paper: none)." if n_fake_fi else ", as in the paper (no fake peak)."))
            reading.append("The duplicate rate reflects the overlap of neighbouring η slices (a muon "
                           "crossing two slices gives a peak in each).")
            self._side("μ ⟨μ⟩=0: peak-finding technical efficiency", ref, "consistent with 1", eff_fi,
                       _diff(found_fi / n if n else None, 1.0))
            self._side("μ ⟨μ⟩=0: peak-filtering technical efficiency", ref, "consistent with 1",
                       eff_fl + ("" if run.has_filter else " (no CNN)"), _diff(found_fl / n if n else None, 1.0))
            self._side("μ ⟨μ⟩=0: fake rate (finding)", ref, "0 (no fake peak)",
                       _eff_str(n_fake_fi, n_peaks_fi, 4),
                       f"{n_fake_fi} fake peak{'' if n_fake_fi == 1 else 's'} of {n_peaks_fi}")
        else:
            reading.append(
                f"Peak finding: efficiency {eff_fi} over {n} reconstructable particles "
                f"(paper: above 98%, losses under 2% at very low p_T and 1 < |η| < 2).")
            for (stage, var), w in worst.items():
                if w and stage == "finding":
                    where = ""
                    if var == "eta":
                        inside = 1.0 <= min(abs(w[3]), abs(w[4])) and max(abs(w[3]), abs(w[4])) <= 2.0
                        where = (" (inside the paper's 1 < |η| < 2 region)" if inside
                                 else " (outside the paper's 1 < |η| < 2 region)")
                    reading.append(f"Lowest finding bin vs {var}: {w[0]:.3f} "
                                   f"(+{w[2]:.3f}/−{w[1]:.3f}) in [{w[3]:g}, {w[4]:g}]{where}.")
            reading.append(
                f"Fake rate {_eff_str(n_fake_fi, n_peaks_fi, 3)} at finding (paper ≈ 0.95) and "
                f"{_eff_str(n_fake_fl, n_peaks_fl, 3)} after filtering (paper ≈ 0.10).")
            self._side("ttbar: peak-finding technical efficiency", ref, "> 0.98", eff_fi,
                       _diff(found_fi / n if n else None, 0.98, "vs 0.98"))
            wfe = worst.get(("finding", "eta"))
            if wfe:
                self._side("ttbar: lowest finding efficiency bin vs η", ref, "≥ 0.98 (loss < 2%)",
                           f"{wfe[0]:.3f} (+{wfe[2]:.3f}/−{wfe[1]:.3f}) at η ∈ [{wfe[3]:g}, {wfe[4]:g}]",
                           _diff(wfe[0], 0.98, "vs 0.98"))
            wfp = worst.get(("finding", "pt"))
            if wfp:
                self._side("ttbar: lowest finding efficiency bin vs p_T", ref, "≥ 0.98 (loss < 2%, low p_T)",
                           f"{wfp[0]:.3f} (+{wfp[2]:.3f}/−{wfp[1]:.3f}) at p_T ∈ [{wfp[3]:g}, {wfp[4]:g}] GeV",
                           _diff(wfp[0], 0.98, "vs 0.98"))
            self._side("ttbar: peak-filtering technical efficiency", ref, "nearly preserved (≈ finding)",
                       eff_fl + ("" if run.has_filter else " (no CNN)"),
                       _diff(found_fl / n if n else None, found_fi / n if n else None, "vs finding"))
            self._side("ttbar: fake rate at peak finding", ref, "≈ 0.95", _eff_str(n_fake_fi, n_peaks_fi, 4),
                       _diff(n_fake_fi / n_peaks_fi if n_peaks_fi else None, 0.95))
            self._side("ttbar: fake rate after filtering", ref, "≈ 0.10",
                       _eff_str(n_fake_fl, n_peaks_fl, 4) + ("" if run.has_filter else " (no CNN)"),
                       _diff(n_fake_fl / n_peaks_fl if n_peaks_fl else None, 0.10)
                       if run.has_filter else NO_CNN)
            h = run.hist("hough/peaks_filtering/peakfake_vs_pt")
            if h is not None:
                k, m = _sum_bins(h, h.edges[:-1] >= 10.0)
                self._side("ttbar: fake rate after filtering, peak p_T > 10 GeV", ref, "compatible with 0",
                           _eff_str(k, m, 4) + ("" if run.has_filter else " (no CNN)"),
                           _diff(k / m if m else None, 0.0) if run.has_filter else NO_CNN)
            self._side("ttbar: duplicate rate at peak finding", ref, "not quoted (enhanced at slice overlaps)",
                       _eff_str(dup_fi, n, 4), "")
        d.p(" ".join(reading))

    def _ppp_reading(self, run, which, ref):
        fi, fl = run.peaks.get("finding", {}), run.peaks.get("filtering", {})
        ppp_fi, ppp_fl = fi.get("peaks_per_particle"), fl.get("peaks_per_particle")
        text = (f"On average {_fmt(ppp_fi, 2)} peaks per found particle at peak finding and "
                f"{_fmt(ppp_fl, 2)} after filtering")
        h = run.hist("hough/peaks_finding/peaksperparticle_vs_eta")
        high = None
        if h is not None:
            mask = np.abs(h.centres) > 2.5
            s, c = float(h.passed[mask].sum()), float(h.total[mask].sum())
            high = s / c if c else None
            text += f"; {_fmt(high, 2)} for |η| > 2.5"
        if which == "muon":
            text += " (paper: about 2, rising to 4 at high |η|)."
            self._side("μ ⟨μ⟩=0: peaks per particle (finding)", ref, "≈ 2", _fmt(ppp_fi, 2),
                       _diff(ppp_fi, 2.0))
            self._side("μ ⟨μ⟩=0: peaks per particle at |η| > 2.5 (finding)", ref, "≈ 4", _fmt(high, 2),
                       _diff(high, 4.0))
        else:
            text += " (paper: about 3)."
            self._side("ttbar: peaks per particle (finding)", ref, "≈ 3", _fmt(ppp_fi, 2), _diff(ppp_fi, 3.0))
            self._side("ttbar: peaks per particle (filtering)", ref, "≈ 3",
                       _fmt(ppp_fl, 2) + ("" if run.has_filter else " (no CNN)"),
                       _diff(ppp_fl, 3.0) if run.has_filter else NO_CNN)
        self.doc.p(text)

    # ---------------------------------------------------------------- table 3
    def table3_rows(self, run: Run):
        """[(slice, (mean, err) x 4, (mean, spread err) x 4)] + total row, from summary.json."""
        n_ev = run.events
        cols = []
        for stage in ("finding", "filtering"):
            s = run.peaks.get(stage, {})
            for key, pe_key in (("peaks_per_event_by_slice", "peaks_by_slice"),
                                ("true_peaks_per_event_by_slice", "true_peaks_by_slice")):
                per_ev = np.asarray(s.get(key) or [np.nan] * 13, float)
                counts = per_ev * n_ev
                mean, err = stats.poisson_per_event(np.append(counts, counts.sum()), n_ev)
                pe = (s.get("per_event") or {}).get(pe_key)
                if pe:
                    arr = np.asarray(pe, float)
                    arr = np.hstack([arr, arr.sum(axis=1, keepdims=True)])
                    _, spread = stats.per_event_mean(arr)
                else:
                    spread = np.full(14, np.nan)
                cols.append((mean, err, spread))
        rows = []
        for i in range(14):
            rows.append(("Total" if i == 13 else i, [(c[0][i], c[1][i], c[2][i]) for c in cols]))
        return rows

    def _table3(self):
        d = self.doc
        d.h(2, "Average number of peaks per event in each η slice (Table 3)")
        run = self.inp.ttbar
        if run is None or not run.peaks:
            d.note("skipped: no ttbar run with the Hough seeder.")
            self.missing.append("Table 3: no ttbar run")
            return
        rows = self.table3_rows(run)
        heads = ["# slice", "finding: total peaks", "finding: true peaks", "filtering: total peaks",
                 "filtering: true peaks"]
        md_rows = []
        for sl, vals in rows:
            md_rows.append([f"**{sl}**"] + [f"{m:.1f} ± {e:.1f}" for m, e, _ in vals])
        d.table(heads, md_rows, caption=(
            f"Ours: average peaks per event over {run.events} {run.sample} events; ± √N / events "
            "(the paper's convention). " + ("" if run.has_filter else "No CNN in this run: filtering = finding.")))
        # paper vs ours
        cmp_rows = []
        for sl, vals in rows:
            pv = paper.TABLE3_TOTAL if sl == "Total" else paper.TABLE3[sl]
            cells = [f"**{sl}**"]
            for (m, _e, _s), (p, _pe) in zip(vals, pv, strict=True):
                cells.append(f"{p:.1f} / {m:.1f} ({m / p:.2f}×)" if p else "n/a")
            cmp_rows.append(cells)
        d.table(heads, cmp_rows, caption="Paper / ours (ours ÷ paper) per slice; the paper: 50 events, "
                "Geant4 simulation, real ODD")
        # CSV
        csv_path = self.out / "tables" / "peaks_per_slice.csv"
        csv_path.parent.mkdir(parents=True, exist_ok=True)
        names = ("finding_total", "finding_true", "filtering_total", "filtering_true")
        with csv_path.open("w", newline="") as f:
            w = csv.writer(f)
            header = ["slice", "eta_centre"]
            for nme in names:
                header += [nme, f"{nme}_err_poisson", f"{nme}_err_events", f"paper_{nme}", f"paper_{nme}_err"]
            w.writerow(header)
            for sl, vals in rows:
                pv = paper.TABLE3_TOTAL if sl == "Total" else paper.TABLE3[sl]
                line = [sl, "" if sl == "Total" else round(PAPER_SLICE_CENTRES[sl], 3)]
                for (m, e, s), (p, pe) in zip(vals, pv, strict=True):
                    line += [f"{m:.4f}", f"{e:.4f}", "" if not np.isfinite(s) else f"{s:.4f}", p, pe]
                w.writerow(line)
        md_path = self.out / "tables" / "peaks_per_slice.md"
        sub = Doc(self.out)
        sub.table(heads, md_rows, caption=f"Average peaks per event, {run.events} events")
        md_path.write_text(sub.markdown())
        self.written["tables"] += [csv_path, md_path]
        tot = rows[13][1]
        spread = tot[0][2]
        text = "Tables as [CSV](tables/peaks_per_slice.csv)"
        if np.isfinite(spread):
            text += (f" (with the spread across events as a second uncertainty: e.g. total peaks at "
                     f"finding ± {spread:.1f} from the event-to-event spread against ± {tot[0][1]:.1f} "
                     "from √N, the difference being the event-to-event variation of the pile-up)")
        d.p(text + " and [Markdown](tables/peaks_per_slice.md).")
        # reading
        fin = np.array([v[0][0] for _, v in rows[:13]])
        busiest = np.argsort(fin)[::-1][:2]
        d.p(f"The busiest slices are {busiest[0]} and {busiest[1]} ({fin[busiest[0]]:.0f} and "
            f"{fin[busiest[1]]:.0f} peaks per event; the paper: 2 and 10 with 17.5k and 18.1k, at "
            f"|η| ≈ 1.85 where the strip barrel meets the end caps). True peaks are "
            f"{tot[1][0] / tot[0][0]:.1%} of the peaks at finding (paper: {3786.2 / 73676.1:.1%}).")
        for j, (name, pv) in enumerate(zip(("total peaks at finding", "true peaks at finding",
                                            "total peaks after filtering", "true peaks after filtering"),
                                           paper.TABLE3_TOTAL, strict=True)):
            m, e, _ = tot[j]
            extra = "" if run.has_filter or j < 2 else " (no CNN)"
            self._side(f"ttbar: {name} per event", paper.TAB_PEAKS, f"{pv[0]:.1f} ± {pv[1]:.1f}",
                       f"{m:.1f} ± {e:.1f}{extra}",
                       f"{m - pv[0]:+.1f} ({m / pv[0]:.2f}×)" if not extra else NO_CNN)
        self._side("ttbar: two busiest slices (finding)", paper.TAB_PEAKS, "2 and 10 (17506.7, 18133.5)",
                   f"{busiest[0]} and {busiest[1]} ({fin[busiest[0]]:.1f}, {fin[busiest[1]]:.1f})",
                   "same slices" if set(busiest.tolist()) == {2, 10} else "different slices")

    # ----------------------------------------------------------------- models
    def _models(self):
        d = self.doc
        d.h(2, "Effect of the neural network size (nominal, medium, small)")
        comp = [(lab, r) for lab, r in self.inp.compare if r is not None and r.peaks]
        if len(comp) < 2:
            d.note("skipped: needs ttbar runs with at least two classifier models (e.g. "
                   "`acts-hough report RUN --compare nominal=RUN1 medium=RUN2 small=RUN3`, or ttbar "
                   "runs made with `--model models/peak_cnn_{nominal,medium,small}.onnx`).")
            self.missing.append("model comparison: fewer than two runs with a classifier model")
            return
        noclf = [lab for lab, r in comp if not r.has_filter]
        if noclf:
            d.note(f"runs without a classifier in the comparison: {', '.join(noclf)} (filtering = finding).")
        counts = {lab: r.events for lab, r in comp}
        if len(set(counts.values())) > 1:
            d.note("the compared runs have different numbers of events ("
                   + ", ".join(f"{lab}: {n}" for lab, n in counts.items())
                   + "); with the same seed the smaller samples are the first events of the larger one.")
        samples = {r.sample for _, r in comp}
        if len(samples) > 1:
            d.note("the compared runs are of different samples: " + "; ".join(sorted(samples)) + ".")
        labels = [lab for lab, _ in comp]
        ref = labels.index("nominal") if "nominal" in labels else 0
        info = _info(comp[ref][1])
        figs = []
        panels = (("peakeff", "eta", ETA_LABEL, False, "Technical efficiency"),
                  ("peakeff", "pt", PT_LABEL, True, "Technical efficiency"),
                  ("peakfake", "phi", PHI_LABEL, False, "Fake rate"),
                  ("peakfake", "pt", PEAK_PT_LABEL, True, "Fake rate"))
        for kind, var, xlabel, logx, ylabel in panels:
            series = []
            for j, (lab, r) in enumerate(comp):
                h = r.hist(f"hough/peaks_filtering/{kind}_vs_{var}")
                if h is None:
                    continue
                series.append(F.Series.efficiency(lab, h, **F.PALETTE[j % len(F.PALETTE)]))
            if len(series) < 2:
                continue
            r0 = min(ref, len(series) - 1)
            if kind == "peakfake" and var == "phi":
                # fake rate per eta slice too (the paper's remarks on |eta| ~ 2), from the slice counts
                sl = [(lab, _slice_fake_hist(r, "filtering")) for lab, r in comp]
                if all(h is not None for _, h in sl):
                    ss = [F.Series.efficiency(lab, h, **F.PALETTE[j % len(F.PALETTE)])
                          for j, (lab, h) in enumerate(sl)]
                    png = self._plot("models_peakfake_vs_slice", ss, xlabel=SLICE_LABEL, ylabel="Fake rate",
                                     ratio_label=f"ratio to {ss[r0].label}", info=info, ref=r0)
                    figs.append((png, "Fake rate after filtering per η slice, per model"))
            png = self._plot(f"models_{kind}_vs_{var}", series, xlabel=xlabel, ylabel=ylabel,
                             ratio_label=f"ratio to {series[r0].label}", logx=logx, info=info, ref=r0)
            figs.append((png, f"{ylabel} after filtering vs {var}, per model"))
        d.figures(figs)
        rows = []
        fr, ef = {}, {}
        for lab, r in comp:
            fl = r.peaks.get("filtering", {})
            n = fl.get("reconstructable_particles", 0)
            npk = round(fl.get("peaks_per_event", 0) * r.events)
            fr[lab] = fl.get("fake_rate")
            ef[lab] = fl.get("technical_efficiency")
            rows.append([lab, r.classifier or "none", _eff_str(round((fl.get("technical_efficiency") or 0) * n), n, 4),
                         _eff_str(round((fl.get("fake_rate") or 0) * npk), npk, 4), _fmt(fl.get("peaks_per_event"), 1),
                         _fmt((r.seeders.get("hough", {}).get("engine", {}).get("stage_s_per_event") or {})
                              .get("classifier"), 3)])
        d.table(["model", "file", "efficiency after filtering", "fake rate after filtering",
                 "peaks per event", "CNN s/event"], rows)
        base = labels[ref]
        for lab in labels:
            if lab == base or fr.get(lab) is None or not fr.get(base):
                continue
            rel = fr[lab] / fr[base] - 1
            self._side(f"models: fake rate {lab} vs {base}", paper.FIG_MODELS, "≈ +20%", f"{rel:+.1%}",
                       f"{(rel - 0.20) * 100:+.1f} points")
            if ef.get(lab) is not None and ef.get(base):
                self._side(f"models: technical efficiency {lab} vs {base}", paper.FIG_MODELS,
                           "unchanged (≈ 0)", f"{ef[lab] - ef[base]:+.4f}", f"{ef[lab] - ef[base]:+.4f}")
        d.p("Paper: the medium and small networks keep the efficiency (differences near |η| ≈ 2 and at "
            "high p_T) and raise the fake rate by about 20%.")

    # --------------------------------------------------------------- tracking
    def run_with_both_seeders(self) -> Run | None:
        """The ttbar run when it ran both seeders, else the first run that did."""
        if self.inp.ttbar is not None and len(self.inp.ttbar.seeders) == 2:
            return self.inp.ttbar
        cands = [r for r in [self.inp.ttbar, self.inp.muon, *self.inp.others] if r and len(r.seeders) == 2]
        return cands[0] if cands else None

    def branch_efficiency_figures(self, run, hist, fig, ylabel, info, extra=()) -> list:
        """Hough against triplet efficiency vs eta and pT from ``BRANCH/HIST_vs_VAR``
        (and the Hough curves of ``extra`` runs); [(png, caption)]."""
        figs = []
        for var, xlabel, logx in (("eta", ETA_LABEL, False), ("LogPt", PT_LABEL, True)):
            name = f"{hist}_vs_{var}"
            hh, ht = run.hist(f"hough/{name}"), run.hist(f"triplet/{name}")
            if (hh is None or ht is None) and var == "LogPt":
                name = f"{hist}_vs_pT"
                hh, ht = run.hist(f"hough/{name}"), run.hist(f"triplet/{name}")
                logx = False
            if hh is None or ht is None:
                continue
            series = [F.Series.efficiency("triplet seeds (ACTS GridTriplet)", ht, **F.FINDING),
                      F.Series.efficiency(_hough_label(run), hh, **F.FILTERING)]
            for j, r in enumerate(extra):
                he = r.hist(f"hough/{name}")
                if he is not None and len(he.total) == len(hh.total):
                    series.append(F.Series.efficiency(_hough_label(r), he, **F.PALETTE[2 + j]))
            png = self._plot(f"{fig}_vs_{var.lower()}", series, xlabel=xlabel, ylabel=ylabel,
                             ratio_label="Hough / triplet", logx=logx, info=info, hline=1.0)
            figs.append((png, f"{ylabel} vs {'η' if var == 'eta' else 'p_T'}"))
        return figs

    def _tracking(self):
        d = self.doc
        d.h(2, "Track reconstruction performance (CKF on Hough seeds and on triplet seeds)")
        run = self.run_with_both_seeders()
        if run is not None and run is not self.inp.ttbar:
            d.note(f"no ttbar run with both seeders; using {run.path.name} ({run.sample}).")
        if run is None:
            d.note("skipped: needs a run with `--seeding both`.")
            self.missing.append("full chain: no run with both seeders")
            return
        info = _info(run)
        # other runs of the same sample and events with a different classifier (e.g. none):
        # their Hough curve is drawn too
        extra = [r for r in self.inp.others + [c for _, c in self.inp.compare]
                 if r is not run and r.kind == run.kind and r.sample == run.sample and r.events == run.events
                 and "hough" in r.seeders and r.classifier != run.classifier]
        extra = list({(r.classifier or ""): r for r in extra}.values())[:2]
        d.figures(self.branch_efficiency_figures(run, "track/trackeff", "tracking_trackeff",
                                                 "CKF technical efficiency", info, extra))
        rows = []
        for name, r in [("hough", run), ("triplet", run)] + [("hough", r) for r in extra]:
            e = r.seeders.get(name, {})
            sd, tr = e.get("seeding", {}), e.get("tracking", {})
            rows.append([_hough_label(r) if name == "hough" else "triplet (GridTriplet)",
                         _fmt(sd.get("seeds_per_event"), 0), _fmt(sd.get("efficiency"), 4),
                         _fmt(tr.get("efficiency"), 4), _fmt(tr.get("fake_ratio"), 4),
                         _fmt(tr.get("duplicate_ratio"), 3), _fmt(tr.get("tracks_per_event"), 0),
                         _fmt(sd.get("time_per_event_s"), 3), _fmt(tr.get("time_per_event_s"), 3)])
        d.table(["seeder", "seeds/event", "seed efficiency", "CKF efficiency", "fake ratio", "duplicate ratio",
                 "tracks/event", "seeding s/event", "CKF s/event"], rows,
                caption="From summary.json (ACTS performance writers; particles_selected)")
        hh = run.hist("hough/track/trackeff_vs_eta")
        heff = run.seeders.get("hough", {}).get("tracking", {}).get("efficiency")
        teff = run.seeders.get("triplet", {}).get("tracking", {}).get("efficiency")
        text = [f"CKF technical efficiency {_fmt(heff, 3)} with Hough seeds and {_fmt(teff, 3)} with triplet seeds."]
        if hh is not None:
            w = _worst_bin(hh, min_total=5)
            if w:
                text.append(f"Lowest η bin with Hough seeds (≥ 5 particles): {w[0]:.3f} "
                            f"(+{w[2]:.3f}/−{w[1]:.3f}) at η ∈ [{w[3]:g}, {w[4]:g}] (paper: above 0.90 everywhere).")
                self._side("full chain: lowest CKF efficiency bin vs η (Hough seeds)", paper.FIG_TRACKS, "> 0.90",
                           f"{w[0]:.3f} (+{w[2]:.3f}/−{w[1]:.3f}) at η ∈ [{w[3]:g}, {w[4]:g}]",
                           _diff(w[0], 0.90, "vs 0.90"))
        hp = run.hist("hough/track/trackeff_vs_LogPt") or run.hist("hough/track/trackeff_vs_pT")
        if hp is not None:
            ok = hp.total > 0
            if ok.any():
                i = int(np.argmax(ok))
                e, lo, hi = stats.efficiency(hp.passed[i], hp.total[i])
                text.append(f"Lowest p_T bin [{hp.edges[i]:.2g}, {hp.edges[i + 1]:.2g}] GeV: {float(e):.3f} "
                            f"(paper: about 0.96 at low p_T).")
                self._side("full chain: CKF efficiency, lowest p_T bin (Hough seeds)", paper.FIG_TRACKS, "≈ 0.96",
                           f"{float(e):.3f} (+{float(hi):.3f}/−{float(lo):.3f}) in [{hp.edges[i]:.2g}, "
                           f"{hp.edges[i + 1]:.2g}] GeV", _diff(float(e), 0.96))
        self._side("full chain: CKF technical efficiency, Hough seeds", paper.FIG_TRACKS, "> 0.90 everywhere",
                   _fmt(heff, 4), _diff(heff, 0.90, "vs 0.90"))
        self._side("full chain: CKF technical efficiency, triplet seeds", paper.FIG_TRACKS,
                   "not quoted (shown, ≈ Hough)", _fmt(teff, 4),
                   _diff(heff, teff, "Hough − triplet") if heff is not None and teff is not None else "")
        d.p(" ".join(text) + " The ACTS performance writer selects particles with its own cuts "
            "(`particles_selected`), not the paper's reconstructable selection; the paper's CKF was not tuned "
            "for Hough seeds either.")

    # ----------------------------------------------------------------- timing
    def _timing(self):
        d = self.doc
        d.h(2, "Timing")
        run = self.inp.ttbar or self.inp.muon
        if run is None:
            d.note("skipped: no run.")
            return
        info = f"{run.path.name}: {run.sample}, {run.events} events, {run.summary.get('threads')} thread(s)"
        eng = (run.seeders.get("hough") or {}).get("engine") or {}
        stages = dict(eng.get("stage_s_per_event") or {})
        figs = []
        if stages:
            total = stages.pop("engine", None)
            labels = [f"engine: {k}" for k in stages]
            vals = list(stages.values())
            for key, lab in (("conversion_s_per_event", "ACTS → numpy conversion"),
                             ("container_write_s_per_event", "seed container write"),
                             ("truth_association_s_per_event", "truth association (evaluation only)")):
                if eng.get(key) is not None:
                    labels.append(lab)
                    vals.append(eng[key])
            png = F.bar_chart(self.fig("timing_hough_stages"), labels, {"Hough seeder": vals},
                              xlabel="Time per event [s]", info=info)
            self.written["figures"].append(png)
            figs.append((png, "Hough seeder: time per event per stage"))
            rows = [[lab, f"{v:.4f}"] for lab, v in zip(labels, vals, strict=True)]
            if total is not None:
                rows.append(["engine total", f"{total:.4f}"])
            d.table(["Hough stage", "s / event"], rows, caption="Stages of the Hough seeder (summary.json engine)")
        rows = run.timing()
        if rows:
            br = timing_by_branch(rows)
            names_h = _step_names(br["hough"])
            names_t = _step_names(br["triplet"])
            steps = list(dict.fromkeys([*names_h, *names_t]))
            groups = {}
            if names_h:
                groups["Hough chain"] = [names_h.get(s) for s in steps]
            if names_t:
                groups["triplet chain"] = [names_t.get(s) for s in steps]
            if groups:
                png = F.bar_chart(self.fig("timing_chains"), steps, groups, xlabel="Time per event [s]",
                                  info=info)
                self.written["figures"].append(png)
                figs.append((png, "Per-algorithm time per event of both chains (Sequencer timing.csv)"))
            trows = [[ident, "common", f"{t:.4f}"] for ident, t in br["common"]]
            trows += [[ident, "hough", f"{t:.4f}"] for ident, t in br["hough"]]
            trows += [[ident, "triplet", f"{t:.4f}"] for ident, t in br["triplet"]]
            d.figures(figs)
            figs = []
            common = sum(t for _, t in br["common"])
            th, tt = sum(t for _, t in br["hough"]), sum(t for _, t in br["triplet"])
            d.table(["algorithm", "branch", "s / event"], trows,
                    caption="timing.csv, split by branch (the space-point maker before each seeder belongs to it)")
            def reco(branch):
                keep = ("SpacePointMaker", "SeedingAlgorithm", "TrackParamsEstimation", "TrackFinding")
                return sum(t for ident, t in br[branch] if any(k in ident for k in keep))

            rh, rt = reco("hough"), reco("triplet")
            text = (f"Shared generation–simulation–digitization: {common:.2f} s/event; Hough branch "
                    f"{th:.2f} s/event; triplet branch {tt:.2f} s/event (everything of the branch, "
                    "performance writers and truth evaluation included). Reconstruction only (space "
                    f"points, seeding, parameter estimation, CKF): Hough {rh:.2f} s/event, triplet "
                    f"{rt:.2f} s/event")
            if rh > 0 and rt > 0:
                text += f" ({rt / rh:.1f}× faster with Hough seeds)" if rt > rh else f" ({rh / rt:.1f}× slower with Hough seeds)"
            d.p(text + ". The paper gives no CPU times (its CNN ran outside the tracking job).")
        d.figures(figs)

    # -------------------------------------------------------------- reproduce
    def _reproduce(self):
        d = self.doc
        runs = [r for r in [self.inp.muon, self.inp.ttbar] if r is not None]
        runs += [r for _, r in self.inp.compare if r not in runs]
        if not runs:
            return
        d.h(2, "Reproduce")
        cmds = []
        for r in runs:
            cmds.append(f"`{reproduce_command(r)}`")
        paths = " ".join(_shown_path(r.path) for r in [self.inp.muon, self.inp.ttbar] if r is not None)
        comp = " ".join(f"{lab}={_shown_path(r.path)}" for lab, r in self.inp.compare)
        cmds.append(f"`acts-hough report {paths} -o {_shown_path(self.out)}" + (f" --compare {comp}" if comp else "") + "`")
        d.bullets(cmds)
        commit = _git_commit()
        if commit:
            d.p(f"Report built at acts-hough commit `{commit}`.")

    # ---------------------------------------------------------- side by side
    def _side_by_side(self):
        d = self.doc
        d.h(2, "The paper and ours, side by side")
        if not self.side:
            d.note("nothing to compare: no input runs.")
            return
        d.table(["quantity", "paper (figure)", "paper", "ours", "difference (ours − paper)"],
                [[q, r, p, o, df] for q, r, p, o, df in self.side])
        d.p("Differences of principle: our detector is the ODD rebuilt in Python with Fatras and Gaussian "
            "smearing (the paper: DD4hep ODD, Geant4); our samples are smaller (see the inputs), and the "
            "filtering stage reflects whichever CNN the run used.")
        p = self.out / "tables" / "side_by_side.csv"
        p.parent.mkdir(parents=True, exist_ok=True)
        with p.open("w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["quantity", "paper_reference", "paper", "ours", "difference"])
            w.writerows(self.side)
        self.written["tables"].append(p)


def _coarse(*hists, min_mean=10.0):
    """Merge neighbouring bins (by 2, 3, ...) while the mean denominator per filled bin is
    below ``min_mean`` (small samples: 200 muons in 30 eta bins); the same factor for all."""
    h0 = hists[0]
    n = len(h0.total)
    chosen = 1
    for factor in (f for f in (1, 2, 3) if n % f == 0):
        chosen = factor
        tot = h0.total.reshape(-1, factor).sum(axis=1)
        filled = tot[tot > 0]
        if not len(filled) or filled.mean() >= min_mean:
            break
    return tuple(h.rebin(chosen) for h in hists) if chosen > 1 else hists


NO_CNN = "— (no CNN in this run)"


def _hough_label(run) -> str:
    return "Hough seeds" + (f" + CNN ({run.model_label})" if run.has_filter else " (no CNN)")


def reproduce_command(run) -> str:
    """The full_chain_odd.py command line that makes a run like ``run`` (from its summary)."""
    import re

    s = run.summary
    args = ["python scripts/full_chain_odd.py"]
    if run.kind == "ttbar":
        args.append("--ttbar")
        if run.pileup != 200:
            args.append(f"--ttbar-pu {run.pileup:g}")
    else:
        m = re.search(r"\((\d+) per event", run.sample)
        if m:
            args.append(f"--gun-particles {m.group(1)}")
        if run.pileup:
            args.append(f"--gun-pu {run.pileup:g}")
    args.append(f"-n {run.events}")
    seeders = list(run.seeders)
    args.append("--seeding " + ("both" if len(seeders) == 2 else (seeders[0] if seeders else "both")))
    if s.get("threads") is not None:
        args.append(f"-j {s['threads']}")
    if s.get("seed") is not None and s.get("seed") != 42:
        args.append(f"--seed {s['seed']}")
    if run.classifier:
        args.append(f"--model {run.classifier}")
    args.append(f"-o {_shown_path(run.path)}")
    return " ".join(args)


def _shown_path(path) -> str:
    """The path relative to the working directory when below it, else out/NAME (no machine paths)."""
    import os

    rel = os.path.relpath(Path(path).resolve(), Path.cwd().resolve())
    return Path(rel).as_posix() if not rel.startswith("..") else f"out/{Path(path).name}"


def _git_commit() -> str | None:
    import subprocess

    try:
        res = subprocess.run(["git", "describe", "--always", "--dirty"], capture_output=True, text=True,
                             cwd=Path(__file__).resolve().parent, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return res.stdout.strip() or None if res.returncode == 0 else None


def _slice_fake_hist(run, stage):
    """Fake peaks / peaks per eta slice (13 slices of width 0.4615 over [-3, 3]) from summary.json."""
    from acts_hough.report.runs import Hist

    st = run.peaks.get(stage) or {}
    tot, true = st.get("peaks_per_event_by_slice"), st.get("true_peaks_per_event_by_slice")
    if not tot or not true or len(tot) != len(true):
        return None
    tot = np.rint(np.asarray(tot, float) * run.events)
    true = np.rint(np.asarray(true, float) * run.events)
    edges = np.linspace(-3.0, 3.0, len(tot) + 1)
    return Hist(edges, tot - true, tot)


def _diff(ours, ref, note=""):
    if ours is None or ref is None or not np.isfinite(ours) or not np.isfinite(ref):
        return "n/a"
    s = f"{ours - ref:+.3f}"
    return f"{s} ({note})" if note else s


def _step_names(rows):
    """{step name: seconds} with seeders merged into 'seeding' and repeated steps told apart."""
    out = {}
    seen = {}
    after_ckf = False
    for ident, t in rows:
        name = ident.split(":", 1)[-1]
        if name in ("HoughSeedingAlgorithm", "GridTripletSeedingAlgorithm") or name.endswith("SeedingAlgorithm"):
            name = "seeding (Hough / GridTriplet)"
        elif name == "TrackFindingAlgorithm":
            name = "CKF (TrackFindingAlgorithm)"
            after_ckf = True
        elif name in ("TrackTruthMatcher", "PythonPatternRecognitionPerformanceWriter"):
            name = f"{name} ({'tracks' if after_ckf else 'seeds'})"
        elif name == "HoughEventCollector":
            name = "HoughEventCollector (truth, peak metrics)"
        seen[name] = seen.get(name, 0) + 1
        if seen[name] > 1:
            name = f"{name} #{seen[name]}"
        out[name] = t
    return out


def build_report(run_dirs, out, compare=None, ttbar=None, muons=None) -> dict:
    """Load the runs, pick the inputs and write the report; returns what was written.

    ``ttbar`` / ``muons``: folders that override the automatic choice of the main runs.
    """
    loaded = {}

    def load(p, label=None):
        key = (Path(p).resolve(), label)
        if key not in loaded:
            loaded[key] = Run.load(p, label=label)
        return loaded[key]

    runs = [load(p) for p in run_dirs]
    forced = {}
    for what, p in (("ttbar", ttbar), ("muon", muons)):
        if p is not None:
            r = load(p)
            if r.kind != what:
                raise RunError(f"{p}: expected a {what} run, got {r.sample!r}")
            forced[what] = r
            if r not in runs:
                runs.append(r)
    comp = [(lab, load(p, label=lab)) for lab, p in (compare or [])]
    inputs = select_inputs(runs, comp)
    if "ttbar" in forced:
        inputs.ttbar = forced["ttbar"]
    if "muon" in forced:
        inputs.muon = forced["muon"]
    used = {id(inputs.muon), id(inputs.ttbar)} | {id(r) for _, r in inputs.compare}
    inputs.others = [r for r in runs if id(r) not in used]
    return Report(inputs, Path(out)).build()
