"""Optional dependencies: which extra brings each, and a clear error when it is missing.

The core install (``pip install acts-hough``) runs the seeder, the ACTS chain,
``process``, ``show`` and ``report``. The extras add training (torch, onnx), the
hyper-parameter search (optuna), Dask clusters and the HEP plot style. A module
that cannot work without an optional package imports it with ``require`` (as
uproot's ``uproot.extras`` does), so that its absence names the extra to install.
"""

from __future__ import annotations

import importlib

#: import name -> the extra of pyproject.toml that installs it
EXTRA_OF = {
    "torch": "train",
    "onnx": "train",
    "optuna": "search",
    "dask": "dask",
    "distributed": "dask",
    "dask_jobqueue": "dask",
    "mplhep": "report",
}


class MissingExtra(ImportError):
    """An optional package is not installed; the message says which extra brings it."""


def install_hint(module: str) -> str:
    extra = EXTRA_OF[module]
    hint = f"pip install 'acts-hough[{extra}]'"
    if module == "torch":
        # the default torch wheel pulls several GB of CUDA packages
        hint = ("pip install torch --index-url https://download.pytorch.org/whl/cpu "
                f"(the CPU build), then {hint}")
    return hint


def require(module: str, what: str):
    """Import ``module`` or raise MissingExtra naming ``what`` needs it and how to get it."""
    top = module.split(".")[0]
    if top not in EXTRA_OF:  # a package no extra brings: say so now, not when it is missing
        raise ValueError(f"{top} is not an optional dependency (acts_hough.extras.EXTRA_OF)")
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        if getattr(exc, "name", top) not in (top, module):
            raise  # the package is there but something it imports is broken
        raise MissingExtra(f"{what} needs {top}: {install_hint(top)}") from exc
