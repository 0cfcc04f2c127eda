"""``acts-hough train working-point``: the card's threshold, chosen on a validation dataset
(not the test sample) from a scan of thresholds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from acts_hough.hough.classifier import OnnxPeakClassifier
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.hough.selection import SecondChanceConfig
from acts_hough.training.config import engine_config
from acts_hough.training.data import read_events
from acts_hough.training.stages import Stage, add_finding, threshold_scan


def scan_working_points(model, dataset, thresholds, max_events=None, detector="odd",
                        progress=True) -> dict:
    """Peak metrics and pure-seed efficiency at finding, of the cascade's input (the
    peaks with a seed) and after the selection at each threshold, on a dataset (or a
    list of them)."""
    seeder = HoughSeeder(engine_config(detector), classifier=OnnxPeakClassifier(model, threshold=0.0))
    finding, seeded, scan = Stage(), Stage(), {float(t): Stage() for t in thresholds}
    datasets = [dataset] if isinstance(dataset, (str, Path)) else list(dataset)
    events = [e for d in datasets for e in read_events(d, max_events)]
    for _, points, particles in tqdm(events, desc="working point", disable=not progress):
        r = seeder.run(points)
        add_finding(finding, seeded, r, r.candidate_seeds, points, particles, seeder.profile)
        for t, (perf, counts) in threshold_scan(r, points, particles, seeder.profile, scan).items():
            scan[t].add(perf, counts)
    return {"finding": finding.summary(), "seeded_peaks": seeded.summary(),
            "scan": {t: v.summary() for t, v in scan.items()}, "classify": seeder.classify}


def _lowest_within_fake_rate(scan: dict, finding_efficiency: float, max_loss: float,
                             max_fake_rate: float) -> float | None:
    within = {t: m["fake_rate"] for t, m in scan.items()
              if m["technical_efficiency"] >= finding_efficiency - max_loss}
    good = [t for t, fake_rate in within.items() if fake_rate <= max_fake_rate]
    if good:
        return min(good)
    # the purity is out of reach within the efficiency budget: the purest within it
    return min(within, key=lambda t: (within[t], t)) if within else None


def choose_working_point(scan: dict, finding_efficiency: float, max_loss: float,
                         seed_efficiency: float | None = None, max_seed_loss: float | None = None,
                         max_fake_rate: float | None = None) -> float:
    """With ``max_fake_rate``: the lowest threshold whose fake rate after filtering is at
    most that (the purity asked for at the least efficiency), its technical efficiency
    within ``max_loss`` of peak finding. Otherwise the highest threshold whose technical
    efficiency is within ``max_loss`` of peak finding and, when given, whose pure-seed
    efficiency is within ``max_seed_loss`` of the cascade's input (what the CKF can
    still find)."""
    if max_fake_rate is not None:
        t = _lowest_within_fake_rate(scan, finding_efficiency, max_loss, max_fake_rate)
        if t is not None:
            return t

    def ok(m):
        if m["technical_efficiency"] < finding_efficiency - max_loss:
            return False
        return max_seed_loss is None or m["pure_seed_efficiency"] >= seed_efficiency - max_seed_loss

    good = [t for t, m in scan.items() if ok(m)]
    if not good:
        raise ValueError(f"no threshold keeps the efficiency within {max_loss} of peak finding "
                         f"({finding_efficiency:.4f})"
                         + ("" if max_seed_loss is None else
                            f" and the pure-seed efficiency within {max_seed_loss} of {seed_efficiency:.4f}"))
    return max(good)


def _rule(step: float, max_loss: float, max_seed_loss, max_fake_rate, chosen: dict) -> str:
    """How the threshold was chosen, in words."""
    if max_fake_rate is not None and chosen["fake_rate"] <= max_fake_rate:
        rule = (f"lowest threshold (step {step:g}) with a fake rate after filtering <= "
                f"{max_fake_rate:g} and technical efficiency >= peak finding - {max_loss:g}")
    elif max_fake_rate is not None:
        rule = (f"no threshold (step {step:g}) gives a fake rate <= {max_fake_rate:g} within "
                f"{max_loss:g} of the peak-finding efficiency: the one with the lowest fake rate "
                "within it")
    else:
        rule = (f"highest threshold (step {step:g}) with technical efficiency >= peak finding - "
                f"{max_loss:g} and pure-seed efficiency >= that of the peaks with a seed - "
                f"{max_seed_loss:g}")
    return rule + " on the validation sample, with the seeder's second chance"


def working_point(model_path, datasets, step: float = 0.02, max_loss: float = 0.01,
                  max_seed_loss: float | None = 0.001, max_fake_rate: float | None = None,
                  max_events=None, detector: str = "odd", progress: bool = True) -> dict:
    """The working point of a model on validation ``datasets``: its threshold, the rule
    that chose it and the metrics there (the card's ``working_point``)."""
    thresholds = np.round(np.arange(step, 1.0, step), 6)
    res = scan_working_points(model_path, datasets, thresholds, max_events, detector, progress)
    eff = res["finding"]["technical_efficiency"]
    seed_eff = res["seeded_peaks"]["pure_seed_efficiency"]
    t = choose_working_point(res["scan"], eff, max_loss, seed_eff, max_seed_loss, max_fake_rate)
    chosen = res["scan"][t]
    return {"threshold": t, "rule": _rule(step, max_loss, max_seed_loss, max_fake_rate, chosen),
            "second_chance": dict(SecondChanceConfig().__dict__),
            "validation_dataset": [str(d) for d in datasets], "events": res["finding"]["events"],
            "classify": res["classify"], "finding": res["finding"], "seeded_peaks": res["seeded_peaks"],
            "at_threshold": chosen}


def write_working_point(model_path, wp: dict, test_windows=None) -> None:
    """The threshold and its working point into the model's card; with ``test_windows``
    also the card's confusion matrix and ROC plot at the new cut."""
    from acts_hough.atomic import write_json
    from acts_hough.hough.classifier import read_card
    from acts_hough.training.card import add_test_results, card_path
    from acts_hough.training.data import WindowSet

    card = read_card(model_path)
    card["threshold"] = wp["threshold"]
    card["working_point"] = wp
    if test_windows is not None:
        name = card.get("name", model_path.stem)
        plot = model_path.with_name(f"roc_confusion_{model_path.stem.removeprefix('peak_cnn_')}.png")
        add_test_results(card, OnnxPeakClassifier(model_path), WindowSet.load(test_windows),
                         wp["threshold"], plot, name)
    write_json(card_path(model_path), card)
