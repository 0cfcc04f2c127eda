"""The effect of the network's size: the filtering stage of runs with different models."""

from __future__ import annotations

from acts_hough import histograms as H
from acts_hough.report import figures as F
from acts_hough.report import numbers as N
from acts_hough.report import paper
from acts_hough.report.binned import slice_fake_hist
from acts_hough.report.labels import (
    ETA_LABEL,
    PEAK_PT_LABEL,
    PHI_LABEL,
    PT_LABEL,
    SLICE_LABEL,
    run_info,
)

#: the figures: (quantity, variable, axis label, log axis, quantity's label)
PANELS = ((H.PEAK_EFFICIENCY, "eta", ETA_LABEL, False, "Technical efficiency"),
          (H.PEAK_EFFICIENCY, "pt", PT_LABEL, True, "Technical efficiency"),
          (H.PEAK_FAKE, "phi", PHI_LABEL, False, "Fake rate"),
          (H.PEAK_FAKE, "pt", PEAK_PT_LABEL, True, "Fake rate"))


def _style(j):
    return F.PALETTE[j % len(F.PALETTE)]


def add_models_section(report) -> None:
    d = report.doc
    d.h(2, "Effect of the neural network size (nominal, medium, small)")
    comp = [(lab, r) for lab, r in report.inputs.compare if r is not None and r.peaks]
    if len(comp) < 2:
        d.note("skipped: needs ttbar runs with at least two classifier models (e.g. "
               "`acts-hough report RUN --compare nominal=RUN1 medium=RUN2 small=RUN3`, or ttbar "
               "runs made with `--model models/peak_cnn_{nominal,medium,small}.onnx`).")
        report.missing.append("model comparison: fewer than two runs with a classifier model")
        return
    _notes(d, comp)
    labels = [lab for lab, _ in comp]
    ref = labels.index("nominal") if "nominal" in labels else 0
    d.figures(_figures(report, comp, ref))
    _table_and_sides(report, comp, ref)
    d.p(f"Paper: the medium and small networks keep the efficiency (differences near |η| ≈ 2 and at "
        f"high p_T) and raise the fake rate by about {paper.CLAIMS['model_fake_increase']:.0%}.")


def _notes(d, comp) -> None:
    """What makes the compared runs differ besides their model."""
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


def _figures(report, comp, ref) -> list:
    """Efficiency and fake rate after filtering per model, as ratios to the reference model."""
    info = run_info(comp[ref][1])
    figs = []
    for quantity, var, xlabel, logx, ylabel in PANELS:
        series = []
        for j, (lab, r) in enumerate(comp):
            h = r.peak_hist(H.FILTERING, quantity, var)
            if h is None:
                continue
            series.append(F.Series.efficiency(lab, h, **_style(j)))
        if len(series) < 2:
            continue
        r0 = min(ref, len(series) - 1)
        if quantity == H.PEAK_FAKE and var == "phi":
            # fake rate per eta slice too (the paper's remarks on |eta| ~ 2), from the slice counts
            sl = [(lab, slice_fake_hist(r, H.FILTERING)) for lab, r in comp]
            if all(h is not None for _, h in sl):
                ss = [F.Series.efficiency(lab, h, **_style(j)) for j, (lab, h) in enumerate(sl)]
                png = report.plot(f"models_{H.PEAK_FAKE}_vs_slice", ss, xlabel=SLICE_LABEL, ylabel="Fake rate",
                                  ratio_label=f"ratio to {ss[r0].label}", info=info, ref=r0)
                figs.append((png, "Fake rate after filtering per η slice, per model"))
        png = report.plot(f"models_{quantity}_vs_{var}", series, xlabel=xlabel, ylabel=ylabel,
                          ratio_label=f"ratio to {series[r0].label}", logx=logx, info=info, ref=r0)
        figs.append((png, f"{ylabel} after filtering vs {var}, per model"))
    return figs


def _table_and_sides(report, comp, ref) -> None:
    """The filtering stage of each model; the side-by-side rows against the reference."""
    rows = []
    fake_rate, eff = {}, {}
    for lab, r in comp:
        fl = r.peaks.get(H.FILTERING, {})
        n = fl.get("reconstructable_particles", 0)
        npk = round(fl.get("peaks_per_event", 0) * r.events)
        fake_rate[lab] = fl.get("fake_rate")
        eff[lab] = fl.get("technical_efficiency")
        cnn_s = (r.seeders.get("hough", {}).get("engine", {}).get("stage_s_per_event") or {}).get("classifier")
        rows.append([lab, r.classifier or "none",
                     N.efficiency(round((fl.get("technical_efficiency") or 0) * n), n, 4),
                     N.efficiency(round((fl.get("fake_rate") or 0) * npk), npk, 4),
                     N.fmt(fl.get("peaks_per_event"), 1), N.fmt(cnn_s, 3)])
    report.doc.table(["model", "file", "efficiency after filtering", "fake rate after filtering",
                      "peaks per event", "CNN s/event"], rows)
    increase = paper.CLAIMS["model_fake_increase"]
    base = comp[ref][0]
    for lab, _ in comp:
        if lab == base or fake_rate.get(lab) is None or not fake_rate.get(base):
            continue
        rel = fake_rate[lab] / fake_rate[base] - 1
        report.compare_with_paper(f"models: fake rate {lab} vs {base}", paper.FIG_MODELS, f"≈ {increase:+.0%}",
                                  f"{rel:+.1%}", f"{(rel - increase) * 100:+.1f} points")
        if eff.get(lab) is not None and eff.get(base):
            change = eff[lab] - eff[base]
            report.compare_with_paper(f"models: technical efficiency {lab} vs {base}", paper.FIG_MODELS,
                                      f"unchanged (≈ {paper.CLAIMS['model_eff_change']:g})", f"{change:+.4f}",
                                      f"{change:+.4f}")
