"""The ``acts-hough`` command: chain, process, show, report, train, validate, demo.

One parser; each command is a module with ``add_arguments(parser)`` and ``main(args)``
(``COMMANDS``), the scripts call it (scripts/full_chain_odd.py is ``acts-hough chain``)."""

from __future__ import annotations

import argparse
import importlib
import sys

#: the commands: (name, module, help); each module has ``add_arguments(parser)`` and
#: ``main(args) -> int``, imported only when its command runs or its help is asked for
COMMANDS = (
    ("chain", "acts_hough.acts.fullchain",
     "the full ACTS chain on the ODD (generation to CKF, Hough and triplet seeding)"),
    ("process", "acts_hough.dataset.process", "seed ColliderML-style Parquet datasets: seeds, peaks and metrics"),
    ("show", "acts_hough.show.cli", "pictures of one event: the Hough plane of a slice with its "
                                    "peaks and the truth, r-z views of peaks, the CNN's windows"),
    ("report", "acts_hough.report.cli", "the paper's performance figures and tables from chain output folders"),
    ("train", "acts_hough.training.cli", "the CNN peak filter: windows, training, evaluation, working point"),
    ("validate", "acts_hough.acts.validate", "validate the ODD replica against the real ODD"),
    ("demo", "acts_hough.demo", "seed toy events (exact helices in the ODD layers) and print the peak metrics"),
)


def build_parser(argv=()) -> argparse.ArgumentParser:
    """The parser of every command; only the module of the command in ``argv`` is
    imported (the others' options are not needed to parse it)."""
    ap = argparse.ArgumentParser(prog="acts-hough", description="Hough-transform track seeding for ACTS")
    sub = ap.add_subparsers(dest="command", required=True, metavar="COMMAND")
    chosen = next((a for a in argv if not a.startswith("-")), None)
    for name, module, text in COMMANDS:
        parser = sub.add_parser(name, help=text, description=text)
        if chosen == name:
            command = importlib.import_module(module)
            parser.description = getattr(command, "DESCRIPTION", text)
            command.add_arguments(parser)
            parser.set_defaults(func=command.main)
    return ap


def main(argv=None) -> int:
    from acts_hough.extras import MissingExtra
    from acts_hough.signals import exit_code, forget_stops, take_stop_signals

    argv = sys.argv[1:] if argv is None else list(argv)
    command = argv[0] if argv else ""
    take_stop_signals()
    try:
        args = build_parser(argv).parse_args(argv)
        args.command_argv = argv[1:]  # the command's own options (the chain reruns a branch with them)
        return args.func(args)
    except MissingExtra as exc:
        print(f"acts-hough {command}: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as stop:  # one line, not a traceback (process writes its summary first)
        print(f"acts-hough {command}: interrupted ({stop.args[0] if stop.args else 'SIGINT'})", file=sys.stderr)
        return exit_code(stop)
    finally:
        forget_stops()


if __name__ == "__main__":
    sys.exit(main())
