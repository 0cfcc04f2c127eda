"""Where the peak finder's missed particles are, and why they are missed.

    python benchmarks/missed_particles.py OUT_A OUT_B ... [--loosen S1;S2...]

On each chain run's dataset (``acts-hough chain --ttbar ... -o OUT``) the engine reruns
with the run's recorded config. For the reconstructable particles that no peak matches
(the paper's rule: more than half of a peak's points are the particle's), it prints:
the misses by pT and |eta| band, how many a looser engine (``--loosen``, default: r-z
test and ridge merge off, threshold 4) finds, the most of a missed particle's Hough
layers inside one slice, and the peak holding most of its layers: how many, the share
of that peak's points that are its own, and where the other points come from.
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from sample_figures import recorded_config  # noqa: E402

PT_EDGES = (1.0, 2.0, 5.0, np.inf)
ETA_EDGES = (0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, np.inf)
LOOSE = "rz.enabled=false;ridges.enabled=false;peaks.threshold=4"


def _found(seeder, points, particles):
    """(the reconstructable particles' ids, pT, |eta|, matched by a peak), the event's result."""
    from acts_hough.hough.metrics import evaluate_peak_selections, reconstructable

    res = seeder.run(points)
    perf = evaluate_peak_selections(res.peaks, points, particles, seeder.profile, {"all": slice(None)})["all"]
    reco = reconstructable(particles, points, seeder.profile)
    ids = np.asarray(particles.particle_id, np.uint64)[reco]
    return ids, perf.particle_pt, np.abs(perf.particle_eta), perf.particle_n_peaks > 0, res


def _best_peak(res, layer, pid_of, pid):
    """(most of pid's layers in one peak, the share of that peak's points that are its
    own, the volumes of its other points), or (0, 0, ()) when no peak holds its points."""
    off = np.asarray(res.peaks.offsets)
    rows = np.asarray(res.peaks.rows)
    holds = np.flatnonzero(pid_of[rows] == pid)
    if not len(holds):
        return 0, 0.0, ()
    peak_of = np.searchsorted(off, holds, side="right") - 1
    best, best_peak = 0, -1
    for p in np.unique(peak_of):
        n = len(np.unique(layer[rows[holds[peak_of == p]]]))
        if n > best:
            best, best_peak = n, p
    pr = rows[off[best_peak]:off[best_peak + 1]]
    mine = pid_of[pr] == pid
    return best, float(mine.mean()), pr[~mine]


def study(folders, loosen):
    from acts_hough import HoughSeeder
    from acts_hough.training.data import read_events

    table, in_slice, in_peak, shares, foreign = [], Counter(), Counter(), [], Counter()
    for folder in map(Path, folders):
        base = HoughSeeder(recorded_config(folder))
        loose = HoughSeeder(recorded_config(folder, loosen))
        for _, points, particles in read_events(folder / "dataset", None):
            ids, pt, eta, found, res = _found(base, points, particles)
            found_loose = _found(loose, points, particles)[3]
            table.append(np.column_stack([pt, eta, found, found_loose]))
            layer, _, members = base._slice_rows(points)
            pid_of = np.asarray(points.particle_id, np.uint64)
            for pid in ids[~found]:
                in_slice[max(len(np.unique(layer[m[pid_of[m] == pid]])) for m in members)] += 1
                n, share, other = _best_peak(res, layer, pid_of, pid)
                in_peak[n] += 1
                if n:
                    shares.append(share)
                    foreign["points"] += len(other)
                    foreign["of no particle (id 0)"] += int(np.sum(pid_of[other] == 0))
                    foreign["distinct other particles"] += len(set(pid_of[other].tolist()) - {0})
                    foreign.update(f"volume {v}" for v in np.asarray(points.volume_id)[other].tolist())
    return np.concatenate(table), in_slice, in_peak, np.array(shares), foreign


def _bands(name, x, edges, missed, recovered):
    print(name)
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        m = (x >= lo) & (x < hi)
        if m.any():
            print(f"  [{lo:g}, {hi:g}): {m.sum():6d} particles, missed {(missed & m).sum():4d} "
                  f"({(missed & m).sum() / m.sum():.4f}), found by the looser engine {(recovered & m).sum()}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("samples", nargs="+", help="chain output folders (with dataset/)")
    ap.add_argument("--loosen", default=LOOSE, metavar="S1;S2...",
                    help=f"settings of the looser engine, separated by ';' (default {LOOSE})")
    args = ap.parse_args(argv)
    table, in_slice, in_peak, shares, foreign = study(args.samples, [s for s in args.loosen.split(";") if s])
    pt, eta, found, found_loose = table.T
    missed, recovered = found == 0, (found == 0) & (found_loose > 0)
    print(f"reconstructable {len(table)}, missed {missed.sum()} ({missed.mean():.4f}); found by the looser "
          f"engine ({args.loosen}): {recovered.sum()}; lost by it: {((found > 0) & (found_loose == 0)).sum()}")
    _bands("pT (GeV)", pt, PT_EDGES, missed, recovered)
    _bands("|eta|", eta, ETA_EDGES, missed, recovered)
    print("missed: most of its Hough layers in one slice -> particles", sorted(in_slice.items()))
    print("missed: most of its layers in one peak -> particles", sorted(in_peak.items()))
    if len(shares):
        print(f"  that peak's points that are its own: median {np.median(shares):.2f}, quartiles "
              f"{np.percentile(shares, 25):.2f} {np.percentile(shares, 75):.2f}, max {shares.max():.2f}")
        print("  its other points:", dict(foreign.most_common(12)))


if __name__ == "__main__":
    main()
