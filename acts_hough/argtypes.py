"""argparse types of the command lines: numbers with their bounds, clear messages."""

from __future__ import annotations

import argparse
import math
from pathlib import Path


def _number(kind, low: float, what: str, high: float | None = None):
    def parse(s: str):
        try:
            v = kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {'an integer' if kind is int else 'a number'}, "
                                             f"got {s!r}") from None
        if not (v >= low and math.isfinite(v)):
            raise argparse.ArgumentTypeError(f"must be {what}, got {s}")
        if high is not None and v > high:
            raise argparse.ArgumentTypeError(f"must be at most {high}, got {s}")
        return v

    return parse


positive_int = _number(int, 1, "at least 1")
non_negative_int = _number(int, 0, ">= 0")
non_negative_float = _number(float, 0.0, "a finite number >= 0")
#: any finite number (a range's end: NaN and inf make an empty or unbounded range)
finite_float = _number(float, -math.inf, "a finite number")


def pool_size(s: str) -> int:
    """Threads or worker processes of a pool: 1 to the engine's MAX_THREADS (256)."""
    from acts_hough.hough.classifier import MAX_THREADS  # the engine's bound; numba only when asked

    return _number(int, 1, "at least 1", MAX_THREADS)(s)


def positive_float(s: str) -> float:
    """A finite number > 0 (a magnetic field, a scale)."""
    v = non_negative_float(s)
    if v == 0.0:
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {s}")
    return v


def named_folder(s: str) -> tuple[str, Path]:
    """``NAME=FOLDER``: a dataset folder and the name it goes by."""
    if "=" not in s:
        raise argparse.ArgumentTypeError(f"expected NAME=DATASET_FOLDER, got {s!r}")
    k, v = s.split("=", 1)
    return k, Path(v)
