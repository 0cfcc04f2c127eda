"""The summary of a chain run (summary.json) and its ROOT histograms, in one place:
from what :func:`acts_hough.acts.chain.addFullChain` made (the branches' ACTS
performance writers, the run record of the Hough seeder and the collector) and the
Sequencer's timing.csv.
"""

from __future__ import annotations

import logging
from pathlib import Path

from acts_hough import histograms as H
from acts_hough.acts import outputs, vertexing
from acts_hough.acts.simulation import particle_hypothesis_name
from acts_hough.seeder_config import config_dict

log = logging.getLogger("full_chain_odd")


def vertexing_results(run, timing) -> dict:
    """{branch: (its summary's vertexing block, (passed, total) per
    acts_hough.acts.vertexing.HS_TRACK_BINS bin)} of the branches with vertexing: the
    vertices' CSV files read once, for the summary and for performance.root."""
    truth = _truth_vertices(run)
    out = {}
    for i, (name, branch) in enumerate(run.branches.items()):
        if branch.vertices is not None:
            t = outputs.nth_time(timing, "Algorithm:AdaptiveMultiVertexFinder", i)
            out[name] = vertexing.vertexing_figures(branch.vertices, branch.spec.prefix, truth, t)
    return out


def build_summary(run, timing, wall_s: float, seed: int, threads: int, settings=(), vertices=None) -> dict:
    """summary.json of ``run`` (an ``acts_hough.acts.chain.ChainRun``); ``timing``: the
    rows of :func:`acts_hough.timing.read_timing`; ``settings``: the --set strings;
    ``vertices``: :func:`vertexing_results` (None: computed here). ``hough_config`` is
    the HoughConfig the Hough seeder ran with, in full (None without one)."""
    setup, gen, n = run.setup, run.generation, run.events
    collected = run.record.collected().values()
    n_selected = [c.n_selected for c in collected if c.n_selected is not None]
    ambiguity = None if run.ambiguity is None else dict(run.ambiguity._asdict())
    summary = {
        "detector": setup.name,
        "detector_requested": setup.requested,
        "detector_note": setup.note,
        "events": n,
        "sample": run.generated.label,
        "gun_species": None if gen.ttbar else list(gen.gunSpecies),
        "particle_hypothesis": "muon" if gen.ttbar else particle_hypothesis_name(gen.gunSpecies, gen.pileup),
        "ambiguity_resolution": ambiguity,
        "seed": seed,
        "threads": threads,
        "field_T": setup.bfieldT,
        "digitization": setup.digitization,
        "hough_settings": list(settings),
        "hough_config": None if run.record.seeder is None else config_dict(run.record.seeder.config),
        "generated_files": {k: Path(v).name for k, v in run.generated.files.items()},
        "generation_s": run.generation_s,
        "wall_time_s": wall_s,
        "selected_particles_per_event": sum(n_selected) / max(len(n_selected), 1),
        "seeders": {},
    }
    seen = []  # the seeding algorithms so far: a branch's is its n-th one in timing.csv
    vertices = vertexing_results(run, timing) if vertices is None else vertices
    for i, (name, branch) in enumerate(run.branches.items()):
        hough = run.record if name == H.HOUGH else None
        algorithm = branch.spec.seeder.algorithm_name
        entry = summary["seeders"][name] = _seeder_entry(branch, i, seen.count(algorithm), n, timing, ambiguity,
                                                         hough)
        seen.append(algorithm)
        if name in vertices:
            entry["vertexing"] = vertices[name][0]
        elif run.vertexing_skipped is not None:
            entry["vertexing"] = {"skipped": run.vertexing_skipped}
    for name, why in getattr(run, "failed", {}).items():
        summary["seeders"][name] = {"error": why}
    return summary


def _truth_vertices(run) -> dict:
    """{event: truth vertices} the collector kept."""
    return {e: c.truth_vertices for e, c in run.record.collected().items() if c.truth_vertices is not None}


def _figures(stats: dict, n: int, tracks_key: str) -> dict:
    out = outputs.writer_figures(stats)
    out[tracks_key] = stats.get("nTotalTracks", 0) / n
    return out


def _seeder_entry(branch, i: int, same: int, n: int, timing, ambiguity, hough=None) -> dict:
    """The figures of a branch, the ``i``-th of the run and the ``same``-th with its
    seeding algorithm (their places in timing.csv); ``hough``: the run record of the
    Hough seeder's branch."""
    stats = {label: w.stats() for label, w in branch.writers.items()}
    seeding = _figures(stats[H.SEED], n, "seeds_per_event")
    # seeds matched to no particle (ACTS's seed matching: all points one particle's)
    seeding["fake_seeds_per_event"] = stats[H.SEED].get("nTotalTracks", 0) * (seeding["fake_ratio"] or 0.0) / n
    seeding["time_per_event_s"] = outputs.nth_time(timing, f"Algorithm:{branch.spec.seeder.algorithm_name}", same)
    seeding["param_estimation_time_per_event_s"] = outputs.nth_time(
        timing, "Algorithm:TrackParamsEstimationAlgorithm", i
    )
    tracking = _figures(stats[H.TRACK], n, "tracks_per_event")
    tracking["time_per_event_s"] = outputs.nth_time(timing, "Algorithm:TrackFindingAlgorithm", i)
    entry = {"seeder": branch.spec.seeder.value, "seeding": seeding, "tracking": tracking}
    if branch.spec.triplet_config is not None:
        entry["config"] = branch.spec.triplet_config
    if H.RESOLVED in stats:
        resolved = _figures(stats[H.RESOLVED], n, "tracks_per_event")
        resolved["time_per_event_s"] = outputs.nth_time(timing, "Algorithm:GreedyAmbiguityResolutionAlgorithm", i)
        resolved["config"] = ambiguity
        entry["resolved"] = resolved
    if H.HARD_SCATTER in stats:  # the tracks' figures on the hard scatter's particles alone
        hs = stats[H.HARD_SCATTER]
        eff, m = hs.get("efficiencyParticles"), hs.get("nTotalParticles", 0)
        entry["hard_scatter"] = {
            "efficiency": eff, "efficiency_error": outputs.efficiency_error(eff, m),
            "particles_per_event": m / n, "duplicate_ratio": hs.get("duplicateRatioParticles"),
            "tracks": "resolved" if H.RESOLVED in stats else "tracking",
        }
    if hough is not None:
        _add_hough(entry, hough, n)
    entry["acts_writer_stats"] = {"seeding": stats[H.SEED], "tracking": stats[H.TRACK]}
    if H.RESOLVED in stats:
        entry["acts_writer_stats"]["resolved"] = stats[H.RESOLVED]
    return entry


def _add_hough(entry: dict, record, n: int) -> None:
    """The Hough seeder's own figures: from the run record (its classifier: the model
    file the engine loaded, None without one)."""
    model = record.seeder.config.classifier.model
    recs = record.seeding()
    collected = record.collected().values()
    if record.seeder.network is not None and not record.seeder.network["runs"]:
        model = None  # configured, but not trained on this detector or field
    entry["seeding"]["seeds_written_per_event"] = sum(r.n_seeds for r in recs) / n
    entry["engine"] = {
        "space_points_per_event": sum(r.n_space_points for r in recs) / n,
        "conversion_s_per_event": sum(r.convert_s for r in recs) / n,
        "truth_association_s_per_event": sum(c.truth_s for c in collected) / n,
        "container_write_s_per_event": sum(r.write_s for r in recs) / n,
        "stage_s_per_event": {
            k: sum(r.timings.get(k, 0.0) for r in recs) / n for k in recs[0].timings
        } if recs else {},
        "classifier": model,
        "classifier_threshold": record.seeder.classifier_threshold,
        "classify": record.seeder.classify if model else None,
        "network": record.seeder.network,
        "detector": {"profile": record.seeder.profile.name, "layers_fingerprint": record.seeder.profile.fingerprint},
    }
    entry["peaks"] = outputs.peak_summary(record.peak_performance())


def histograms(run, vertices=None) -> dict:
    """{path: RootHist} of performance.root: the branches' writers, the Hough peaks and
    the hard-scatter vertex efficiency (``vertices``: :func:`vertexing_results`; None:
    no vertexing histograms)."""
    perf = run.record.peak_performance()
    peaks = None
    if H.HOUGH in run.branches and perf:
        from acts_hough.hough.metrics import PeakPerformance

        peaks = {stage: PeakPerformance.concatenate(v[stage] for v in perf.values())
                 for stage in (H.FINDING, H.FILTERING)}
    out = outputs.root_histograms({name: b.writers for name, b in run.branches.items()}, peaks)
    for name, (_, (passed, total)) in (vertices or {}).items():
        outputs.add_ratio(out, H.vertexing_histogram(name), passed, total, vertexing.HS_TRACK_BINS,
                          f"{name} hard-scatter vertices", "selected hard-scatter particles")
    return out


ALGORITHM_LABELS = {"triplet": "GridTriplet", "orthogonal": "OrthogonalTriplet"}


def log_table(summary: dict) -> None:
    """One line per seeder: seeds, efficiencies, fake and duplicate ratios, times."""
    for name, e in summary["seeders"].items():
        if "error" in e:
            log.warning("%s: not run (%s)", name, e["error"])
            continue
        sd, tr = e["seeding"], e["tracking"]
        label = name
        if name == "hough":
            model = e.get("engine", {}).get("classifier")
            label = f"hough (CNN {Path(model).stem}, threshold {e['engine']['classifier_threshold']:.3g})" \
                if model else "hough (no CNN)"
        elif "config" in e:
            label = f"{name} ({ALGORITHM_LABELS.get(e.get('seeder'), e.get('seeder'))}, {e['config']})"
        row = (
            f"{label}: seeds/ev {sd['seeds_per_event']:.1f}  seed eff {_f(sd['efficiency'])}  "
            f"seed t/ev {format_duration(sd['time_per_event_s'])} | track eff {_f(tr['efficiency'])}  "
            f"fake {_f(tr['fake_ratio'])}  dup {_f(tr['duplicate_ratio'])}  "
            f"CKF t/ev {format_duration(tr['time_per_event_s'])}"
        )
        if "resolved" in e:
            rs = e["resolved"]
            row += (f" | resolved eff {_f(rs['efficiency'])}  fake {_f(rs['fake_ratio'])}  "
                    f"dup {_f(rs['duplicate_ratio'])}  tracks/ev {rs['tracks_per_event']:.1f}")
        log.info(row)


def _f(x):
    return "n/a" if x is None else f"{x:.3f}"


def format_duration(seconds) -> str:
    """A time in the unit that shows it: 1.23 s, 45.6 ms, 789 us (never 0.000 s)."""
    if seconds is None or seconds != seconds:
        return "n/a"
    if seconds >= 1.0:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds * 1e6:.0f} us"
