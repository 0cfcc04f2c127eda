"""Optional hyper-parameter search (optuna's TPE sampler, in place of the paper's Keras
Tuner) maximizing the validation AUC of the compact architecture; small budget by default.

``pip install 'acts-hough[search]'`` first.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from acts_hough.extras import require
from acts_hough.training.config import TrainConfig
from acts_hough.training.data import WindowSet
from acts_hough.training.train import train


def search(ws: WindowSet, base: TrainConfig, n_trials: int = 6, workdir=Path("out/cnn/search"),
           timeout_minutes: float = 30.0) -> dict:
    optuna = require("optuna", "acts-hough train search")

    workdir = Path(workdir)
    per_trial = max(timeout_minutes / max(n_trials, 1), 0.5)

    def objective(trial):
        kwargs = {
            "base": trial.suggest_categorical("base", [8, 16, 32]),
            "kernels": (trial.suggest_categorical("first_kernel", [5, 7, 9]), 5, 3, 3, 3),
            "dropout_early": trial.suggest_float("dropout_early", 0.0, 0.3),
            "dense": trial.suggest_categorical("dense", [16, 32, 64]),
        }
        cfg = replace(base, arch="medium", lr=trial.suggest_float("lr", 3e-4, 3e-3, log=True),
                      max_minutes=per_trial, progress=False, arch_kwargs=kwargs)
        _, info = train(ws, cfg, workdir / f"trial_{trial.number}", log=lambda *_: None)
        trial.set_user_attr("parameters", info["parameters"])
        return info["val_auc"]

    study = optuna.create_study(direction="maximize",
                                sampler=optuna.samplers.TPESampler(seed=base.seed))
    study.optimize(objective, n_trials=n_trials, timeout=60 * timeout_minutes)
    best = {"value": study.best_value, "params": study.best_params,
            "parameters": study.best_trial.user_attrs.get("parameters"),
            "trials": [{"number": t.number, "value": t.value, "params": t.params}
                       for t in study.trials]}
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "best.json").write_text(json.dumps(best, indent=2) + "\n")
    return best
