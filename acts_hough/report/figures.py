"""HEP-style figures with ratio panels (PNG and PDF)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acts_hough.figure_style import FIXED_MARGINS, save, style
from acts_hough.report import stats

FINDING = {"color": "#1f4e9c", "marker": "o"}  # blue circles
FILTERING = {"color": "#c0282d", "marker": "s", "open": True}  # red (open) squares
THIRD = {"color": "#2a8a3a", "marker": "^", "open": True}  # green triangles
PALETTE = (FINDING, FILTERING, THIRD, {"color": "#7a3fa0", "marker": "v", "open": True},
           {"color": "#d48a00", "marker": "D", "open": True})

@dataclass
class Series:
    """One set of points: value per bin with asymmetric errors; counts for nested ratios."""

    label: str
    edges: np.ndarray
    y: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    passed: np.ndarray | None = None
    total: np.ndarray | None = None
    color: str = FINDING["color"]
    marker: str = FINDING["marker"]
    open: bool = False  # open markers (so a series drawn on top of another leaves it visible)

    @classmethod
    def efficiency(cls, label, hist, **kw) -> Series:
        y, lo, hi = stats.efficiency(hist.passed, hist.total)
        return cls(label, hist.edges, y, lo, hi, hist.passed, hist.total, **kw)

    @classmethod
    def mean(cls, label, hist, **kw) -> Series:
        m, e = stats.mean_and_error(hist.passed, hist.sumsq, hist.total)
        return cls(label, hist.edges, m, e, e, None, hist.total, **kw)


def _points(ax, s: Series, y, lo, hi, logx, **kw):
    edges = np.asarray(s.edges, float)
    x = np.sqrt(edges[1:] * edges[:-1]) if logx and np.all(edges > 0) else 0.5 * (edges[1:] + edges[:-1])
    ok = np.isfinite(y)
    xerr = np.vstack([x - edges[:-1], edges[1:] - x])[:, ok]
    face = "none" if s.open else s.color
    ax.errorbar(x[ok], y[ok], yerr=np.vstack([lo, hi])[:, ok], xerr=xerr, fmt=s.marker,
                color=s.color, markerfacecolor=face, markeredgewidth=1.4,
                markersize=8 if s.open else 6, elinewidth=1.2, capsize=0, linestyle="none",
                zorder=3 if s.open else 2, **kw)


def ratio_plot(path, series, *, xlabel, ylabel, ratio_label, logx=False, info="",
               ylim=None, ratio_ylim=None, nested=False, ref=0, hline=None, xlim=None, pdf=True):
    """Top: the series; bottom: each series / series[ref].

    ``nested``: the numerators of the other series are subsets of the reference's
    (filtering found particles among the finding ones), so the ratio is binomial
    (Clopper-Pearson on k_other / k_ref); otherwise errors are propagated as independent.
    Writes ``path``.png and (``pdf``) ``path``.pdf; returns the PNG path.
    """
    style()
    import matplotlib.pyplot as plt

    fig, (ax, rax) = plt.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": [3, 1], "hspace": 0.05},
                                  figsize=(7.0, 6.4))
    for s in series:
        _points(ax, s, s.y, s.lo, s.hi, logx, label=s.label)
    base = series[ref]
    if hline is not None:
        ax.axhline(hline, color="0.6", lw=1, ls=":")
    rax.axhline(1.0, color="0.5", lw=1, ls="--")
    rvals = []
    for i, s in enumerate(series):
        if i == ref:
            continue
        if nested and s.passed is not None and base.passed is not None:
            r, rlo, rhi = stats.nested_ratio(np.minimum(s.passed, base.passed), base.passed)
        else:
            r, rlo, rhi = stats.ratio(s.y, s.lo, s.hi, base.y, base.lo, base.hi)
        _points(rax, s, r, rlo, rhi, logx)
        ok = np.isfinite(r)
        with np.errstate(invalid="ignore"):  # empty bins: NaN, masked out
            rvals.append(np.concatenate([r[ok], (r - rlo)[ok & np.isfinite(rlo)], (r + rhi)[ok & np.isfinite(rhi)]]))
    if logx:
        ax.set_xscale("log")
    edges = np.asarray(base.edges, float)
    if xlim is None:
        has = np.zeros(len(edges) - 1, bool)
        for s in series:
            has |= np.isfinite(s.y)
        if has.any():
            xlim = (edges[:-1][has].min(), edges[1:][has].max())
    if xlim is not None:
        ax.set_xlim(*xlim)
    # y range: data plus head room for the legend and the sample text
    vals = np.concatenate([np.concatenate([(s.y - s.lo)[np.isfinite(s.y)], (s.y + s.hi)[np.isfinite(s.y)]])
                           for s in series] + [np.zeros(0)])
    if ylim is None and len(vals):
        lo, hi = float(np.nanmin(vals)), float(np.nanmax(vals))
        span = max(hi - lo, 0.02 * max(abs(hi), 1e-3), 1e-3)
        room = 0.45 if (lo >= 0 and hi <= 1.0) else 0.7  # head room for the legend and the text
        ylim = (max(lo - 0.1 * span, 0.0) if lo >= 0 else lo - 0.1 * span, hi + room * span)
    if ylim is not None:
        ax.set_ylim(*ylim)
    if ratio_ylim is None:
        rv = np.concatenate(rvals) if rvals else np.zeros(0)
        if len(rv):
            dev = max(float(np.nanmax(np.abs(rv - 1.0))), 0.02)
            dev = min(dev * 1.15, 1.0)
            ratio_ylim = (1 - dev, 1 + dev)
        else:
            ratio_ylim = (0.9, 1.1)
    rax.set_ylim(*ratio_ylim)
    ax.set_ylabel(ylabel, loc="top" if False else "center")
    rax.set_ylabel(ratio_label, fontsize=12)
    rax.set_xlabel(xlabel)
    ax.legend(loc="upper right")
    if info:
        ax.text(0.05, 0.95, info, transform=ax.transAxes, va="top", ha="left", fontsize=12)
    fig.subplots_adjust(**FIXED_MARGINS)  # known layout: no tight-bbox pass (most of the report's figures)
    return save(fig, path, pdf=pdf, tight=False)


def bar_chart(path, labels, groups, *, xlabel, title="", info="", log=False, pdf=True):
    """Horizontal bars: ``groups`` {name: values aligned with labels}, one colour each."""
    style()
    import matplotlib.pyplot as plt

    n = len(labels)
    k = max(len(groups), 1)
    fig, ax = plt.subplots(figsize=(8.5, 0.42 * n * max(1, k * 0.6) + 1.8))
    h = 0.8 / k
    y = np.arange(n)
    for j, (name, vals) in enumerate(groups.items()):
        vals = np.asarray([np.nan if v is None else v for v in vals], float)
        style_ = PALETTE[j % len(PALETTE)]
        ys = y + (j - (k - 1) / 2) * h
        ax.barh(ys, np.nan_to_num(vals), height=h, color=style_["color"], alpha=0.85, label=name)
        for yy, v in zip(ys, vals, strict=True):
            if np.isfinite(v):
                txt = f" {v * 1e3:.3g} ms" if v < 1 else f" {v:.3g} s"
                ax.text(v, yy, txt, va="center", ha="left", fontsize=9, color=style_["color"])
    ax.set_yticks(y)
    ax.set_yticklabels(labels, fontsize=11)
    ax.tick_params(axis="y", which="both", left=False, right=False, length=0)
    ax.invert_yaxis()
    if log:
        ax.set_xscale("log")
    finite = [v for vals in groups.values() for v in vals if v is not None and np.isfinite(v)]
    if finite and not log:
        ax.set_xlim(0, max(finite) * 1.15)
    ax.set_xlabel(xlabel)
    if title:
        ax.set_title(title, fontsize=13)
    if k > 1:
        ax.legend(loc="lower right")
    if info:
        ax.set_title(info, fontsize=11, loc="left")
    fig.tight_layout()
    return save(fig, path, pdf=pdf)


def pareto_plot(path, points, *, xlabel, ylabel, info="", pdf=True):
    """Efficiency against time, one labelled point per (label, time, value, error), the
    Pareto front (no other point both faster and more efficient) joined by a line."""
    style()
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter

    fig, ax = plt.subplots(figsize=(7.5, 5.6))
    pts = [(lab, float(x), float(y), float(e or 0.0)) for lab, x, y, e in points
           if x is not None and y is not None and x > 0]
    colours = plt.get_cmap("tab10")
    markers = "osv^Dph*<>"
    for j, (lab, x, y, e) in enumerate(pts):
        ax.errorbar([x], [y], yerr=[e], fmt=markers[j % len(markers)], color=colours(j % 10), markersize=8,
                    capsize=0, label=lab)
        ax.annotate(lab, (x, y), textcoords="offset points", xytext=(6, 4), fontsize=9, color=colours(j % 10))
    front = sorted((x, y) for _, x, y, _ in pts if not any(x2 <= x and y2 >= y and (x2, y2) != (x, y)
                                                            for _, x2, y2, _ in pts))
    if len(front) > 1:
        ax.plot(*zip(*front, strict=True), color="0.5", lw=1, ls="--", zorder=0, label="Pareto front")
    ax.set_xscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="lower left", fontsize=9)
    if info:
        ax.set_title(info, fontsize=11, loc="left")
    fig.tight_layout()
    return save(fig, path, pdf=pdf)

