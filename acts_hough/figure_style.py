"""The look of every figure of the package (the report's, ``acts-hough show``'s, the
training's) and how they are written: below both report and show, so that neither
imports the other for it."""

from __future__ import annotations

from pathlib import Path

_STYLE = None


def style() -> str:
    """Apply mplhep's ROOT-like style when mplhep is installed, else a clean matplotlib one."""
    global _STYLE
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    if _STYLE is None:
        try:
            import mplhep

            plt.style.use(mplhep.style.ROOT)
            _STYLE = "mplhep ROOT"
        except Exception:  # mplhep absent or broken: matplotlib only
            plt.style.use("default")
            _STYLE = "matplotlib"
        plt.rcParams.update({
            "figure.figsize": (7.0, 6.0),
            "font.size": 14,
            "axes.labelsize": 15,
            "legend.fontsize": 12,
            "legend.frameon": False,
            "xtick.direction": "in",
            "ytick.direction": "in",
            "xtick.top": True,
            "ytick.right": True,
            "xtick.minor.visible": True,
            "ytick.minor.visible": True,
            "savefig.dpi": 110,
        })
    return _STYLE


#: margins of a figure laid out by its maker (``save(..., tight=False)``), in figure fractions
FIXED_MARGINS = {"left": 0.135, "right": 0.975, "bottom": 0.095, "top": 0.975}


def save(fig, path, pdf: bool = True, tight: bool = True) -> Path:
    """``path``.png (and .pdf), each written atomically; the figure is closed.

    ``tight``: cropped to what is drawn (matplotlib's tight bounding box, a second
    layout pass per file); a figure of known layout passes False with FIXED_MARGINS
    applied, which takes a third less time (the report's two-panel plots)."""
    import matplotlib.pyplot as plt

    from acts_hough.atomic import atomic_output

    path = Path(path)
    for suffix in (".png", ".pdf") if pdf else (".png",):
        with atomic_output(path.with_suffix(suffix), suffix=suffix) as tmp:
            fig.savefig(tmp, bbox_inches="tight" if tight else None)
    plt.close(fig)
    return path.with_suffix(".png")
