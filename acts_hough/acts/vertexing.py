"""Vertexing of a branch's tracks, as ACTS's ``full_chain_odd.py`` adds it: the
adaptive multi-vertex finder (AMVF, Gaussian seeder) on the resolved tracks, the
vertices written per event as CSV, and the hard-scatter figures from the truth the
collector keeps (the hard scatter is the generation's first vertex)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import acts
import acts.examples
import numpy as np

from acts_hough.acts.outputs import efficiency_error

#: a hard-scatter vertex is found when a reconstructed vertex lies this close in z,
#: or within this many of its z errors
HS_MATCH_MM, HS_MATCH_SIGMAS = 1.0, 3.0
#: bins of the hard-scatter efficiency vs its selected particles
HS_TRACK_BINS = np.array([0, 5, 10, 20, 40, 80, 160, 400], dtype=float)


def addVertexing(s: acts.examples.Sequencer, setup, prefix: str, tracks: str, outputDir, logLevel=None) -> Path:
    """AMVF on ``tracks`` (``PREFIXvertices``), written to ``outputDir/vertices`` as
    ``event*-PREFIXvertices.csv``; returns that folder."""
    level = acts.examples.defaultLogging(s, logLevel)()
    params = acts.examples.TracksToParameters(level=level, inputTracks=tracks,
                                              outputTrackParameters=f"{prefix}vertexing_parameters")
    s.addAlgorithm(params)
    finder = acts.examples.AdaptiveMultiVertexFinderAlgorithm(
        level=level,
        inputTrackParameters=params.config.outputTrackParameters,
        inputTruthParticles="particles_selected",
        inputTruthVertices="vertices_truth",
        outputProtoVertices=f"{prefix}protovertices",
        outputVertices=f"{prefix}vertices",
        bField=setup.field,
        seedFinder=acts.examples.VertexSeedFinder.GaussianSeeder,
    )
    s.addAlgorithm(finder)
    folder = Path(outputDir) / "vertices"
    folder.mkdir(parents=True, exist_ok=True)
    s.addWriter(acts.examples.CsvVertexWriter(
        acts.examples.CsvVertexWriter.Config(inputVertices=finder.config.outputVertices, outputDir=str(folder),
                                             outputStem=f"{prefix}vertices"),
        level,
    ))
    return folder


def truth_vertices(particle_id: np.ndarray, vz: np.ndarray, primary: np.ndarray, selected: np.ndarray) -> dict:
    """One event's truth: the hard-scatter vertex's z (its primary particles' median),
    its selected particles, and the primary vertices with a selected particle."""
    pv = (np.asarray(particle_id, np.uint64) >> np.uint64(48)).astype(np.int64)
    hs = (pv == 1) & np.asarray(primary, bool)
    return {"hs_z_mm": float(np.median(vz[hs])) if hs.any() else None,
            "hs_selected": int(((pv == 1) & selected).sum()),
            "vertices": int(len(np.unique(pv[selected])))}


def read_vertices(folder: Path, prefix: str, event: int) -> tuple[np.ndarray, np.ndarray]:
    """(z, z error) in mm of an event's reconstructed vertices (empty when none was written)."""
    path = Path(folder) / f"event{event:09d}-{prefix}vertices.csv"
    if not path.is_file():
        return np.zeros(0), np.zeros(0)
    with path.open() as f:
        rows = list(csv.DictReader(f))
    z = np.array([float(r["z"]) for r in rows])
    err = np.array([math.sqrt(max(float(r.get("covZZ", r.get("cov_zz", 0.0)) or 0.0), 0.0)) for r in rows])
    return z, err


def vertexing_figures(folder: Path, prefix: str, truth: dict, time_per_event_s) -> tuple[dict, tuple]:
    """The branch's ``vertexing`` block of summary.json from its vertices and the truth
    ({event: truth_vertices}); and (passed, total) per HS_TRACK_BINS bin."""
    found, total, dz, n_reco, n_true, with_errors = 0, 0, [], [], [], False
    passed_bins = np.zeros(len(HS_TRACK_BINS) - 1)
    total_bins = np.zeros(len(HS_TRACK_BINS) - 1)
    for event, t in sorted(truth.items()):
        z, err = read_vertices(folder, prefix, event)
        with_errors |= bool(np.any(err > 0))
        n_reco.append(len(z))
        n_true.append(t["vertices"])
        if t["hs_z_mm"] is None:
            continue
        total += 1
        k = min(max(np.searchsorted(HS_TRACK_BINS, t["hs_selected"], side="right") - 1, 0), len(total_bins) - 1)
        total_bins[k] += 1
        if len(z) == 0:
            continue
        d = z - t["hs_z_mm"]
        near = int(np.argmin(np.abs(d)))
        if abs(d[near]) <= max(HS_MATCH_MM, HS_MATCH_SIGMAS * err[near]):
            found += 1
            passed_bins[k] += 1
            dz.append(d[near])
    eff = found / total if total else None
    block = {
        "hard_scatter_efficiency": eff,
        "hard_scatter_efficiency_error": efficiency_error(eff, total),
        "hard_scatter_events": total,
        "z_resolution_mm": float(np.std(dz)) if len(dz) > 1 else None,
        "z_bias_mm": float(np.mean(dz)) if dz else None,
        "reco_vertices_per_event": float(np.mean(n_reco)) if n_reco else None,
        "truth_vertices_per_event": float(np.mean(n_true)) if n_true else None,
        "time_per_event_s": time_per_event_s,
        # pyacts 48.1's CsvVertexWriter writes x, y, z, t and no covariance: then 1 mm alone
        "match": f"|dz| <= max({HS_MATCH_MM:g} mm, {HS_MATCH_SIGMAS:g} sigma_z)" if with_errors
        else f"|dz| <= {HS_MATCH_MM:g} mm (the vertices' CSV has no z error)",
    }
    return block, (passed_bins, total_bins)
