"""``OUT/summary.json`` of a run: every shard of the inputs (also those done by earlier
runs) with the paper's metrics, the failed shards and events, the throughput; and its
lines on the terminal."""

from __future__ import annotations

import numpy as np

from acts_hough.dataset.options import FORMAT_VERSION
from acts_hough.dataset.outputs import STAGES, new_stats, read_perf, shard_paths
from acts_hough.hough.metrics import PeakPerformance
from acts_hough.seeder_config import config_dict, resolved


def summarize(shards, reports, out_dir, options, wall, n_workers, scheduler) -> dict:
    """The summary of the shards' reports ({name: report}; a shard without one failed)."""
    totals = new_stats()
    n_slices = options.config.slices.n_slices
    counts = {s: StageCounts(n_slices) for s in STAGES}
    any_truth = False
    new_events = 0
    worker_s = 0.0
    failed, failed_events, truth_warnings = [], [], []
    status = {"done": 0, "skipped": 0, "failed": 0}
    for sh in shards:
        rep = reports.get(sh.name, {"status": "failed", "name": sh.name, "file": sh.hits,
                                    "reason": "no report"})
        status[rep["status"]] += 1
        if rep["status"] == "failed":
            failed.append({"file": rep["file"], "reason": rep["reason"]})
            continue
        for k in totals:
            totals[k] += rep["stats"].get(k, 0)
        if n := rep["stats"].get("events_without_particles"):
            truth_warnings.append({
                "file": rep.get("particles_file"),
                "warning": f"{n} of the {rep['stats']['events']} events of {rep['file']} have no "
                           "particles here (their event ids are not in this file, or the hits have no "
                           "particle_id): no truth metrics for them"})
        failed_events += [{"file": rep["file"], **fe} for fe in rep.get("failed_events", [])]
        if rep["status"] == "done":
            new_events += rep["stats"]["events"]
            worker_s += rep["wall_s"]
        if rep["stats"]["truth_events"]:
            # is_done checked it against its checksum; it may only have gone since
            p = read_perf(shard_paths(out_dir, sh.name)["perf"])
            for s in STAGES:
                counts[s].add(p[s])
            any_truth = True
    metrics = {s: counts[s].summary() for s in STAGES} if any_truth else {}
    ev = max(totals["events"], 1)
    new_cpu_s = sum(reports[sh.name]["stats"].get("cpu_s", 0.0) for sh in shards
                    if reports.get(sh.name, {}).get("status") == "done")
    throughput = {
        "workers": n_workers,
        "scheduler": scheduler or "local process pool",
        "wall_s": wall,
        "events_processed_now": new_events,
        "events_per_s": new_events / wall if wall > 0 else None,
        "events_per_s_per_worker": new_events / (wall * n_workers) if wall > 0 and n_workers else None,
        "events_per_worker_busy_s": new_events / worker_s if worker_s > 0 else None,
        "seeding_s_per_event": totals["seed_s"] / ev,
        "cpu_s_per_event": new_cpu_s / new_events if new_events else None,
    }
    return {
        "format_version": FORMAT_VERSION,
        "options": {"fingerprint": options.fingerprint(), "long_strips": options.long_strips,
                    "bfield_tesla": options.config.accumulator.bfield_tesla,
                    "detector": options.config.profile.name, "preset": options.preset,
                    "settings": list(options.settings), "coarse_z": options.coarse_z,
                    "config": repr(options.config), "network": _network(options.config)},
        # the config the engine ran with, in full (acts_hough.seeder_config.config_dict)
        "hough_config": config_dict(resolved(options.config)),
        "shards": {"total": len(shards), **status},
        "failed_shards": failed,
        "failed_events": failed_events,
        "warnings": truth_warnings,
        "totals": totals,
        "per_event": {k: totals[k] / ev for k in ("hits", "hits_used", "seeds", "peaks")},
        "metrics": metrics,
        "throughput": throughput,
        "tracking_latency": tracking_latency(totals, new_events, new_cpu_s, wall, n_workers,
                                             options.config.n_threads),
    }


class StageCounts:
    """The sums that PeakPerformance.summary is made of, added one shard at a time: the
    summary of a run holds one shard's truth arrays at a time, not the whole run's
    (a concatenation of every shard's took 1.6 GB on the client for 1,000 ttbar PU200
    events, and would take about 1.6 TB for a million). Every figure is a ratio of
    these integer sums, so it equals the concatenated summary exactly
    (tests/test_dataset.py holds the two to each other)."""

    def __init__(self, n_slices: int):
        self.n_slices = n_slices
        self.particles = self.found = self.duplicated = self.peaks_of_found = 0
        self.peaks = self.fakes = self.events = 0
        self.by_slice = np.zeros(n_slices, np.int64)
        self.true_by_slice = np.zeros(n_slices, np.int64)

    def add(self, p: PeakPerformance):
        n = np.asarray(p.particle_n_peaks)
        found = n > 0
        self.particles += len(n)
        self.found += int(found.sum())
        self.duplicated += int((n > 1).sum())
        self.peaks_of_found += int(n[found].sum())
        fake = np.asarray(p.peak_fake, bool)
        self.peaks += len(fake)
        self.fakes += int(fake.sum())
        self.events += int(p.n_events)
        self.by_slice = _added(self.by_slice, np.bincount(p.peak_slice, minlength=self.n_slices))
        self.true_by_slice = _added(self.true_by_slice, np.bincount(p.peak_slice[~fake], minlength=self.n_slices))

    def summary(self) -> dict:
        """PeakPerformance.summary of the concatenated shards."""
        ev = max(self.events, 1)
        return {
            "technical_efficiency": _ratio(self.found, self.particles),
            "duplicate_rate": _ratio(self.duplicated, self.particles),
            "fake_rate": _ratio(self.fakes, self.peaks),
            "peaks_per_particle": _ratio(self.peaks_of_found, self.found),
            "peaks_per_event": self.peaks / ev,
            "true_peaks_per_event": (self.peaks - self.fakes) / ev,
            "reconstructable_particles": int(self.particles),
            "events": int(self.events),
            "peaks_per_event_by_slice": (self.by_slice / ev).tolist(),
            "true_peaks_per_event_by_slice": (self.true_by_slice / ev).tolist(),
        }


def _added(a, b):
    if len(b) > len(a):  # a slice index beyond the config's (bincount grows): as concatenate's
        a = np.concatenate([a, np.zeros(len(b) - len(a), a.dtype)])
    a[: len(b)] += b
    return a


def _ratio(num, den) -> float:  # as acts_hough.hough.metrics._ratio
    return float(num) / float(den) if den else float("nan")


def tracking_latency(totals, new_events, new_cpu_s, wall, n_workers, n_threads) -> dict:
    """ColliderML's "tracking_latency" as far as ``process`` sees it: events per second
    per core of the engine alone (HoughSeeder.run, from the events' seeding time) and of
    the whole ``process`` (reading, seeding, writing), both by the wall clock over the
    cores the run held and by the CPU time its workers spent. The chain's Hough branch
    is measured by benchmarks/tracking_latency.py (the chain's own timing)."""
    cores = n_workers * n_threads
    return {
        "cores": cores,
        # the seeding time counts every event, those of earlier runs' shards too
        "engine_events_per_s_per_core": (totals["events"] / (totals["seed_s"] * n_threads)
                                         if totals["seed_s"] > 0 else None),
        "process_events_per_s_per_core": new_events / (wall * cores) if wall > 0 and new_events else None,
        "process_events_per_cpu_s": new_events / new_cpu_s if new_cpu_s > 0 else None,
        "events_measured": new_events,
    }


def _network(config) -> dict:
    """Which network the workers ran and why (their seeders warned where it was not trained)."""
    import warnings

    from acts_hough.hough.seeder import network_where_trained

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return network_where_trained(config, config.classifier.build())[1]


def format_summary(s, path) -> str:
    """The summary's lines for the terminal (``path``: where it was written)."""
    sh, t, tp = s["shards"], s["totals"], s["throughput"]
    lines = [
        f"shards: {sh['done']} processed, {sh['skipped']} already done, {sh['failed']} failed "
        f"(of {sh['total']}); events: {t['events']}, seeds/event {s['per_event']['seeds']:.1f}, "
        f"peaks/event {s['per_event']['peaks']:.1f}",
    ]
    for f in s["failed_shards"]:
        lines.append(f"  failed: {f['file']}: {f['reason']}")
    for w in s.get("warnings", []):
        lines.append(f"  warning: {w['file']}: {w['warning']}")
    for stage, m in s["metrics"].items():
        if not m["reconstructable_particles"]:
            lines.append(f"{stage}: no reconstructable particle in the input (no particles table, or "
                         f"none passes the cuts), so no efficiency, duplicate or fake rate")
            continue
        lines.append(
            f"{stage}: technical efficiency {_fmt(m['technical_efficiency'])}, duplicate rate "
            f"{_fmt(m['duplicate_rate'])}, fake rate {_fmt(m['fake_rate'])}, peaks/particle "
            f"{_fmt(m['peaks_per_particle'])} ({m['reconstructable_particles']} reconstructable particles)"
        )
    eps = tp["events_per_s_per_worker"]
    lines.append(
        f"throughput: {tp['events_processed_now']} events in {tp['wall_s']:.1f} s on {tp['workers']} "
        f"worker(s) = {_fmt(eps, 2)} events/s/worker (seeding {1e3 * tp['seeding_s_per_event']:.1f} ms/event)"
    )
    lat = s.get("tracking_latency")
    if lat and lat["process_events_per_s_per_core"]:
        lines.append(
            f"tracking_latency: engine {_fmt(lat['engine_events_per_s_per_core'], 2)} events/s/core, "
            f"process end to end {_fmt(lat['process_events_per_s_per_core'], 2)} events/s/core "
            f"({_fmt(lat['process_events_per_cpu_s'], 2)} events per CPU-second)")
    lines.append(f"summary: {path}")
    return "\n".join(lines)


def _fmt(x, digits=4):
    return "n/a" if x is None or (isinstance(x, float) and not np.isfinite(x)) else f"{x:.{digits}f}"
