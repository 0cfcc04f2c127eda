"""The report's look inside the seeder: one plane, one r-z view and one gallery of
the run it reports on (acts_hough.show), each with a sentence of reading."""

from __future__ import annotations


def add_inside_section(report) -> None:
    d = report.doc
    run = report.inputs.main
    d.h(2, "Inside the seeder: the plane, a peak and the windows")
    if run is None or not (run.path / "dataset" / "tracker_hits.parquet").is_file():
        d.note("skipped: the run has no dataset (the chain ran with --no-dataset).")
        report.missing.append("inside the seeder: no run with a dataset")
        return
    from acts_hough.show.cli import Drawing, make_pictures
    from acts_hough.show.source import SourceError

    try:
        rec = make_pictures(run.path, report.fig("inside"), Drawing(per_group=6))
    except (SourceError, ValueError, FileNotFoundError) as e:
        d.note(f"skipped: {e}")
        report.missing.append(f"inside the seeder: {e}")
        return
    files = rec["files"]
    report.written["figures"] += [files["plane"], files["gallery"], *files["peaks"]]
    d.p(f"`acts-hough show {run.path.name} --event {rec['event']} --slice {rec['slice']}` on "
        f"{rec['label']}: the busiest η slice of the event.")
    figs = [(files["plane"], "The (q/p_T, φ) layer-count plane of the slice: peaks by their truth "
                             "(filled: kept by the classifier) and the reconstructable particles (+)")]
    if files["peaks"]:
        figs.append((files["peaks"][0], "r-z and x-y views of the slice's worst fake peak: the seed, "
                                        "the points the cot θ cleaning removed, the rest"))
    figs.append((files["gallery"], "Windows of true and fake peaks, highest score first"))
    d.figures(figs)
    d.bullets(readings(rec))


def readings(rec) -> list[str]:
    """One sentence per picture, from what was drawn."""
    c, q = rec["counts"], rec["mean_abs_qpt"]
    out = []
    plane = (f"**Plane.** {c['peaks']} peaks in slice {rec['slice']}: {c['true']} true, {c['duplicate']} "
             f"duplicates of them, {c['fake']} fake")
    if q.get("fake") is not None and q.get("true") is not None:
        where = "at lower p_T (larger |q/p_T|), where the steep curves of soft tracks cross" \
            if q["fake"] > q["true"] else "at p_T like the true peaks'"
        plane += (f"; the fakes sit {where} (mean |q/p_T| {q['fake']:.2f} e/GeV against "
                  f"{q['true']:.2f} for the true peaks)")
    if c["truth_particles"]:
        plane += f"; {c['truth_found']} of the slice's {c['truth_particles']} reconstructable particles have a peak."
    out.append(plane)
    if rec["peaks_drawn"]:
        p = rec["peaks_drawn"][0]
        mix = ""
        if p["particles"] is not None and rec["has_truth"]:
            mix = (f" Its {p['points']} points come from {p['particles']} particles"
                   + (f" and {p['noise_points']} noise or secondary hits" if p["noise_points"] else "")
                   + ": no particle holds half of them.")
        if not p["seed_points"]:
            fate = " (too few agree: no seed)."
        elif p.get("seed_purity") is not None and p["seed_purity"] >= 0.75:
            fate = (f", {100 * p['seed_purity']:.0f}% of them from one particle: a track buried in a "
                    "crowded bin, fake by the 50% rule of the bin, which the cleaning recovers.")
        else:
            fate = ": a mixed seed that the classifier or the CKF must reject."
        out.append(f"**Worst fake.** A {p['layers']}-layer {p['category']} peak.{mix} The cleaning removed "
                   f"{p['removed']} points and its seed keeps {p['seed_points']}{fate}")
    g = rec["gallery"]
    if g:
        kinds = ", ".join(f"{len(v)} {k}" for k, v in g.items() if len(v))
        reading = ("true windows hold one bright line through the centre, the track's curve; fake ones "
                   "show the crossing of several fainter lines")
        out.append(f"**Windows.** {kinds}: {reading}.")
    return out
