"""``acts-hough train evaluate``: peak metrics at finding, of the cascade's input and after
the filtering of each model on a dataset, and the inference cost per thread count."""

from __future__ import annotations

from pathlib import Path

from tqdm import tqdm

from acts_hough.hough.classifier import OnnxPeakClassifier, resolve_model
from acts_hough.hough.metrics import evaluate_peaks, pure_seed_counts
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.training.config import engine_config
from acts_hough.training.data import read_events
from acts_hough.training.stages import Stage, add_finding, threshold_scan


def _finding(events, config, progress: bool) -> dict:
    """The engine without a classifier: peak finding and the peaks with a seed."""
    base = HoughSeeder(config)
    finding, cleaning = Stage(), Stage()
    for _, points, particles in tqdm(events, desc="peak finding", disable=not progress):
        r = base.run(points)
        # the cascade's input: the peaks whose points survive the seed cleaning
        add_finding(finding, cleaning, r, r.seeds, points, particles, base.profile)
    return {"finding": finding.summary(), "seeded_peaks": cleaning.summary()}


def _run_model(path: Path, events, config, threads: int, threshold, scan, metrics: bool,
               progress: bool) -> tuple[dict, dict]:
    """(inference cost, and with ``metrics`` the filtering and the threshold scan) of one
    model at one thread count."""
    clf = OnnxPeakClassifier(path, threshold=threshold, n_threads=threads)
    seeder = HoughSeeder(config, classifier=clf)
    filtering, n_win, t_clf, by_threshold = Stage(), 0, 0.0, {}
    for _, points, particles in tqdm(events, desc=f"{path.stem} {threads} thr", disable=not progress):
        r = seeder.run(points)
        n_win += len(r.windows)
        t_clf += r.timings["classifier"]
        if metrics:
            filtering.add(evaluate_peaks(r.peaks, points, particles, seeder.profile)["filtering"],
                          pure_seed_counts(r.seeds, r.peaks.kept, points, particles, seeder.profile))
            for t, (m, counts) in threshold_scan(r, points, particles, seeder.profile, scan).items():
                by_threshold.setdefault(t, Stage()).add(m, counts)
    cost = {
        "events": len(events),
        "windows_per_event": n_win / max(len(events), 1),
        "classifier_s_per_event": t_clf / max(len(events), 1),
        "us_per_window": 1e6 * t_clf / max(n_win, 1),
    }
    if not metrics:
        return cost, {}
    out = {"filtering": filtering.summary(), "threshold": clf.threshold}
    if by_threshold:
        out["threshold_scan"] = {f"{t:g}": v.summary() for t, v in sorted(by_threshold.items())}
    return cost, out


def evaluate(models, dataset, *, detector: str = "odd", threads=(2, 1), threshold=None, scan=(),
             max_events=None, timing_events=None, progress: bool = True, log=None) -> dict:
    """The report of ``models`` (paths or shipped names) on a chain dataset: the metrics
    come from the first thread count, the later ones time ``timing_events`` events
    (all: None). ``log(name, entry)`` gets each model's entry as it is done."""
    config = engine_config(detector)
    events = list(read_events(dataset, max_events))
    report = {"dataset": str(dataset), "events": len(events), "models": {}}
    report.update(_finding(events, config, progress))
    for model in models:
        path = resolve_model(model)
        out = {}
        for i, n in enumerate(threads):
            todo = events if i == 0 or timing_events is None else events[:timing_events]
            cost, metrics = _run_model(path, todo, config, n, threshold, scan, i == 0, progress)
            out[f"threads_{n}"] = cost
            out.update(metrics)
        report["models"][path.stem] = out
        if log is not None:
            log(path.stem, out)
    return report
