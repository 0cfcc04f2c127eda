"""The option groups the commands share, defined once: ``--detector``, ``--bfield``,
``--model`` (with the classifier's ``--cnn-threshold``, ``--cnn-threads``,
``--classify``), ``--threads`` and ``--set``.

An option of the seeder that is not given is left out of the parsed arguments
(``argparse.SUPPRESS``), never None: None is a value (no network, for the model), and
acts_hough.seeder_config.named_options passes on only what was given, in the order of
precedence that module writes down.
"""

from __future__ import annotations

import argparse

from acts_hough.argtypes import pool_size, positive_float

NOT_GIVEN = argparse.SUPPRESS


def add_detector_option(ap, choices=None, help: str = "the detector's layer table (over the preset's)",
                        default=NOT_GIVEN):
    """``--detector``: one of ``choices`` (None: the layer tables the engine knows)."""
    if choices is None:
        import acts_hough.detectors  # noqa: F401 - registers the detectors' layer tables
        from acts_hough.hough.layers import PROFILES

        choices = sorted(PROFILES)
    ap.add_argument("--detector", choices=choices, default=default, help=help)


def add_bfield_option(ap, help: str = "solenoid field in T (over the preset's)", default=NOT_GIVEN):
    ap.add_argument("--bfield", type=positive_float, default=default, help=help)


def add_threads_option(ap, default=NOT_GIVEN):
    ap.add_argument("--threads", type=pool_size, default=default,
                    help="threads per event, slices in parallel (default 1)")


def add_model_options(ap, default: str = "the shipped default network", classifier: bool = False):
    """``--model``; with ``classifier``, also the working point, threads and the peaks it sees."""
    ap.add_argument("--model", default=NOT_GIVEN,
                    help=f"CNN peak filter: a shipped network (default, nominal, medium, small, fast), "
                         f"an .onnx path, or none (peak finding only); default: {default}")
    ap.add_argument("--force-model", action="store_const", const=True, default=NOT_GIVEN,
                    help="run the network even on a detector or field other than the one its card was "
                         "trained on (the same as --set classifier.force=true)")
    if not classifier:
        return
    ap.add_argument("--classify", choices=("auto", "all", "seeded"), default=NOT_GIVEN,
                    help="peaks the classifier sees: all (the paper), only those that gave a seed "
                         "(the cascade, a fraction of the inference cost) or auto (default): what the "
                         "model was trained on, from its card")
    ap.add_argument("--cnn-threshold", type=_threshold, default=NOT_GIVEN,
                    help="classifier working point on P(true) (default: the model card's)")
    ap.add_argument("--cnn-threads", type=pool_size, default=NOT_GIVEN,
                    help="onnxruntime threads of the classifier (default 1)")


def add_set_option(ap, help: str = "seeder option, e.g. peaks.threshold=6 or ridges.enabled=false "
                                   "(repeatable; over every other option)"):
    ap.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                    help=help)


def _threshold(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 <= value <= 1.0:  # also NaN
        raise argparse.ArgumentTypeError(f"must lie in [0, 1], got {text}")
    return value


def add_preset_option(ap):
    ap.add_argument("--preset", default=None, choices=("colliderml", "none"),
                    help="the data's format: colliderml (ODD ids, 3 T, the barrel long strips' z at "
                         "the strip centre) or none (HoughConfig() defaults, 2 T); default: what the "
                         "data say of themselves (a chain's dataset records its detector and field), "
                         "else colliderml")


def add_seeder_options(ap, threads: bool = True, model_default: str = "the shipped default network"):
    """The seeder's options of a command that reads events (process, show): detector
    profile, field, model, threads, --set."""
    add_detector_option(ap)
    add_bfield_option(ap)
    add_model_options(ap, default=model_default)
    if threads:
        add_threads_option(ap)
    add_set_option(ap)
