"""``scripts/train_cnn.py``: windows from datasets, training + export, evaluation, search.

    python scripts/train_cnn.py windows -o out/cnn/windows_train.npz \
        ttbar_pu200=out/cnn/train_ttbar muon_pu200=out/cnn/train_mu
    python scripts/train_cnn.py train --arch nominal --windows out/cnn/windows_train.npz \
        --test-windows out/cnn/windows_test.npz --models models --workdir out/cnn/runs
    python scripts/train_cnn.py evaluate --dataset out/cnn/test_ttbar models/peak_cnn_*.onnx
    python scripts/train_cnn.py search --arch small --trials 8    # needs optuna
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def _kv(s: str):
    if "=" not in s:
        raise argparse.ArgumentTypeError(f"expected NAME=DATASET_FOLDER, got {s!r}")
    k, v = s.split("=", 1)
    return k, Path(v)


def _config(detector: str):
    """The engine alone (no classifier: the models under study are passed in)."""
    from acts_hough.hough.classifier import ClassifierConfig
    from acts_hough.hough.config import HoughConfig

    return HoughConfig(detector=detector, classifier=ClassifierConfig(model=None))


def cmd_windows(args) -> int:
    from acts_hough.training.data import build_windows

    t0 = time.perf_counter()
    ws = build_windows(dict(args.datasets), _config(args.detector), args.max_events,
                       fake_fraction=args.fake_fraction, seed=args.seed, peaks=args.peaks)
    ws.save(args.output)
    s = ws.summary()
    s["build_s"] = time.perf_counter() - t0
    s["datasets"] = {k: str(v) for k, v in args.datasets}
    Path(args.output).with_suffix(".json").write_text(json.dumps(s, indent=2) + "\n")
    print(json.dumps(s, indent=2))
    return 0


def _train_config(args):
    from acts_hough.training.train import TrainConfig

    return TrainConfig(
        arch=args.arch, epochs=args.epochs, batch_size=args.batch_size, lr=args.lr,
        patience=args.patience, seed=args.seed, fake_fraction=args.fake_fraction,
        max_windows=args.max_windows, class_balance=args.class_balance, threads=args.threads,
        max_minutes=args.max_minutes, progress=not args.quiet, features=args.features, label=args.label,
        seed_purity=args.seed_purity,
    )


def _built_from(windows_files) -> dict:
    """The chain outputs windows files were built from (their JSON sidecars), if known."""
    if windows_files is None:
        return {}
    files = [windows_files] if isinstance(windows_files, (str, Path)) else list(windows_files)
    datasets = {}
    for f in files:
        if Path(f).with_suffix(".json").is_file():
            datasets.update(json.loads(Path(f).with_suffix(".json").read_text()).get("datasets") or {})
    if not datasets:
        return {}
    return {"file": Path(files[0]).name if len(files) == 1 else [Path(f).name for f in files],
            "datasets": datasets}


def load_windows(files):
    """One WindowSet from one or more .npz files of 'windows'."""
    from acts_hough.training.data import WindowSet

    files = [files] if isinstance(files, (str, Path)) else list(files)
    sets = [WindowSet.load(f) for f in files]
    return sets[0] if len(sets) == 1 else WindowSet.concatenate(sets)


def _test_entries(card: dict, clf, test, threshold: float, plot_path: Path, name: str):
    """The card's test AUC, confusion matrix at ``threshold`` and ROC / confusion plot,
    from the classifier's scores of the test windows (returned)."""
    from acts_hough.edm import WindowBatch
    from acts_hough.training.metrics import confusion, plot_roc_and_confusion, roc_auc

    p = clf(WindowBatch(test.images.astype(np.float32), test.qpt, features=test.features))
    card["test_auc"] = roc_auc(test.label, p)
    card["confusion_at_working_point"] = confusion(test.label, p, threshold, test.base_weight)
    plot = plot_roc_and_confusion(test.label, p, plot_path, threshold=threshold,
                                  title=f"{name}: independent ttbar PU200 test windows")
    card["plots"] = [plot.name]
    return p


def finish_model(model, info, cfg, ws, test, models_dir: Path, workdir: Path, name: str,
                 threshold: float = 0.5, log=print, windows_file=None, test_windows_file=None) -> dict:
    """Export ONNX, check it against torch, evaluate on the test windows, write card and plots."""
    import onnxruntime as ort
    import torch

    from acts_hough.edm import WindowBatch
    from acts_hough.hough.classifier import OnnxPeakClassifier
    from acts_hough.hough.provenance import engine_signature
    from acts_hough.training.export import export_onnx, torch_probability, write_card
    from acts_hough.training.models import describe, input_window
    from acts_hough.training.train import normalize

    path = export_onnx(model, models_dir / f"peak_cnn_{name}.onnx")
    card = {
        "name": name,
        "format": "onnx",
        "file": path.name,
        "task": "P(true peak) for a Hough peak from its 32x32 window, q/pT"
                + (" and its seed's features" if cfg.features else ""),
        "label": {"bin": "true: the paper's 50% rule on the peak's points",
                  "bin_or_seed": "true: the paper's 50% rule, or a first seed at least "
                                 f"{cfg.seed_purity:g} from one particle"}[cfg.label],
        # the engine that made the training windows: a seeder whose peak finder or
        # cleaning differs gets a warning (acts_hough.hough.classifier.check_engine)
        "engine": engine_signature(),
        # the peaks it was trained on and is meant for: "all", or "seeded" (the cascade:
        # the peaks that give a seed after the cot(theta) cleaning); classify="auto" follows it
        "peaks": ws.peak_set,
        "inputs": cfg.normalization(),
        "output": {"name": "probability", "shape": ["N", 2], "content": "softmax (fake, true)"},
        "threshold": threshold,
        "architecture": {"arch": cfg.arch, "layers": describe(model),
                         "parameters": info["parameters"],
                         "multiply_adds_per_window": info["multiply_adds_per_window"]},
        "training": {k: info[k] for k in ("config", "initialized_from", "best_epoch", "val_auc", "stopped_by",
                                           "train_time_s", "training_windows",
                                           "validation_windows", "history")},
        "training_sample": {**ws.summary(), **_built_from(windows_file)},
        "versions": {"torch": torch.__version__, "onnxruntime": ort.__version__},
    }
    side = input_window(model)
    if side != 32:
        card["inputs"]["image"].update(shape=["N", 1, side, side], content=(
            f"layer counts of the central {side}x{side} bins of the 32x32 window around the peak "
            "(the classifier cuts them out; rows q/pT, columns phi)"))
    write_card(path, card)
    # the exported graph must reproduce torch
    k = min(len(test) if test is not None else len(ws), 2048)
    src = test if test is not None else ws
    img, q = normalize(src.images[:k], src.qpt[:k], cfg)
    feats = np.ascontiguousarray(src.features[:k]) if cfg.features else None
    p_torch = torch_probability(model, img, q, feats)
    clf = OnnxPeakClassifier(path, n_threads=cfg.threads)
    p_onnx = clf(WindowBatch(src.images[:k].astype(np.float32), src.qpt[:k], features=src.features[:k]))
    card["onnx_check"] = {"windows": int(k),
                          "max_abs_diff_vs_torch": float(np.max(np.abs(p_torch - p_onnx)) if k else 0.0)}
    if test is not None and len(test):
        card["test_sample"] = {**test.summary(), **_built_from(test_windows_file)}
        p = _test_entries(card, clf, test, threshold, workdir / f"roc_confusion_{name}.png", name)
        np.save(workdir / f"test_scores_{name}.npy", p)
    card["file_bytes"] = path.stat().st_size
    write_card(path, card)
    log(json.dumps({k: card.get(k) for k in ("name", "test_auc", "confusion_at_working_point",
                                               "onnx_check", "file_bytes")}, indent=1))
    return card


def cmd_train(args) -> int:
    from acts_hough.training.data import WindowSet
    from acts_hough.training.train import train

    ws = load_windows(args.windows)
    test = WindowSet.load(args.test_windows) if args.test_windows else None
    cfg = _train_config(args)
    name = args.name or args.arch
    workdir = Path(args.workdir) / name
    model, info = train(ws, cfg, workdir, resume=args.resume, init=args.init)
    finish_model(model, info, cfg, ws, test, Path(args.models), workdir, name, args.threshold,
                 windows_file=args.windows, test_windows_file=args.test_windows)
    return 0


def _threshold_scan(result, points, particles, profile, thresholds, second_chance=None) -> dict:
    """{threshold: (PeakPerformance, pure-seed counts)} of the peaks the selection keeps
    at each threshold (the filtering stage at that working point, with the seeder's
    second chance; peaks the cascade left without a window score 0)."""
    from acts_hough.hough.metrics import evaluate_peak_selections, pure_seed_counts
    from acts_hough.hough.selection import SecondChanceConfig, select_peaks

    second_chance = second_chance or SecondChanceConfig()
    score = result.peaks.score
    seeds = result.candidate_seeds
    has_seed = np.zeros(len(score), bool)
    has_seed[seeds.peak] = True
    kept = {t: select_peaks(score, t, seeds, len(points), second_chance) & has_seed & (score > 0)
            for t in thresholds}
    perf = evaluate_peak_selections(result, points, particles, profile, kept)
    return {t: (perf[t], pure_seed_counts(seeds, kept[t], points, particles, profile)) for t in thresholds}


class _Stage:
    """Peak metrics and pure-seed counts of one selection, summed over events."""

    def __init__(self):
        self.perf, self.found, self.total = [], 0, 0

    def add(self, perf, counts):
        self.perf.append(perf)
        self.found += counts[0]
        self.total += counts[1]

    def summary(self) -> dict:
        from acts_hough.hough.metrics import PeakPerformance

        out = _peak_metrics(PeakPerformance.concatenate(self.perf).summary())
        out["pure_seed_efficiency"] = self.found / self.total if self.total else float("nan")
        return out


def _peak_metrics(summary: dict) -> dict:
    keys = ("technical_efficiency", "fake_rate", "duplicate_rate", "peaks_per_particle",
            "peaks_per_event", "true_peaks_per_event", "reconstructable_particles", "events")
    return {k: summary[k] for k in keys}


def cmd_evaluate(args) -> int:
    """Peak metrics at finding and after filtering on a dataset, and the inference cost."""
    from tqdm import tqdm

    from acts_hough.hough.classifier import OnnxPeakClassifier, resolve_model
    from acts_hough.hough.metrics import evaluate_peak_selections, evaluate_peaks, pure_seed_counts
    from acts_hough.hough.seeder import HoughSeeder
    from acts_hough.training.data import read_events

    config = _config(args.detector)
    events = list(read_events(args.dataset, args.max_events))
    report = {"dataset": str(args.dataset), "events": len(events), "models": {}}
    base = HoughSeeder(config)
    finding, cleaning = _Stage(), _Stage()
    for _, points, particles in tqdm(events, desc="peak finding", disable=args.quiet):
        r = base.run(points)
        # the cascade's input: the peaks whose points survive the seed cleaning
        m = evaluate_peak_selections(r, points, particles, base.profile,
                                     {"finding": slice(None), "seeded": np.unique(r.seeds.peak)})
        every = pure_seed_counts(r.seeds, np.ones(len(r.peaks), bool), points, particles, base.profile)
        finding.add(m["finding"], every)
        cleaning.add(m["seeded"], every)
    report["finding"] = finding.summary()
    report["seeded_peaks"] = cleaning.summary()
    for model in args.models:
        path = resolve_model(model)
        out = {}
        for i, threads in enumerate(args.threads):
            clf = OnnxPeakClassifier(path, threshold=args.threshold, n_threads=threads)
            seeder = HoughSeeder(config, classifier=clf)
            todo = events if i == 0 or args.timing_events is None else events[: args.timing_events]
            filtering, n_win, t_clf, scan = _Stage(), 0, 0.0, {}
            for _, points, particles in tqdm(todo, desc=f"{path.stem} {threads} thr",
                                             disable=args.quiet):
                r = seeder.run(points)
                n_win += len(r.windows)
                t_clf += r.timings["classifier"]
                if i == 0:
                    filtering.add(evaluate_peaks(r, points, particles, seeder.profile)["filtering"],
                                  pure_seed_counts(r.seeds, r.peaks.kept, points, particles, seeder.profile))
                    for t, (m, counts) in _threshold_scan(r, points, particles, seeder.profile,
                                                          args.scan).items():
                        scan.setdefault(t, _Stage()).add(m, counts)
            out[f"threads_{threads}"] = {
                "events": len(todo),
                "windows_per_event": n_win / max(len(todo), 1),
                "classifier_s_per_event": t_clf / max(len(todo), 1),
                "us_per_window": 1e6 * t_clf / max(n_win, 1),
            }
            if i == 0:
                out["filtering"] = filtering.summary()
                out["threshold"] = clf.threshold
                if scan:
                    out["threshold_scan"] = {f"{t:g}": v.summary() for t, v in sorted(scan.items())}
        report["models"][path.stem] = out
        print(json.dumps({path.stem: out}, indent=1), flush=True)
    text = json.dumps(report, indent=2)
    print(text)
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text + "\n")
    return 0


def scan_working_points(model, dataset, thresholds, max_events=None, detector="odd",
                        progress=True) -> dict:
    """Peak metrics and pure-seed efficiency at finding, of the cascade's input (the
    peaks with a seed) and after the selection at each threshold, on a dataset."""
    from tqdm import tqdm

    from acts_hough.hough.classifier import OnnxPeakClassifier
    from acts_hough.hough.metrics import evaluate_peak_selections, pure_seed_counts
    from acts_hough.hough.seeder import HoughSeeder
    from acts_hough.training.data import read_events

    config = _config(detector)
    seeder = HoughSeeder(config, classifier=OnnxPeakClassifier(model, threshold=0.0))
    finding, seeded, scan = _Stage(), _Stage(), {float(t): _Stage() for t in thresholds}
    datasets = [dataset] if isinstance(dataset, (str, Path)) else list(dataset)
    events = [e for d in datasets for e in read_events(d, max_events)]
    for _, points, particles in tqdm(events, desc="working point", disable=not progress):
        r = seeder.run(points)
        every = pure_seed_counts(r.candidate_seeds, np.ones(len(r.peaks), bool), points, particles,
                                 seeder.profile)
        m = evaluate_peak_selections(r, points, particles, seeder.profile,
                                     {"finding": slice(None), "seeded": np.unique(r.candidate_seeds.peak)})
        finding.add(m["finding"], every)
        seeded.add(m["seeded"], every)
        for t, (perf, counts) in _threshold_scan(r, points, particles, seeder.profile, scan).items():
            scan[t].add(perf, counts)
    return {"finding": finding.summary(), "seeded_peaks": seeded.summary(),
            "scan": {t: v.summary() for t, v in scan.items()}, "classify": seeder.classify}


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
        good = [t for t, m in scan.items() if m["fake_rate"] <= max_fake_rate
                and m["technical_efficiency"] >= finding_efficiency - max_loss]
        if good:
            return min(good)
        # the purity is out of reach within the efficiency budget: the purest within it
        within = {t: m["fake_rate"] for t, m in scan.items()
                  if m["technical_efficiency"] >= finding_efficiency - max_loss}
        if within:
            return min(within, key=lambda t: (within[t], t))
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


def cmd_working_point(args) -> int:
    """Pick the card's threshold on a validation dataset (not the test sample)."""
    from acts_hough.atomic import write_json
    from acts_hough.hough.classifier import read_card, resolve_model

    path = resolve_model(args.model)
    thresholds = np.round(np.arange(args.step, 1.0, args.step), 6)
    res = scan_working_points(path, args.dataset, thresholds, args.max_events, args.detector,
                              not args.quiet)
    eff = res["finding"]["technical_efficiency"]
    seed_eff = res["seeded_peaks"]["pure_seed_efficiency"]
    t = choose_working_point(res["scan"], eff, args.max_loss, seed_eff, args.max_seed_loss,
                             args.max_fake_rate)
    chosen = res["scan"][t]
    from acts_hough.hough.selection import SecondChanceConfig

    if args.max_fake_rate is not None and chosen["fake_rate"] <= args.max_fake_rate:
        rule = (f"lowest threshold (step {args.step:g}) with a fake rate after filtering <= "
                f"{args.max_fake_rate:g} and technical efficiency >= peak finding - {args.max_loss:g}")
    elif args.max_fake_rate is not None:
        rule = (f"no threshold (step {args.step:g}) gives a fake rate <= {args.max_fake_rate:g} within "
                f"{args.max_loss:g} of the peak-finding efficiency: the one with the lowest fake rate "
                "within it")
    else:
        rule = (f"highest threshold (step {args.step:g}) with technical efficiency >= peak finding - "
                f"{args.max_loss:g} and pure-seed efficiency >= that of the peaks with a seed - "
                f"{args.max_seed_loss:g}")
    wp = {"threshold": t, "rule": rule + " on the validation sample, with the seeder's second chance",
          "second_chance": dict(SecondChanceConfig().__dict__),
          "validation_dataset": [str(d) for d in args.dataset], "events": res["finding"]["events"],
          "classify": res["classify"], "finding": res["finding"], "seeded_peaks": res["seeded_peaks"],
          "at_threshold": chosen}
    print(json.dumps(wp, indent=1))
    if args.write:
        card = read_card(path)
        card["threshold"] = t
        card["working_point"] = wp
        if args.test_windows is not None:  # the card's confusion matrix and plot at the new cut
            from acts_hough.hough.classifier import OnnxPeakClassifier
            from acts_hough.training.data import WindowSet

            name = card.get("name", path.stem)
            _test_entries(card, OnnxPeakClassifier(path), WindowSet.load(args.test_windows), t,
                          path.with_name(f"roc_confusion_{path.stem.removeprefix('peak_cnn_')}.png"), name)
        write_json(path.with_suffix(".json"), card)
        print(f"wrote threshold {t:g} into {path.with_suffix('.json')}")
    return 0


def cmd_search(args) -> int:
    from acts_hough.training.search import search

    ws = load_windows(args.windows)
    best = search(ws, _train_config(args), n_trials=args.trials, workdir=Path(args.workdir),
                  timeout_minutes=args.timeout_minutes)
    print(json.dumps(best, indent=2))
    return 0


def add_train_options(p):
    p.add_argument("--windows", type=Path, nargs="+", required=True,
                   help="training windows (.npz files from 'windows', joined in this order)")
    p.add_argument("--arch", choices=("nominal", "medium", "small", "fast"), default="nominal")
    p.add_argument("--epochs", type=int, default=20)
    p.add_argument("--batch-size", type=int, default=256)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--patience", type=int, default=3, help="epochs without a better validation AUC")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--fake-fraction", type=float, default=1.0,
                   help="fraction of fake windows kept (their weights compensate)")
    p.add_argument("--max-windows", type=int, default=None)
    p.add_argument("--class-balance", choices=("balanced", "natural"), default="balanced",
                   help="equal loss share per class (the paper) or the natural fake:true mixture")
    p.add_argument("--threads", type=int, default=1, help="torch threads (fixed for reproducibility)")
    p.add_argument("--features", action=argparse.BooleanOptionalAction, default=True,
                   help="the peaks' seed features as a third input (default on)")
    p.add_argument("--label", choices=("bin", "bin_or_seed"), default="bin",
                   help="true = the paper's 50%% rule (bin, default) or also a peak whose first "
                        "seed is at least --seed-purity one particle's (bin_or_seed)")
    p.add_argument("--seed-purity", type=float, default=0.75,
                   help="with --label bin_or_seed: the seed purity that makes a peak true (default 0.75)")
    p.add_argument("--max-minutes", type=float, default=None, help="stop training after this time")
    p.add_argument("--workdir", type=Path, default=Path("out/cnn/runs"), help="checkpoints and plots")
    p.add_argument("-q", "--quiet", action="store_true")


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="train_cnn", description="CNN peak filter: data, training, evaluation")
    sub = ap.add_subparsers(dest="command", required=True)
    w = sub.add_parser("windows", help="windows and labels of every peak of chain datasets")
    w.add_argument("datasets", nargs="+", type=_kv, help="NAME=FOLDER (full_chain_odd.py output)")
    w.add_argument("-o", "--output", type=Path, required=True)
    w.add_argument("--max-events", type=int, default=None)
    w.add_argument("--detector", default="odd", help="detector profile of the datasets (default odd)")
    w.add_argument("--fake-fraction", type=float, default=1.0,
                   help="keep this fraction of the fake windows (their weight is 1/fraction)")
    w.add_argument("--seed", type=int, default=0)
    w.add_argument("--peaks", choices=("all", "seeded"), default="all",
                   help="windows of every peak (the paper) or of the peaks that give a seed (the cascade)")
    w.set_defaults(func=cmd_windows)
    t = sub.add_parser("train", help="train, export ONNX, write the card and plots")
    add_train_options(t)
    t.add_argument("--test-windows", type=Path, default=None)
    t.add_argument("--models", type=Path, default=Path("models"))
    t.add_argument("--name", default=None, help="model name (default: the architecture)")
    t.add_argument("--threshold", type=float, default=0.5)
    t.add_argument("--resume", action="store_true", help="continue from WORKDIR/NAME/last.pt")
    t.add_argument("--init", type=Path, default=None,
                   help="warm start: the weights of an earlier run's checkpoint (best.pt)")
    t.set_defaults(func=cmd_train)
    e = sub.add_parser("evaluate", help="peak metrics and inference cost on a dataset")
    e.add_argument("models", nargs="+", help="ONNX paths or shipped names (nominal, medium, small)")
    e.add_argument("--dataset", type=Path, required=True)
    e.add_argument("--max-events", type=int, default=None)
    e.add_argument("--threads", type=int, nargs="+", default=[2, 1],
                   help="onnxruntime threads; the metrics come from the first")
    e.add_argument("--threshold", type=float, default=None, help="working point (default: the card's)")
    e.add_argument("--scan", type=float, nargs="*", default=[],
                   help="also report the filtering metrics at these thresholds")
    e.add_argument("--detector", default="odd")
    e.add_argument("--timing-events", type=int, default=None,
                   help="events timed for the thread counts after the first (default all)")
    e.add_argument("-o", "--output", type=Path, default=None)
    e.add_argument("-q", "--quiet", action="store_true")
    e.set_defaults(func=cmd_evaluate)
    wp = sub.add_parser("working-point", help="choose the card's threshold on a validation dataset")
    wp.add_argument("model", help="ONNX path or shipped name")
    wp.add_argument("--dataset", type=Path, nargs="+", required=True,
                    help="validation chain outputs (independent of training and test samples)")
    wp.add_argument("--max-loss", type=float, default=0.01,
                    help="technical efficiency the filter may lose against peak finding (default 0.01)")
    wp.add_argument("--max-seed-loss", type=float, default=0.001,
                    help="pure-seed efficiency the filter may lose against the peaks with a seed "
                         "(default 0.001: what the CKF can find)")
    wp.add_argument("--max-fake-rate", type=float, default=None,
                    help="instead: the lowest threshold whose fake rate after filtering is at most this "
                         "(e.g. 0.05), within --max-loss of peak finding")
    wp.add_argument("--step", type=float, default=0.02, help="threshold grid step (default 0.02)")
    wp.add_argument("--max-events", type=int, default=None)
    wp.add_argument("--detector", default="odd")
    wp.add_argument("--write", action="store_true", help="write the threshold into the model card")
    wp.add_argument("--test-windows", type=Path, default=None,
                    help="with --write: redo the card's confusion matrix and ROC plot at the threshold")
    wp.add_argument("-q", "--quiet", action="store_true")
    wp.set_defaults(func=cmd_working_point)
    s = sub.add_parser("search", help="optuna search maximizing validation AUC (small budget)")
    add_train_options(s)
    s.add_argument("--trials", type=int, default=6)
    s.add_argument("--timeout-minutes", type=float, default=30.0)
    s.set_defaults(func=cmd_search)
    return ap


#: the commands that train, and so need the train extra (torch, onnx)
TORCH_COMMANDS = ("train", "search")


def main(argv=None) -> int:
    from acts_hough.extras import MissingExtra, require

    args = build_parser().parse_args(argv)
    try:
        if args.command in TORCH_COMMANDS:
            require("torch", f"train_cnn.py {args.command}")
            require("onnx", f"train_cnn.py {args.command}")
        return args.func(args)
    except MissingExtra as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except ValueError as exc:  # a bad checkpoint, windows file or option value
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
