"""Outputs of the chains: summary.json, histograms (ROOT via uproot), Parquet dataset.

Everything is written atomically: a temporary file in the same folder, then
``os.replace``.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from acts_hough import histograms as H
from acts_hough.atomic import atomic_output, write_json
from acts_hough.timing import branch_labels

__all__ = [
    "label_timing_branches", "nth_time", "peak_summary", "root_histograms", "write_json",
    "write_root", "writer_figures",
]

#: the bins of the peak histograms (their variables: histograms.PEAK_VARIABLES)
PEAK_BINS = {
    "eta": np.linspace(-3.0, 3.0, 31),
    "pt": np.array([0.5, 1, 1.5, 2, 3, 4, 5, 7, 10, 15, 20, 30, 50, 100, 200.0]),
    "phi": np.linspace(-math.pi, math.pi, 33),
}


# ------------------------------------------------------------------------ timing


def label_timing_branches(path, branches=None) -> None:
    """Add a ``branch`` column (common or the branch's name) to the Sequencer's timing.csv;
    ``branches``: (name, seeder) of the chain's branches in order (see branch_labels)."""
    path = Path(path)
    if not path.is_file():
        return
    with path.open() as f:
        reader = csv.DictReader(f)
        fields = list(reader.fieldnames or [])
        rows = list(reader)
    if "branch" in fields or not rows:
        return
    for r, branch in zip(rows, branch_labels([r["identifier"] for r in rows], branches), strict=True):
        r["branch"] = branch
    with atomic_output(path, suffix=".csv") as tmp, open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=[*fields, "branch"])
        writer.writeheader()
        writer.writerows(rows)


def nth_time(rows, identifier: str, n: int) -> float | None:
    """Seconds per event of the n-th (0-based) element with this identifier."""
    hits = [t for ident, t in rows if ident == identifier]
    return hits[n] if n < len(hits) else None


# ----------------------------------------------------------------------- summary


def writer_figures(stats: dict) -> dict:
    """Particle-level efficiency and track-level fake/duplicate ratios of an ACTS writer."""
    return {
        "efficiency": stats.get("efficiencyParticles"),
        "fake_ratio": stats.get("fakeRatioTracks"),
        "duplicate_ratio": stats.get("duplicateRatioTracks"),
    }


def peak_summary(perf_by_event: dict) -> dict:
    """The paper's peak metrics over all events, per stage."""
    from acts_hough.hough.metrics import PeakPerformance

    if not perf_by_event:
        return {}
    out = {}
    events = sorted(perf_by_event)
    for stage in ("finding", "filtering"):
        items = [perf_by_event[e][stage] for e in events]
        s = PeakPerformance.concatenate(items).summary()
        # per-event values (for uncertainties across events); added keys only
        per = [i.summary() for i in items]
        s["per_event"] = {
            "event": [int(e) for e in events],
            "peaks_by_slice": [[int(round(x)) for x in p["peaks_per_event_by_slice"]] for p in per],
            "true_peaks_by_slice": [
                [int(round(x)) for x in p["true_peaks_per_event_by_slice"]] for p in per
            ],
            "reconstructable_particles": [p["reconstructable_particles"] for p in per],
            "found_particles": [int((i.particle_n_peaks > 0).sum()) for i in items],
            "duplicate_particles": [int((i.particle_n_peaks > 1).sum()) for i in items],
        }
        out[stage] = s
    return out


# ------------------------------------------------------------------------ ROOT


def _axis_edges(h):
    return np.asarray(h.axis(0).edges, dtype=np.float64)


def _ratio(num, den):
    num = np.asarray(num, dtype=np.float64)
    den = np.asarray(den, dtype=np.float64)
    out = np.zeros_like(num)
    np.divide(num, den, out=out, where=den > 0)
    return out


@dataclass
class RootHist:
    """One 1D histogram of performance.root: values, edges, per-bin errors and titles.

    ``errors`` None means ROOT's default, sqrt(content) (the counts).
    """

    values: np.ndarray
    edges: np.ndarray
    title: str
    x_title: str
    y_title: str
    errors: np.ndarray | None = None


#: axis titles of the variables, in ROOT's TLatex
AXIS_TITLES = {"eta": "#eta", "pT": "p_{T} [GeV]", "pt": "p_{T} [GeV]", "phi": "#phi [rad]",
               "LogPt": "log_{10}(p_{T} / GeV)"}
#: the quantity of a histogram from its name's stem
QUANTITY_TITLES = {"eff": "efficiency", "fakeratio": "fake ratio", "fake": "fake rate",
                   "duplicationratio": "duplicate ratio", "duplicate": "duplicate rate",
                   "peaksperparticle": "peaks per particle"}


def _quantity(stem: str) -> str:
    s = stem.lower()
    for key in sorted(QUANTITY_TITLES, key=len, reverse=True):
        if key in s:
            return QUANTITY_TITLES[key]
    return stem


def efficiency_error(efficiency, n) -> float | None:
    """:func:`binomial_errors` of one efficiency of ``n`` (None without one)."""
    if efficiency is None or not n:
        return None
    return float(binomial_errors(efficiency * n, n))


def binomial_errors(passed, total) -> np.ndarray:
    """sqrt(e (1 - e) / n) per bin (0 where n = 0): the error of an efficiency, not
    sqrt(content); the ``_passed``/``_total`` pair beside it gives exact intervals."""
    e = _ratio(passed, total)
    n = np.asarray(total, dtype=np.float64)
    out = np.zeros_like(e)
    np.divide(e * (1.0 - e), n, out=out, where=n > 0)
    return np.sqrt(np.clip(out, 0.0, None))


def _ratio_family(out, base, num, den, edges, what, x_title, sumsq=None):
    """The ratio histogram and its _passed / _total (/ _sumsq) parts under ``base``."""
    num = np.asarray(num, np.float64)
    den = np.asarray(den, np.float64)
    quantity = _quantity(base.rsplit("/", 1)[-1].split("_vs_")[0])
    title = f"{what}: {quantity} vs {x_title}"
    if sumsq is None:
        errors = binomial_errors(num, den)
    else:  # a mean per particle: its standard error from the sum of squares
        mean = _ratio(num, den)
        var = np.zeros_like(mean)
        np.divide(np.asarray(sumsq, np.float64) - den * mean**2, den * (den - 1), out=var, where=den > 1)
        errors = np.sqrt(np.clip(var, 0.0, None))
    out[base] = RootHist(_ratio(num, den), edges, title, x_title, quantity, errors)
    out[H.part(base, H.PASSED)] = RootHist(num, edges, f"{title} (numerator)", x_title, "entries")
    out[H.part(base, H.TOTAL)] = RootHist(den, edges, f"{title} (denominator)", x_title, "entries")
    if sumsq is not None:
        out[H.part(base, H.SUMSQ)] = RootHist(np.asarray(sumsq, np.float64), edges,
                                              f"{title} (sum of squares)", x_title, "entries")


def add_ratio(out: dict, base: str, num, den, edges, what: str, x_title: str) -> None:
    """An efficiency histogram with its _passed / _total parts into ``out`` (the
    histograms of root_histograms)."""
    _ratio_family(out, base, num, den, np.asarray(edges, np.float64), what, x_title)


def root_histograms(writers: dict, peaks: dict | None = None) -> dict:
    """{path: RootHist} of the 1D efficiency, fake and duplicate histograms.

    ``writers``: {branch: {"seed": PythonPatternRecognitionPerformanceWriter, "track": ...}};
    ``peaks``: {stage: concatenated PeakPerformance} of the Hough seeder.
    """
    out = {}
    for branch, by_label in writers.items():
        for label, w in by_label.items():
            hists = w.histograms()
            for name, h in hists.items():
                if not hasattr(h, "accepted"):
                    continue
                var = next((v for v in H.WRITER_VARIABLES if name.endswith(f"_vs_{v}")), None)
                if var is None:
                    continue
                acc, tot = h.accepted, h.total
                if acc.rank != 1:
                    continue
                _ratio_family(out, H.writer_histogram(branch, label, name), acc.values(), tot.values(),
                              _axis_edges(acc), f"{branch} {label}s", AXIS_TITLES[var])
    for stage, perf in (peaks or {}).items():
        what = f"hough peaks ({stage})"
        for var, edges in PEAK_BINS.items():
            x_title = AXIS_TITLES[var]
            for quantity, fn in ((H.PEAK_EFFICIENCY, perf.efficiency_vs), (H.PEAK_DUPLICATE, perf.duplicate_vs)):
                if var in H.PEAK_VARIABLES[quantity]:
                    num, den = fn(var, edges)
                    _ratio_family(out, H.peak_histogram(stage, quantity, var), num, den, edges, what, x_title)
            if var in H.PEAK_VARIABLES[H.PEAKS_PER_PARTICLE]:
                # average peaks per particle (particles with >= 1 peak): value = mean,
                # _passed = sum of peaks, _total = particles, _sumsq = sum of squares
                num, den = perf.peaks_per_particle_vs(var, edges)
                found = perf.particle_n_peaks > 0
                npk = np.asarray(perf.particle_n_peaks[found], np.float64)
                x = np.asarray(getattr(perf, f"particle_{var}")[found], np.float64)
                sumsq = np.histogram(x, bins=np.asarray(edges, float), weights=npk**2)[0]
                _ratio_family(out, H.peak_histogram(stage, H.PEAKS_PER_PARTICLE, var), num, den, edges,
                              what, x_title, sumsq=sumsq)
            if var in H.PEAK_VARIABLES[H.PEAK_FAKE]:
                num, den = perf.fake_vs(var, edges)
                _ratio_family(out, H.peak_histogram(stage, H.PEAK_FAKE, var), num, den, edges, what, x_title)
    return out


def _to_th1d(name: str, h: RootHist):
    """A TH1D with titles, and the errors as its sum of squared weights."""
    import uproot.writing.identify as identify

    values = np.asarray(h.values, np.float64)
    edges = np.asarray(h.edges, np.float64)
    content = np.concatenate([[0.0], values, [0.0]])  # no under/overflow
    sumw2 = content.copy() if h.errors is None else np.concatenate([[0.0], np.asarray(h.errors) ** 2, [0.0]])
    centres = 0.5 * (edges[1:] + edges[:-1])
    uniform = np.allclose(np.diff(edges), edges[1] - edges[0])
    x_axis = identify.to_TAxis("xaxis", h.x_title, len(values), float(edges[0]), float(edges[-1]),
                               fXbins=np.array([], np.float64) if uniform else edges)
    y_axis = identify.to_TAxis("yaxis", h.y_title, 1, 0.0, 1.0)
    return identify.to_TH1x(
        fName=name, fTitle=h.title, data=content, fEntries=float(values.sum()) if h.errors is None else float(len(values)),
        fTsumw=float(values.sum()), fTsumw2=float(sumw2[1:-1].sum()),
        fTsumwx=float((values * centres).sum()), fTsumwx2=float((values * centres**2).sum()),
        fSumw2=sumw2, fXaxis=x_axis, fYaxis=y_axis,
    )


def write_root(path, histograms: dict) -> Path:
    import uproot

    path = Path(path)
    with atomic_output(path, suffix=".root") as tmp, uproot.recreate(tmp) as f:
        for name, h in histograms.items():
            f[name] = _to_th1d(name.rsplit("/", 1)[-1], h)
    return path

