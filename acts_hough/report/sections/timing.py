"""The timing: the Hough seeder's stages and every algorithm of both chains."""

from __future__ import annotations

from acts_hough.timing import timing_by_branch

#: the reconstruction proper among a branch's algorithms (not its writers or truth evaluation)
RECONSTRUCTION = ("SpacePointMaker", "SeedingAlgorithm", "TrackParamsEstimation", "TrackFinding")
#: timings of the Hough seeder outside its engine: summary key, label
HOUGH_EXTRAS = (("conversion_s_per_event", "ACTS → numpy conversion"),
                ("container_write_s_per_event", "seed container write"),
                ("truth_association_s_per_event", "truth association (evaluation only)"))


def add_timing_section(report) -> None:
    d = report.doc
    d.h(2, "Timing")
    run = report.inputs.main
    if run is None:
        d.note("skipped: no run.")
        return
    info = f"{run.path.name}: {run.sample}, {run.events} events, {run.summary.get('threads')} thread(s)"
    figs = _hough_stages(report, run, info)
    rows = run.timing()
    if rows:
        figs = _chains(report, rows, info, figs)
    d.figures(figs)


def _hough_stages(report, run, info) -> list:
    """The bar chart and table of the Hough seeder's stages (summary.json); [(png, caption)]."""
    eng = (run.seeders.get("hough") or {}).get("engine") or {}
    stages = dict(eng.get("stage_s_per_event") or {})
    if not stages:
        return []
    total = stages.pop("engine", None)
    labels = [f"engine: {k}" for k in stages]
    vals = list(stages.values())
    for key, lab in HOUGH_EXTRAS:
        if eng.get(key) is not None:
            labels.append(lab)
            vals.append(eng[key])
    png = report.bar_chart("timing_hough_stages", labels, {"Hough seeder": vals},
                           xlabel="Time per event [s]", info=info)
    rows = [[lab, f"{v:.4f}"] for lab, v in zip(labels, vals, strict=True)]
    if total is not None:
        rows.append(["engine total", f"{total:.4f}"])
    report.doc.table(["Hough stage", "s / event"], rows, caption="Stages of the Hough seeder (summary.json engine)")
    return [(png, "Hough seeder: time per event per stage")]


def _chains(report, rows, info, figs) -> list:
    """Both chains from timing.csv: the figures so far with the chains' chart, then the
    table and the sums per branch; returns the figures still to show (none)."""
    d = report.doc
    br = timing_by_branch(rows)
    names_h = step_names(br["hough"])
    names_t = step_names(br["triplet"])
    steps = list(dict.fromkeys([*names_h, *names_t]))
    groups = {}
    if names_h:
        groups["Hough chain"] = [names_h.get(s) for s in steps]
    if names_t:
        groups["triplet chain"] = [names_t.get(s) for s in steps]
    if groups:
        png = report.bar_chart("timing_chains", steps, groups, xlabel="Time per event [s]", info=info)
        figs = [*figs, (png, "Per-algorithm time per event of both chains (Sequencer timing.csv)")]
    trows = [[ident, branch, f"{t:.4f}"] for branch in ("common", "hough", "triplet") for ident, t in br[branch]]
    d.figures(figs)
    common = sum(t for _, t in br["common"])
    th, tt = sum(t for _, t in br["hough"]), sum(t for _, t in br["triplet"])
    d.table(["algorithm", "branch", "s / event"], trows,
            caption="timing.csv, split by branch (the space-point maker before each seeder belongs to it)")

    def reco(branch):
        return sum(t for ident, t in br[branch] if any(k in ident for k in RECONSTRUCTION))

    rh, rt = reco("hough"), reco("triplet")
    text = (f"Shared generation–simulation–digitization: {common:.2f} s/event; Hough branch "
            f"{th:.2f} s/event; triplet branch {tt:.2f} s/event (everything of the branch, "
            "performance writers and truth evaluation included). Reconstruction only (space "
            f"points, seeding, parameter estimation, CKF): Hough {rh:.2f} s/event, triplet "
            f"{rt:.2f} s/event")
    if rh > 0 and rt > 0:
        text += (f" ({rt / rh:.1f}× faster with Hough seeds)" if rt > rh
                 else f" ({rh / rt:.1f}× slower with Hough seeds)")
    d.p(text + ". The paper gives no CPU times (its CNN ran outside the tracking job).")
    return []


def step_names(rows):
    """{step name: seconds} with seeders merged into 'seeding' and repeated steps told apart."""
    out = {}
    seen = {}
    after_ckf = False
    for ident, t in rows:
        name = ident.split(":", 1)[-1]
        if name.endswith("SeedingAlgorithm"):  # HoughSeedingAlgorithm, GridTripletSeedingAlgorithm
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
