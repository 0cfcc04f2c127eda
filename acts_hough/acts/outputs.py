"""Outputs of the chains: summary.json, histograms (ROOT via uproot), Parquet dataset.

Everything is written atomically: a temporary file in the same folder, then
``os.replace``.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..atomic import atomic_output, write_json

__all__ = [
    "nth_time", "peak_summary", "read_timing", "root_histograms", "write_dataset", "write_json",
    "write_root", "writer_figures",
]

#: efficiency / fake / duplicate histograms exported from ACTS's writers (1D)
HIST_VARIABLES = ("eta", "pT", "phi", "LogPt")
PEAK_BINS = {
    "eta": np.linspace(-3.0, 3.0, 31),
    "pt": np.array([0.5, 1, 1.5, 2, 3, 4, 5, 7, 10, 15, 20, 30, 50, 100, 200.0]),
    "phi": np.linspace(-math.pi, math.pi, 33),
}


# ------------------------------------------------------------------------ timing


def read_timing(path) -> list[tuple[str, float]]:
    """(identifier, seconds per event) rows of the Sequencer's timing.csv, in order."""
    path = Path(path)
    if not path.is_file():
        return []
    with path.open() as f:
        return [(r["identifier"], float(r["time_perevent_s"])) for r in csv.DictReader(f)]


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
    from ..metrics import PeakPerformance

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


def root_histograms(writers: dict, peaks: dict | None = None) -> dict:
    """{path: (values, edges)} of the 1D efficiency, fake and duplicate histograms.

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
                if not any(name.endswith(f"_vs_{v}") for v in HIST_VARIABLES):
                    continue
                acc, tot = h.accepted, h.total
                if acc.rank != 1:
                    continue
                edges = _axis_edges(acc)
                a, t = np.asarray(acc.values()), np.asarray(tot.values())
                base = f"{branch}/{label}/{name}"
                out[base] = (_ratio(a, t), edges)
                out[f"{base}_passed"] = (a.astype(np.float64), edges)
                out[f"{base}_total"] = (t.astype(np.float64), edges)
    for stage, perf in (peaks or {}).items():
        for var, edges in PEAK_BINS.items():
            for kind, fn in (
                ("eff", perf.efficiency_vs),
                ("duplicate", perf.duplicate_vs),
            ):
                num, den = fn(var, edges)
                base = f"hough/peaks_{stage}/peak{kind}_vs_{var}"
                out[base] = (_ratio(num, den), edges)
                out[f"{base}_passed"] = (np.asarray(num, np.float64), edges)
                out[f"{base}_total"] = (np.asarray(den, np.float64), edges)
            if var in ("eta", "pt"):
                # average peaks per particle (particles with >= 1 peak): value = mean,
                # _passed = sum of peaks, _total = particles, _sumsq = sum of squares
                num, den = perf.peaks_per_particle_vs(var, edges)
                found = perf.particle_n_peaks > 0
                npk = np.asarray(perf.particle_n_peaks[found], np.float64)
                x = np.asarray(getattr(perf, f"particle_{var}")[found], np.float64)
                sumsq = np.histogram(x, bins=np.asarray(edges, float), weights=npk**2)[0]
                base = f"hough/peaks_{stage}/peaksperparticle_vs_{var}"
                out[base] = (_ratio(num, den), edges)
                out[f"{base}_passed"] = (np.asarray(num, np.float64), edges)
                out[f"{base}_total"] = (np.asarray(den, np.float64), edges)
                out[f"{base}_sumsq"] = (np.asarray(sumsq, np.float64), edges)
            if var in ("pt", "phi"):
                num, den = perf.fake_vs(var, edges)
                base = f"hough/peaks_{stage}/peakfake_vs_{var}"
                out[base] = (_ratio(num, den), edges)
                out[f"{base}_passed"] = (np.asarray(num, np.float64), edges)
                out[f"{base}_total"] = (np.asarray(den, np.float64), edges)
    return out


def write_root(path, histograms: dict) -> Path:
    import uproot

    path = Path(path)
    with atomic_output(path, suffix=".root") as tmp, uproot.recreate(tmp) as f:
        for name, (values, edges) in histograms.items():
            f[name] = (np.asarray(values, np.float64), np.asarray(edges, np.float64))
    return path


# ---------------------------------------------------------------------- Parquet


def write_dataset(folder, rows: dict) -> dict:
    """``particles.parquet`` and ``tracker_hits.parquet``, one row per event (list columns).

    ``rows``: {event: (particle columns dict, hit columns dict or None)}.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    folder = Path(folder)
    events = sorted(rows)
    written = {}
    for which, idx in (("particles", 0), ("tracker_hits", 1)):
        per_event = [rows[e][idx] for e in events]
        if not per_event or any(p is None for p in per_event):
            continue
        names = list(per_event[0])
        arrays = {"event_id": pa.array(events, type=pa.int64())}
        for n in names:
            arrays[n] = pa.array([np.asarray(p[n]) for p in per_event])
        table = pa.table(arrays)
        path = folder / f"{which}.parquet"
        with atomic_output(path) as tmp:
            pq.write_table(table, tmp)
        written[which] = str(path)
    return written
