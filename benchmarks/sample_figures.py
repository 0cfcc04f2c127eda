"""The figures of issue 29 per sample, with errors and the spread between samples.

    python benchmarks/sample_figures.py chain OUT_A[:OUT_A2...] OUT_B[:...] ... [--json F]
    python benchmarks/sample_figures.py engine OUT_A OUT_B ... [--set S ...] [--compare S ...] [--json F]

``chain``: from chain output folders (``acts-hough chain --ttbar -n 5 --seed S --seeding
hough,triplet --triplet-config tuned -o OUT``): per sample the peak-finding technical
efficiency, peaks per particle, fake rate after the network, CKF efficiency with (and
without) the network and the triplet's, each with its error, and the differences the
issue sets goals on. Folders joined by ':' are runs of the same events (the same
generator seed and events: ``--cache-dir`` of the first run's generation), each
giving what its summary holds: a Hough branch without a network (``--model none``)
the figures without it, a triplet branch the triplet's; the first folder gives the
Hough figures with the network.

``engine``: the Hough engine rerun on each folder's dataset (no simulation) with the
run's recorded config (``--set`` over it), and with each ``--compare`` setting in the
same process: the peak figures, the pure-seed efficiency (the share of reconstructable
particles with a seed all of whose points are theirs, what the CKF can find) and, for
a comparison, the particles gained and lost on the same events (the paired error of a
difference is sqrt(gained + lost) / particles).

Errors: binomial sqrt(p (1 - p) / n) for an efficiency or a rate (n: reconstructable
particles, or peaks), the standard error of the mean for peaks per particle (over the
found particles). Across samples: the mean, the standard deviation of the samples and
their range. JSON with --json.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

#: the figures of the issue, in its order: (key, label)
FIGURES = (
    ("finding_efficiency", "peak-finding technical efficiency"),
    ("peaks_per_particle", "peaks per particle"),
    ("fake_rate_filtered", "fake rate after the network"),
    ("ckf_efficiency", "CKF efficiency with the network"),
    ("ckf_efficiency_no_network", "CKF efficiency without the network"),
    ("triplet_ckf_efficiency", "triplet CKF efficiency"),
    ("hough_minus_triplet", "Hough - triplet CKF efficiency"),
    ("network_minus_none", "CKF efficiency, network - none"),
    ("fake_seeds_network_over_none", "fake seeds, network / none"),
    ("ckf_time_network_over_none", "CKF time, network / none"),
)


def binomial(passed, total) -> dict | None:
    """{value, error, passed, total} of an efficiency (None without a total)."""
    if not total:
        return None
    p = passed / total
    return {"value": p, "error": math.sqrt(max(p * (1 - p), 0.0) / total), "passed": int(round(passed)),
            "total": int(total)}


def mean_with_error(values) -> dict | None:
    values = np.asarray(values, float)
    if not len(values):
        return None
    err = float(values.std(ddof=1) / math.sqrt(len(values))) if len(values) > 1 else float("nan")
    return {"value": float(values.mean()), "error": err, "total": int(len(values))}


def _load_summary(folder: Path) -> dict:
    path = Path(folder) / "summary.json"
    if not path.is_file():
        raise SystemExit(f"{folder}: no summary.json (not a chain output folder?)")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise SystemExit(f"{path}: not JSON ({e})") from None


def _ckf(summary: dict, branch: str) -> dict | None:
    """The CKF efficiency of a branch with its binomial error (particles from the
    writer's statistics)."""
    entry = summary.get("seeders", {}).get(branch)
    if not entry or "tracking" not in entry:
        return None
    eff = entry["tracking"].get("efficiency")
    stats = entry.get("acts_writer_stats", {})
    n = _writer_particles(stats)
    if eff is None:
        return None
    if not n:
        return {"value": eff, "error": None, "total": None}
    return binomial(eff * n, n)


def _writer_particles(stats: dict) -> int | None:
    """The particles the tracking writer's efficiency counts (nTotalParticles)."""
    n = stats.get("tracking", {}).get("nTotalParticles")
    return None if n is None else int(n)


def _triplet_branch(summary: dict) -> str | None:
    names = [k for k in summary.get("seeders", {}) if k.startswith("triplet")]
    return "triplet_tuned" if "triplet_tuned" in names else (names[0] if names else None)


def _runs_network(hough: dict) -> bool:
    net = hough.get("engine", {}).get("network")
    return bool(net and net.get("runs"))


def difference(a: dict | None, b: dict | None) -> dict | None:
    """a - b of two efficiencies of separate runs, their errors added in quadrature
    (the runs' particles are the same, but their outcomes are not paired here)."""
    if a is None or b is None:
        return None
    ea, eb = a.get("error"), b.get("error")
    err = None if ea is None or eb is None else math.hypot(ea, eb)
    return {"value": a["value"] - b["value"], "error": err}


def ratio(a, b) -> float | None:
    return None if a is None or not b else a / b


def chain_figures(folder: Path, *same_events: Path) -> dict:
    """The issue's figures of one sample from its chain output, and from other runs of
    the same events (a ``--model none`` run, a triplet run)."""
    summary = _load_summary(folder)
    hough = summary.get("seeders", {}).get("hough")
    if not hough or "peaks" not in hough:
        raise SystemExit(f"{folder}: no Hough branch with peak metrics in summary.json")
    finding = hough["peaks"]["finding"]
    filtering = hough["peaks"]["filtering"]
    n_reco = finding["reconstructable_particles"]
    n_filtered = filtering["peaks_per_event"] * filtering["events"]
    out = {
        "folder": str(folder),
        "seed": summary.get("seed"),
        "events": summary.get("events"),
        "sample": summary.get("sample"),
        "finding_efficiency": binomial(finding["technical_efficiency"] * n_reco, n_reco),
        # a mean's error needs the per-particle counts: the run's summary has none
        "peaks_per_particle": {"value": finding["peaks_per_particle"], "error": None},
        "fake_rate_filtered": binomial(filtering["fake_rate"] * n_filtered, n_filtered),
        "ckf_efficiency": _ckf(summary, "hough"),
        "ckf_efficiency_no_network": None,
        "triplet_ckf_efficiency": None,
        **_hough_counts(hough),
        "network": hough.get("engine", {}).get("network"),
    }
    if not _runs_network(hough):
        raise SystemExit(f"{folder}: its Hough branch ran no network; name the run with the network first")
    taken = {}
    for run_folder, run in [(folder, summary)] + [(f, _load_summary(f)) for f in same_events]:
        if run is not summary and (run.get("seed"), run.get("events"), run.get("sample")) != \
                (summary.get("seed"), summary.get("events"), summary.get("sample")):
            raise SystemExit(f"{run_folder}: not the events of {folder} (seed {run.get('seed')} vs "
                             f"{summary.get('seed')}, events {run.get('events')} vs {summary.get('events')})")
        roles = _roles(run, first=run is summary)
        if not roles:
            raise SystemExit(f"{run_folder}: neither a Hough run without a network nor a triplet run")
        for role in roles:
            if role in taken:
                raise SystemExit(f"{run_folder} and {taken[role]} both give the {role} figures of {folder}")
            taken[role] = run_folder
            _add_role(out, role, run)
    out["runs"] = {role: str(f) for role, f in taken.items()}
    out["hough_minus_triplet"] = difference(out["ckf_efficiency"], out["triplet_ckf_efficiency"])
    out["network_minus_none"] = difference(out["ckf_efficiency"], out["ckf_efficiency_no_network"])
    out["fake_seeds_network_over_none"] = ratio(out["fake_seeds_per_event"], out.get("fake_seeds_per_event_no_network"))
    out["ckf_time_network_over_none"] = ratio(out["ckf_time_per_event_s"], out.get("ckf_time_per_event_s_no_network"))
    return out


def _roles(summary: dict, first: bool) -> list[str]:
    """What a run of the sample's events gives: the Hough figures with the network (the
    first run; another run's Hough branch with a network is not read), those without
    one, the triplet's."""
    roles = []
    hough = summary.get("seeders", {}).get("hough")
    if hough and "tracking" in hough:
        if first:
            roles.append("hough")
        elif not _runs_network(hough):
            roles.append("no network")
    if _triplet_branch(summary):
        roles.append("triplet")
    return roles


def _add_role(out: dict, role: str, summary: dict):
    if role == "triplet":
        triplet = _triplet_branch(summary)
        out["triplet_ckf_efficiency"] = _ckf(summary, triplet)
        out["triplet_branch"] = triplet
        out["triplet_seeds_per_event"] = summary["seeders"][triplet]["seeding"].get("seeds_per_event")
    elif role == "no network":
        out["ckf_efficiency_no_network"] = _ckf(summary, "hough")
        out.update(_hough_counts(summary["seeders"]["hough"], "_no_network"))


def _hough_counts(hough: dict, suffix: str = "") -> dict:
    """A Hough branch's seeds and fake seeds per event and CKF time per event, the keys
    ending in ``suffix``."""
    return {f"fake_seeds_per_event{suffix}": hough["seeding"].get("fake_seeds_per_event"),
            f"seeds_per_event{suffix}": hough["seeding"].get("seeds_per_event"),
            f"ckf_time_per_event_s{suffix}": hough["tracking"].get("time_per_event_s")}


# ---------------------------------------------------------------------------------------
# the engine rerun on a chain's dataset


@dataclass
class EngineRun:
    figures: dict
    found: np.ndarray  # per reconstructable particle (all events in a row): has a peak
    pure: np.ndarray  # has a pure seed among the kept peaks' seeds
    found_filtered: np.ndarray  # has a kept peak


def recorded_config(folder: Path, settings=()):
    """The HoughConfig the chain ran with (its summary's ``hough_config``), ``settings`` over it."""
    from acts_hough.seeder_config import apply_settings, config_from_dict, resolved

    summary = _load_summary(folder)
    recorded = summary.get("hough_config")
    if recorded is None:
        raise SystemExit(f"{folder}/summary.json records no hough_config")
    model = (recorded.get("classifier") or {}).get("model")
    if isinstance(model, str) and model.endswith(".onnx") and not Path(model).is_file():
        # a run made in another checkout: the shipped model of that name
        from acts_hough.hough.classifier import resolve_model

        recorded = dict(recorded, classifier=dict(recorded["classifier"],
                                                  model=str(resolve_model("default").parent / Path(model).name)))
    return resolved(apply_settings(config_from_dict(recorded), list(settings)))


def _slice_key(config):
    """What the per-slice stages depend on: the config less the stages after them."""
    from dataclasses import replace

    from acts_hough.hough.overlaps import OverlapMergeConfig

    return replace(config, overlaps=OverlapMergeConfig(), classifier=replace(config.classifier, threshold=None))


def engine_figures(events, configs) -> list[EngineRun]:
    """Peak figures of the engine with each of ``configs`` on ``events`` ((id, points,
    particles)); configs that differ only after the slices' stages (the overlap
    merge, the working point) share one run of those."""
    import copy

    from acts_hough import HoughSeeder
    from acts_hough.hough.metrics import (
        PeakPerformance,
        _pure_kernel,
        evaluate_peak_selections,
        reconstructable,
    )

    seeders = [HoughSeeder(c) for c in configs]
    keys = [_slice_key(c) for c in configs]
    first = [keys.index(k) for k in keys]  # the seeder whose slice stages each config reuses
    acc = [dict(finding=[], filtering=[], found=[], pure=[], found_f=[], n_seeds=0, n_fake_seeds=0) for _ in configs]
    for _, points, particles in events:
        sliced = {}
        for i, seeder in enumerate(seeders):
            if first[i] not in sliced:
                sliced[first[i]] = seeders[first[i]].slice_stages(points)
            st = sliced[first[i]]
            peaks, seeds, _, _ = seeder.after_slices(points, st.columns, copy.copy(st.peaks), copy.copy(st.seeds),
                                                     copy.copy(st.windows), dict(st.timings))
            perf = evaluate_peak_selections(peaks, points, particles, seeder.profile,
                                            {"finding": slice(None), "filtering": peaks.kept})
            a = acc[i]
            a["finding"].append(perf["finding"])
            a["filtering"].append(perf["filtering"])
            a["found"].append(perf["finding"].particle_n_peaks > 0)
            a["found_f"].append(perf["filtering"].particle_n_peaks > 0)
            reco = reconstructable(particles, points, seeder.profile)
            wanted = np.asarray(particles.particle_id, np.uint64)[reco]
            a["n_seeds"] += len(seeds)  # the kept peaks' seeds, the CKF's input
            if len(seeds):
                owner = _pure_kernel(np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                                     np.asarray(points.particle_id, np.uint64))
                a["pure"].append(np.isin(wanted, owner[owner != 0]))
                a["n_fake_seeds"] += int((owner == 0).sum())  # ACTS's seed matching: not all one particle's
            else:
                a["pure"].append(np.zeros(len(wanted), bool))
    runs = []
    for a in acc:
        f = PeakPerformance.concatenate(a["finding"])
        g = PeakPerformance.concatenate(a["filtering"])
        fs, gs = f.summary(), g.summary()
        n_reco = fs["reconstructable_particles"]
        has = f.particle_n_peaks[f.particle_n_peaks > 0]
        found, pure, found_f = np.concatenate(a["found"]), np.concatenate(a["pure"]), np.concatenate(a["found_f"])
        figures = {
            "finding_efficiency": binomial(found.sum(), n_reco),
            "peaks_per_particle": mean_with_error(has),
            "peaks_per_event": fs["peaks_per_event"],
            "fake_rate_finding": binomial(f.peak_fake.sum(), len(f.peak_fake)),
            "filtering_efficiency": binomial(found_f.sum(), n_reco),
            "fake_rate_filtered": binomial(g.peak_fake.sum(), len(g.peak_fake)),
            "peaks_per_particle_filtered": gs["peaks_per_particle"],
            "pure_seed_efficiency": binomial(pure.sum(), n_reco),
            "seeds_per_event": a["n_seeds"] / max(len(events), 1),
            "fake_seeds_per_event": a["n_fake_seeds"] / max(len(events), 1),
            "events": len(events),
        }
        runs.append(EngineRun(figures, found, pure, found_f))
    return runs


def paired(a: np.ndarray, b: np.ndarray) -> dict:
    """Particles b gains and loses against a (same particles), and the difference with
    its paired error."""
    gained = int((~a & b).sum())
    lost = int((a & ~b).sum())
    n = len(a)
    return {"gained": gained, "lost": lost, "difference": (gained - lost) / n if n else float("nan"),
            "error": math.sqrt(gained + lost) / n if n else float("nan")}


# ---------------------------------------------------------------------------------------
# printing


def _fmt(fig) -> str:
    if fig is None:
        return "-"
    if isinstance(fig, (int, float)):
        return f"{fig:.4g}"
    v, e = fig["value"], fig.get("error")
    digits = 2 if abs(v) > 1.5 else 4
    return f"{v:.{digits}f}" if e is None or (isinstance(e, float) and math.isnan(e)) else \
        f"{v:.{digits}f} +- {e:.{digits}f}"


def spread(samples: list[dict], key: str) -> dict | None:
    vals = [s[key]["value"] if isinstance(s.get(key), dict) else s.get(key) for s in samples]
    vals = [v for v in vals if v is not None]
    if not vals:
        return None
    a = np.asarray(vals, float)
    return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if len(a) > 1 else 0.0,
            "min": float(a.min()), "max": float(a.max()), "samples": len(a)}


def print_table(samples: list[dict], keys, labels, out=sys.stdout):
    names = [str(s.get("seed", s.get("name"))) for s in samples]
    width = max(28, *(len(lbl) for lbl in labels))
    print(f"{'figure':<{width}s} " + " ".join(f"{n:>20s}" for n in names) + f" {'mean (std)':>18s}", file=out)
    for key, label in zip(keys, labels, strict=True):
        sp = spread(samples, key)
        tail = "" if sp is None else f"{sp['mean']:.4f} ({sp['std']:.4f})"
        print(f"{label:<{width}s} " + " ".join(f"{_fmt(s.get(key)):>20s}" for s in samples) + f" {tail:>18s}",
              file=out)


def _sample_args(items):
    return [[Path(p) for p in item.split(":") if p] for item in items]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="mode", required=True)
    c = sub.add_parser("chain", help="figures from chain output folders")
    c.add_argument("samples", nargs="+", help="OUT[:OUT2...] per sample: its runs of the same events")
    c.add_argument("--json", type=Path)
    e = sub.add_parser("engine", help="the engine rerun on the chains' datasets, with --set and --compare")
    e.add_argument("samples", nargs="+", help="chain output folders (with dataset/)")
    e.add_argument("--set", dest="settings", action="append", default=[], metavar="SECTION.FIELD=VALUE",
                   help="over the recorded config, for every configuration (repeatable)")
    e.add_argument("--compare", action="append", default=[], metavar="S1[;S2...]",
                   help="a configuration to compare with the baseline: settings separated by ';' (repeatable)")
    e.add_argument("-n", "--events", type=int, default=None, help="events per sample (default all)")
    e.add_argument("--json", type=Path)
    args = ap.parse_args(argv)

    if args.mode == "chain":
        samples = [chain_figures(*runs) for runs in _sample_args(args.samples)]
        print_table(samples, [k for k, _ in FIGURES], [lbl for _, lbl in FIGURES])
        result = {"samples": samples, "spread": {k: spread(samples, k) for k, _ in FIGURES}}
    else:
        from acts_hough.training.data import read_events

        if args.events is not None and args.events < 1:
            raise SystemExit("--events must be >= 1")
        configs = {"baseline": []} | {c: [s for s in c.split(";") if s] for c in args.compare}
        result = {"configs": {}, "samples": {}}
        per_config = {name: [] for name in configs}
        for folder in map(Path, args.samples):
            if not (folder / "dataset").is_dir():
                raise SystemExit(f"{folder}: no dataset/ folder (a chain run with --no-dataset?)")
            events = list(read_events(folder / "dataset", args.events))
            seed = _load_summary(folder).get("seed")
            runs = {}
            results = engine_figures(events, [recorded_config(folder, args.settings + extra)
                                              for extra in configs.values()])
            for name, run in zip(configs, results, strict=True):
                fig = dict(run.figures, seed=seed, name=name)
                if name != "baseline":
                    base = runs["baseline"]
                    fig["finding_vs_baseline"] = paired(base.found, run.found)
                    fig["filtering_vs_baseline"] = paired(base.found_filtered, run.found_filtered)
                    fig["pure_seed_vs_baseline"] = paired(base.pure, run.pure)
                runs[name] = run
                per_config[name].append(fig)
            result["samples"][str(folder)] = {n: per_config[n][-1] for n in configs}
        keys = ["finding_efficiency", "peaks_per_particle", "peaks_per_event", "fake_rate_finding",
                "filtering_efficiency", "fake_rate_filtered", "pure_seed_efficiency", "seeds_per_event",
                "fake_seeds_per_event"]
        for name, samples in per_config.items():
            print(f"== {name}: {' '.join(configs[name]) or '(the recorded config)'}")
            print_table(samples, keys, keys)
            for k in ("finding_vs_baseline", "filtering_vs_baseline", "pure_seed_vs_baseline"):
                if k in samples[0]:
                    print(f"  {k}: " + "; ".join(
                        f"{s['seed']}: +{s[k]['gained']} -{s[k]['lost']} ({s[k]['difference']:+.4f} +- "
                        f"{s[k]['error']:.4f})" for s in samples))
            result["configs"][name] = {"settings": args.settings + configs[name],
                                       "spread": {k: spread(samples, k) for k in keys}}
    if args.json:
        from acts_hough.atomic import write_json

        write_json(args.json, result)


if __name__ == "__main__":
    main()
