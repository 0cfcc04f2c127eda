"""Every seeder and configuration of a run side by side (issue 25): one table, a Pareto
plot of efficiency against seeding + CKF time, and the efficiencies vs eta and pT."""

from __future__ import annotations

import math

from acts_hough import histograms as H
from acts_hough.report import figures as F
from acts_hough.report.labels import ETA_LABEL, PT_LABEL
from acts_hough.report.numbers import fmt

HEADERS = ["branch", "seeder", "seeding eff", "CKF eff", "resolved eff", "hard-scatter eff",
           "HS vertex eff", "fake ratio", "duplicate ratio", "seeds/event", "seeding s/event",
           "seeding + CKF s/event", "reconstruction s/event"]


def _selected(run) -> float:
    """The run's selected particles, all events (the efficiencies' denominator)."""
    return (run.summary.get("selected_particles_per_event") or 0) * run.events


def _err(value, n):
    if value is None or not n:
        return None
    return math.sqrt(max(value * (1.0 - value), 0.0) / n)


def _with_error(value, err, digits=4):
    return fmt(value, digits) if err is None else f"{fmt(value, digits)} +- {fmt(err, digits)}"


def branch_times(e: dict) -> tuple:
    """(seeding, seeding + parameters + CKF, + ambiguity resolution + vertexing) s/event."""
    sd, tr = e.get("seeding", {}), e.get("tracking", {})
    parts = [sd.get("time_per_event_s"), sd.get("param_estimation_time_per_event_s"), tr.get("time_per_event_s")]
    if any(p is None for p in parts):
        return sd.get("time_per_event_s"), None, None
    ckf = sum(parts)
    extra = [(e.get("resolved") or {}).get("time_per_event_s"), (e.get("vertexing") or {}).get("time_per_event_s")]
    return parts[0], ckf, ckf + sum(x for x in extra if x is not None)


def comparison_rows(run) -> list:
    """One row of HEADERS per branch of ``run`` that ran (errors: binomial)."""
    n_sel = _selected(run)
    rows = []
    for name, e in run.seeders.items():
        if "error" in e:
            rows.append([name, "not run: " + e["error"][:60]] + [""] * (len(HEADERS) - 2))
            continue
        sd, tr, rs = e.get("seeding", {}), e.get("tracking", {}), e.get("resolved") or {}
        hs, vx = e.get("hard_scatter") or {}, e.get("vertexing") or {}
        label = e.get("seeder", name) + (f" ({e['config']})" if "config" in e else "")
        t_seed, t_ckf, t_all = branch_times(e)
        rows.append([
            name, label, _with_error(sd.get("efficiency"), _err(sd.get("efficiency"), n_sel)),
            _with_error(tr.get("efficiency"), _err(tr.get("efficiency"), n_sel)),
            _with_error(rs.get("efficiency"), _err(rs.get("efficiency"), n_sel)),
            _with_error(hs.get("efficiency"), hs.get("efficiency_error")),
            _with_error(vx.get("hard_scatter_efficiency"), vx.get("hard_scatter_efficiency_error"), 3),
            fmt((rs or tr).get("fake_ratio"), 4), fmt((rs or tr).get("duplicate_ratio"), 4),
            fmt(sd.get("seeds_per_event"), 0), fmt(t_seed, 3), fmt(t_ckf, 3), fmt(t_all, 3),
        ])
    return rows


def _pareto_points(run) -> list:
    n_sel = _selected(run)
    out = []
    for name, e in run.seeders.items():
        if "error" in e:
            continue
        eff = (e.get("resolved") or e.get("tracking") or {}).get("efficiency")
        out.append((name, branch_times(e)[1], eff, _err(eff, n_sel)))
    return out


def _overlays(report, run, info) -> list:
    figs = []
    names = [n for n, e in run.seeders.items() if "error" not in e]
    for var, xlabel, logx in (("eta", ETA_LABEL, False), ("LogPt", PT_LABEL, True)):
        series = []
        for j, name in enumerate(names):
            h = run.hist(H.writer_efficiency(name, H.TRACK, var))
            if h is not None:
                series.append(F.Series.efficiency(name, h, **F.PALETTE[j % len(F.PALETTE)]))
        if len(series) < 2:
            continue
        png = report.plot(f"comparison_{run.path.name}_eff_vs_{var.lower()}", series, xlabel=xlabel,
                          ylabel="CKF efficiency", ratio_label=f"/ {series[0].label}", logx=logx, info=info,
                          hline=1.0)
        figs.append((png, f"CKF efficiency vs {var} of every branch"))
    return figs


def add_comparison_section(report) -> None:
    d = report.doc
    inp = report.inputs
    runs = [r for r in dict.fromkeys([inp.ttbar, inp.muon, *inp.others]) if r is not None and len(r.seeders) > 1]
    d.h(2, "Every seeder and configuration on the same events")
    if not runs:
        d.note("skipped: needs a run with several seeders (`--seeding hough,triplet,orthogonal,truth "
               "--triplet-config default physmon`).")
        report.missing.append("comparison: no run with several seeders")
        return
    for run in runs:
        info = f"{run.path.name}: {run.sample}, {run.events} events"
        d.h(3, info)
        d.table(HEADERS, comparison_rows(run),
                caption="From summary.json: ACTS's performance writers on particles_selected (binomial errors); "
                        "hard-scatter: the first vertex's particles (pile-up runs); HS vertex: AMVF on the resolved "
                        "tracks; times per event from timing.csv (seeding + CKF: seeding, parameter estimation, "
                        "CKF; reconstruction: also the ambiguity resolution and the vertexing).")
        png = report.pareto(f"comparison_{run.path.name}_pareto", _pareto_points(run),
                            xlabel="seeding + CKF time per event [s]", ylabel="resolved-track efficiency",
                            info=info)
        # the overlays of two branches are the tracking section's
        overlays = _overlays(report, run, info) if len(run.seeders) > 2 else []
        d.figures([(png, "efficiency against seeding + CKF time, one point per seeder and configuration"),
                   *overlays])
