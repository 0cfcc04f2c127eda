"""The summary of a chain run (summary.json) and its ROOT histograms, in one place:
from what :func:`acts_hough.acts.chain.addFullChain` made (the branches' ACTS
performance writers, the run record of the Hough seeder and the collector) and the
Sequencer's timing.csv.
"""

from __future__ import annotations

import logging
from pathlib import Path

from acts_hough import histograms as H
from acts_hough.acts import outputs
from acts_hough.acts.simulation import particle_hypothesis_name
from acts_hough.seeder_config import config_dict

log = logging.getLogger("full_chain_odd")


def build_summary(run, timing, wall_s: float, seed: int, threads: int, settings=()) -> dict:
    """summary.json of ``run`` (an ``acts_hough.acts.chain.ChainRun``); ``timing``: the
    rows of :func:`acts_hough.timing.read_timing`; ``settings``: the --set strings.
    ``hough_config`` is the HoughConfig the Hough seeder ran with, in full (None
    without one)."""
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
        "particle_hypothesis": "muon" if gen.ttbar else particle_hypothesis_name(gen.gunSpecies),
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
    for i, (name, branch) in enumerate(run.branches.items()):
        hough = run.record if name == H.HOUGH else None
        summary["seeders"][name] = _seeder_entry(branch, i, n, timing, ambiguity, hough)
    return summary


def _figures(stats: dict, n: int, tracks_key: str) -> dict:
    out = outputs.writer_figures(stats)
    out[tracks_key] = stats.get("nTotalTracks", 0) / n
    return out


def _seeder_entry(branch, i: int, n: int, timing, ambiguity, hough=None) -> dict:
    """The figures of a branch, the ``i``-th of the run (its place in timing.csv);
    ``hough``: the run record of the Hough seeder's branch."""
    stats = {label: w.stats() for label, w in branch.writers.items()}
    seeding = _figures(stats[H.SEED], n, "seeds_per_event")
    # seeds matched to no particle (ACTS's seed matching: all points one particle's)
    seeding["fake_seeds_per_event"] = stats[H.SEED].get("nTotalTracks", 0) * (seeding["fake_ratio"] or 0.0) / n
    seeding["time_per_event_s"] = outputs.nth_time(timing, f"Algorithm:{branch.seeder.algorithm_name}", 0)
    seeding["param_estimation_time_per_event_s"] = outputs.nth_time(
        timing, "Algorithm:TrackParamsEstimationAlgorithm", i
    )
    tracking = _figures(stats[H.TRACK], n, "tracks_per_event")
    tracking["time_per_event_s"] = outputs.nth_time(timing, "Algorithm:TrackFindingAlgorithm", i)
    entry = {"seeding": seeding, "tracking": tracking}
    if H.RESOLVED in stats:
        resolved = _figures(stats[H.RESOLVED], n, "tracks_per_event")
        resolved["time_per_event_s"] = outputs.nth_time(timing, "Algorithm:GreedyAmbiguityResolutionAlgorithm", i)
        resolved["config"] = ambiguity
        entry["resolved"] = resolved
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
    }
    entry["peaks"] = outputs.peak_summary(record.peak_performance())


def histograms(run) -> dict:
    """{path: RootHist} of performance.root: the branches' writers and the Hough peaks."""
    perf = run.record.peak_performance()
    peaks = None
    if H.HOUGH in run.branches and perf:
        from acts_hough.hough.metrics import PeakPerformance

        peaks = {stage: PeakPerformance.concatenate(v[stage] for v in perf.values())
                 for stage in (H.FINDING, H.FILTERING)}
    return outputs.root_histograms({name: b.writers for name, b in run.branches.items()}, peaks)


def log_table(summary: dict) -> None:
    """One line per seeder: seeds, efficiencies, fake and duplicate ratios, times."""
    for name, e in summary["seeders"].items():
        sd, tr = e["seeding"], e["tracking"]
        label = name
        if name == "hough":
            model = e.get("engine", {}).get("classifier")
            label = f"hough (CNN {Path(model).stem}, threshold {e['engine']['classifier_threshold']:.3g})" \
                if model else "hough (no CNN)"
        elif name == "triplet":
            label = "triplet (GridTriplet)"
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
