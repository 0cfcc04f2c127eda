"""How the report names things: axes, runs, the filtering stage, the Hough seeds."""

from __future__ import annotations

ETA_LABEL = r"Truth particle $\eta$"
PT_LABEL = r"Truth particle $p_T$ [GeV]"
PHI_LABEL = r"Peak $\phi$ [rad]"
PEAK_PT_LABEL = r"Peak $p_T = 1/|q/p_T|$ [GeV]"
SLICE_LABEL = r"$\eta$ slice (centre $\pm$ half-width)"

#: the "difference" of a filtering quantity in a run without a classifier
NO_CNN = "— (no CNN in this run)"


def variable_symbol(var: str) -> str:
    """The symbol of a histogram variable in a caption (η, φ, else p_T)."""
    return {"eta": "η", "phi": "φ"}.get(var, "p_T")


def run_info(run) -> str:
    """The two lines of text in a figure's corner: detector and sample."""
    if run.kind == "ttbar":
        s = r"$t\bar{t}$, $\langle\mu\rangle$ = " + f"{run.pileup:g}"
    elif run.kind == "muon":
        s = r"single $\mu$, $\langle\mu\rangle$ = " + f"{run.pileup:g}"
    else:
        s = run.sample
    return f"ODD (Python), Fatras, 2 T\n{s}, {run.events} events"


def filter_label(run) -> str:
    """The filtering stage of ``run``: its CNN, or none (the stage keeps every peak)."""
    return f"peak filtering (CNN: {run.model_label})" if run.has_filter else "peak filtering (no CNN: = finding)"


def no_cnn_suffix(run) -> str:
    """Appended to a filtering figure of a run without a classifier."""
    return "" if run.has_filter else " (no CNN)"


def hough_label(run) -> str:
    """The Hough seeds of ``run`` and its classifier."""
    return "Hough seeds" + (f" + CNN ({run.model_label})" if run.has_filter else " (no CNN)")
