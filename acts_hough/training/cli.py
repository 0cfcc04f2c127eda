"""``acts-hough train`` (``scripts/train_cnn.py``): windows from datasets, training + export, evaluation, search.

    acts-hough train windows -o out/cnn/windows_train.npz \\
        ttbar_pu200=out/cnn/train_ttbar muon_pu200=out/cnn/train_mu
    acts-hough train train --arch nominal --windows out/cnn/windows_train.npz \\
        --test-windows out/cnn/windows_test.npz --models models --workdir out/cnn/runs
    acts-hough train evaluate --dataset out/cnn/test_ttbar models/peak_cnn_*.onnx
    acts-hough train search --arch small --trials 8    # needs optuna

Each command is a function of a module of its own (``windows``, ``export``, ``evaluate``,
``working_point``, ``search``); this module holds the options and imports them when run.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from acts_hough.argtypes import named_folder
from acts_hough.cli_options import add_detector_option


def cmd_windows(args) -> int:
    from acts_hough.training.windows import write_windows

    s = write_windows(args.datasets, args.output, args.detector, args.max_events,
                      fake_fraction=args.fake_fraction, seed=args.seed, peaks=args.peaks)
    print(json.dumps(s, indent=2))
    return 0


def train_config(args):
    """The TrainConfig of the training options (add_train_options)."""
    from acts_hough.training.config import TrainConfig

    return TrainConfig(
        arch=args.arch, epochs=args.epochs, batch_size=args.batch_size, lr=args.lr,
        patience=args.patience, seed=args.seed, fake_fraction=args.fake_fraction,
        max_windows=args.max_windows, class_balance=args.class_balance, threads=args.threads,
        max_minutes=args.max_minutes, progress=not args.quiet, features=args.features, label=args.label,
        seed_purity=args.seed_purity,
    )


def cmd_train(args) -> int:
    from acts_hough.training.data import WindowSet
    from acts_hough.training.export import finish_model
    from acts_hough.training.train import train
    from acts_hough.training.windows import load_windows

    ws = load_windows(args.windows)
    test = WindowSet.load(args.test_windows) if args.test_windows else None
    cfg = train_config(args)
    name = args.name or args.arch
    workdir = Path(args.workdir) / name
    model, info = train(ws, cfg, workdir, resume=args.resume, init=args.init)
    finish_model(model, info, cfg, ws, test, Path(args.models), workdir, name, args.threshold,
                 windows_file=args.windows, test_windows_file=args.test_windows)
    return 0


def cmd_evaluate(args) -> int:
    """Peak metrics at finding and after filtering on a dataset, and the inference cost."""
    from acts_hough.training.evaluate import evaluate

    report = evaluate(args.models, args.dataset, detector=args.detector, threads=args.threads,
                      threshold=args.threshold, scan=args.scan, max_events=args.max_events,
                      timing_events=args.timing_events, progress=not args.quiet,
                      log=lambda name, out: print(json.dumps({name: out}, indent=1), flush=True))
    text = json.dumps(report, indent=2)
    print(text)
    if args.output:
        Path(args.output).parent.mkdir(parents=True, exist_ok=True)
        Path(args.output).write_text(text + "\n")
    return 0


def cmd_working_point(args) -> int:
    """Pick the card's threshold on a validation dataset (not the test sample)."""
    from acts_hough.hough.classifier import resolve_model
    from acts_hough.training.card import card_path
    from acts_hough.training.working_point import working_point, write_working_point

    path = resolve_model(args.model)
    wp = working_point(path, args.dataset, args.step, args.max_loss, args.max_seed_loss,
                       args.max_fake_rate, args.max_events, args.detector, not args.quiet)
    print(json.dumps(wp, indent=1))
    if args.write:
        write_working_point(path, wp, args.test_windows)
        print(f"wrote threshold {wp['threshold']:g} into {card_path(path)}")
    return 0


def cmd_search(args) -> int:
    from acts_hough.training.search import search
    from acts_hough.training.windows import load_windows

    ws = load_windows(args.windows)
    best = search(ws, train_config(args), n_trials=args.trials, workdir=Path(args.workdir),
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


def _add_windows(sub):
    w = sub.add_parser("windows", help="windows and labels of every peak of chain datasets")
    w.add_argument("datasets", nargs="+", type=named_folder, help="NAME=FOLDER (full_chain_odd.py output)")
    w.add_argument("-o", "--output", type=Path, required=True)
    w.add_argument("--max-events", type=int, default=None)
    add_detector_option(w, help="detector profile of the datasets (default odd)", default="odd")
    w.add_argument("--fake-fraction", type=float, default=1.0,
                   help="keep this fraction of the fake windows (their weight is 1/fraction)")
    w.add_argument("--seed", type=int, default=0)
    w.add_argument("--peaks", choices=("all", "seeded"), default="all",
                   help="windows of every peak (the paper) or of the peaks that give a seed (the cascade)")
    w.set_defaults(run_step=cmd_windows)


def _add_train(sub):
    t = sub.add_parser("train", help="train, export ONNX, write the card and plots")
    add_train_options(t)
    t.add_argument("--test-windows", type=Path, default=None)
    t.add_argument("--models", type=Path, default=Path("models"))
    t.add_argument("--name", default=None, help="model name (default: the architecture)")
    t.add_argument("--threshold", type=float, default=0.5)
    t.add_argument("--resume", action="store_true", help="continue from WORKDIR/NAME/last.pt")
    t.add_argument("--init", type=Path, default=None,
                   help="warm start: the weights of an earlier run's checkpoint (best.pt)")
    t.set_defaults(run_step=cmd_train)


def _add_evaluate(sub):
    e = sub.add_parser("evaluate", help="peak metrics and inference cost on a dataset")
    e.add_argument("models", nargs="+", help="ONNX paths or shipped names (nominal, medium, small)")
    e.add_argument("--dataset", type=Path, required=True)
    e.add_argument("--max-events", type=int, default=None)
    e.add_argument("--threads", type=int, nargs="+", default=[2, 1],
                   help="onnxruntime threads; the metrics come from the first")
    e.add_argument("--threshold", type=float, default=None, help="working point (default: the card's)")
    e.add_argument("--scan", type=float, nargs="*", default=[],
                   help="also report the filtering metrics at these thresholds")
    add_detector_option(e, help="detector profile of the dataset (default odd)", default="odd")
    e.add_argument("--timing-events", type=int, default=None,
                   help="events timed for the thread counts after the first (default all)")
    e.add_argument("-o", "--output", type=Path, default=None)
    e.add_argument("-q", "--quiet", action="store_true")
    e.set_defaults(run_step=cmd_evaluate)


def _add_working_point(sub):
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
    add_detector_option(wp, help="detector profile of the datasets (default odd)", default="odd")
    wp.add_argument("--write", action="store_true", help="write the threshold into the model card")
    wp.add_argument("--test-windows", type=Path, default=None,
                    help="with --write: redo the card's confusion matrix and ROC plot at the threshold")
    wp.add_argument("-q", "--quiet", action="store_true")
    wp.set_defaults(run_step=cmd_working_point)


def _add_search(sub):
    s = sub.add_parser("search", help="optuna search maximizing validation AUC (small budget)")
    add_train_options(s)
    s.add_argument("--trials", type=int, default=6)
    s.add_argument("--timeout-minutes", type=float, default=30.0)
    s.set_defaults(run_step=cmd_search)


def add_arguments(ap) -> None:
    """``acts-hough train`` (and scripts/train_cnn.py): its subcommands. Each step sets
    ``run_step``, not ``func``: a subparser's default would override the command's ``func``
    (this module's ``main``, with its extra checks and one-line errors)."""
    sub = ap.add_subparsers(dest="train_command", required=True, metavar="STEP")
    for add in (_add_windows, _add_train, _add_evaluate, _add_working_point, _add_search):
        add(sub)


#: the commands that train, and so need the train extra (torch, onnx)
TORCH_COMMANDS = ("train", "search")


def main(args) -> int:
    from acts_hough.extras import MissingExtra, require

    try:
        if args.train_command in TORCH_COMMANDS:
            require("torch", f"acts-hough train {args.train_command}")
            require("onnx", f"acts-hough train {args.train_command}")
        return args.run_step(args)
    except (MissingExtra, ValueError) as exc:  # ValueError: a bad checkpoint, windows file or option value
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except FileNotFoundError as exc:  # a windows, model or checkpoint file that is not there
        print(f"error: no such file: {exc.filename}", file=sys.stderr)
        return 2
