"""``acts-hough show``: pictures of one event's Hough plane, peaks and windows."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acts_hough.argtypes import finite_float, non_negative_int
from acts_hough.cli_options import add_preset_option, add_seeder_options
from acts_hough.seeder_config import named_options


def add_arguments(ap):
    ap.add_argument("source", metavar="RUN_DIR_OR_SHARD",
                    help="a chain or process output folder, a tracker_hits Parquet file or a "
                         "ColliderML event-display JSON")
    ap.add_argument("-o", "--output", required=True, help="folder for the PNG (and PDF) pictures")
    ap.add_argument("--event", type=non_negative_int, default=None, help="event_id (default: the first)")
    ap.add_argument("--slice", type=non_negative_int, default=None,
                    help="eta slice 0-12 of the plane (default: the one with the most peaks)")
    ap.add_argument("--peak", type=non_negative_int, action="append", default=None,
                    help="peak index to draw in r-z and x-y (repeatable; default: the slice's worst "
                         "fakes and the event's missed particles)")
    ap.add_argument("--phi-range", type=finite_float, nargs=2, default=None, metavar=("MIN", "MAX"),
                    help="phi range of the plane in rad (default: all)")
    ap.add_argument("--qpt-range", type=finite_float, nargs=2, default=None, metavar=("MIN", "MAX"),
                    help="q/pT range of the plane in e/GeV (default: all)")
    ap.add_argument("--gallery", type=non_negative_int, default=8, help="windows per gallery row (default 8)")
    # the seeder: a run's own config, or for a bare shard the preset's (as in process);
    # the named options and --set go over either
    add_preset_option(ap)
    add_seeder_options(ap, threads=False, model_default="the run's; for a bare shard the shipped default network")


@dataclass(frozen=True)
class Drawing:
    """What to draw of an event: the options of ``acts-hough show`` but the seeder's."""

    event: int | None = None  # an event_id; None: the first
    slice_index: int | None = None  # None: the slice with the most peaks
    peaks: tuple = ()  # the peaks to draw in r-z and x-y; (): the worst fakes, the missed particles
    phi_range: tuple | None = None
    qpt_range: tuple | None = None
    per_group: int = 8  # windows per gallery row; 0: no gallery


def make_pictures(source, out, drawing: Drawing = Drawing(), *, preset_name: str | None = None,
                  named=None, settings=()) -> dict:
    """Draw the pictures of one event; returns what was drawn (counts and files).
    ``preset_name``, ``named`` ({dest: value}) and ``settings`` configure the seeder
    (acts_hough.show.source.open_event)."""
    from acts_hough.atomic import write_json
    from acts_hough.show import draw
    from acts_hough.show.scene import build_scene, check_peak
    from acts_hough.show.source import open_event

    inp = open_event(source, drawing.event, preset_name=preset_name, named=named, settings=settings)
    scene = build_scene(inp, drawing.slice_index)
    peaks, per_group = drawing.peaks, drawing.per_group
    for k in peaks:
        check_peak(scene, k)
    out = Path(out)
    tag = f"e{inp.event_id}_s{scene.slice}"
    files = {"plane": str(draw.plane_figure(scene, out / f"plane_{tag}", drawing.phi_range, drawing.qpt_range))}
    chosen = list(peaks) if peaks else [int(k) for k in scene.worst_fakes(3)]
    files["peaks"], drawn = _draw_peaks(scene, chosen, out)
    files["missed"] = [] if peaks else _draw_missed(scene, out)
    if per_group:
        files["gallery"] = str(draw.gallery_figure(scene, out / f"gallery_e{inp.event_id}", per_group))
    record = _record(scene, drawn, per_group, files)
    write_json(out / f"show_{tag}.json", record)
    return record


def _draw_peaks(scene, chosen, out: Path):
    """The r-z / x-y pictures of the peaks ``chosen``: (files, what each shows)."""
    from acts_hough.hough.metrics import purity
    from acts_hough.show import draw
    from acts_hough.show.scene import peak_detail

    files, drawn = [], []
    for k in chosen:
        detail = peak_detail(scene, k)
        files.append(str(draw.peak_figure(scene, detail, out / f"peak_e{scene.input.event_id}_p{k}")))
        drawn.append({"peak": int(k), "category": detail.category, "points": len(detail.rows),
                      "removed": int(detail.removed.sum()), "seed_points": len(detail.seed_rows),
                      "particles": int(len(np.unique(detail.particle[detail.particle != 0]))),
                      "noise_points": int((detail.particle == 0).sum()) if scene.has_truth else None,
                      "layers": int(scene.result.peaks.n_layers[k]), "title": detail.title,
                      "seed_purity": purity(detail.particle[np.isin(detail.rows, detail.seed_rows)])})
    return files, drawn


def _draw_missed(scene, out: Path) -> list:
    """The pictures of (at most three of) the event's missed particles."""
    from acts_hough.show import draw
    from acts_hough.show.scene import missed_particle_rows

    return [str(draw.particle_figure(scene, int(pid), missed_particle_rows(scene, pid),
                                     out / f"missed_e{scene.input.event_id}_{int(pid)}"))
            for pid in scene.missed[:3]]


def _record(scene, drawn: list, per_group: int, files: dict) -> dict:
    """The JSON beside the pictures: the event, its counts and what was drawn."""
    from acts_hough.show import draw
    from acts_hough.show.scene import CATEGORY_NAMES, category_summary, fake_seed_purity

    inp = scene.input
    by_category = {name: category_summary(scene, c) for c, name in enumerate(CATEGORY_NAMES)}
    return {
        "source": str(inp.source), "event": inp.event_id, "slice": scene.slice,
        "label": inp.label, "classifier": inp.config.classifier.model,
        "counts": scene.counts(), "has_truth": scene.has_truth,
        "peaks_drawn": drawn,
        "mean_abs_qpt": {name: by_category[name].get("mean_abs_qpt") for name in CATEGORY_NAMES},
        "by_category": by_category,
        "fake_seeds": fake_seed_purity(scene) if scene.has_truth else None,
        "gallery": {name: [int(x) for x in idx] for name, idx in draw.gallery_groups(scene, per_group).items()}
        if per_group else {},
        "files": files,
    }


def main(args) -> int:
    from acts_hough.show.source import SourceError

    for option, bounds in (("--phi-range", args.phi_range), ("--qpt-range", args.qpt_range)):
        if bounds is not None and not bounds[0] < bounds[1]:
            print(f"acts-hough show: {option}: need MIN < MAX, got {bounds[0]:g} {bounds[1]:g}", file=sys.stderr)
            return 2
    try:
        drawing = Drawing(args.event, args.slice, tuple(args.peak or ()), args.phi_range, args.qpt_range,
                          args.gallery)
        rec = make_pictures(args.source, args.output, drawing, preset_name=args.preset,
                            named=named_options(args), settings=args.settings)
    except (SourceError, ValueError, FileNotFoundError) as e:
        print(f"acts-hough show: {e}", file=sys.stderr)
        return 2
    c = rec["counts"]
    print(f"{rec['label']}, slice {rec['slice']}: {c['peaks']} peaks: {c['true']} true, {c['duplicate']} "
          f"duplicate, {c['fake']} fake; {c['kept']} kept, {c['rejected']} rejected by the classifier; "
          f"{c['truth_found']} of {c['truth_particles']} reconstructable particles of the slice found")
    for what, f in rec["files"].items():
        for path in [f] if isinstance(f, str) else f:
            print(f"  {what}: {path}")
    return 0
