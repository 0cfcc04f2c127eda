"""The Sequencer's timing.csv of a chain: its rows and the seeding branch each algorithm
belongs to; shared by the chain, which labels the file, and the report, which reads it.
It imports nothing of acts."""

from __future__ import annotations

import csv
from pathlib import Path

#: the file's name in a chain output folder
FILE_NAME = "timing.csv"


def read_timing(path) -> list[tuple[str, float]]:
    """(identifier, seconds per event) rows of the Sequencer's timing.csv, in order."""
    path = Path(path)
    if not path.is_file():
        return []
    with path.open() as f:
        return [(r["identifier"], float(r["time_perevent_s"])) for r in csv.DictReader(f)]


#: the seeding algorithm that opens each branch of the chains, by the branch's seeder
SEEDING_ALGORITHMS = {"hough": "HoughSeedingAlgorithm", "triplet": "GridTripletSeedingAlgorithm",
                      "orthogonal": "OrthogonalTripletSeedingAlgorithm",
                      "adaptive-hough": "AdaptiveHoughTransformSeeder", "truth": "TruthSeedingAlgorithm"}


def seeder_names(seeders) -> tuple[str, ...]:
    """The seeders of a comma-separated text or a list, "both" as hough and triplet, in
    order, each once; ValueError naming an unknown one."""
    if isinstance(seeders, str):
        seeders = [x.strip() for x in seeders.split(",") if x.strip()]
    names = [n for x in seeders for n in (("hough", "triplet") if x == "both" else (x,))]
    bad = [n for n in names if n not in SEEDING_ALGORITHMS]
    if bad or not names:
        raise ValueError(f"{', '.join(bad) or 'nothing'}: use a comma-separated list of "
                         f"{', '.join(SEEDING_ALGORITHMS)} (or both)")
    return tuple(dict.fromkeys(names))


def branch_labels(identifiers, branches=None) -> list[str]:
    """The branch ('common' or a branch's name) of each of the Sequencer's algorithms.

    The chain adds generation/simulation first, then each seeding branch (its space
    points, seeder, parameter estimation, seed and track performance, CKF); the space
    point maker right before a seeder belongs to it; the Hough event collector (truth
    and peak metrics) to the Hough branch. ``branches``: (name, seeder) of the chain's
    branches in their order (None: hough then triplet, as the chain's default).
    """
    order = list(branches) if branches is not None else [("hough", "hough"), ("triplet", "triplet")]
    opening = [(name, f"Algorithm:{SEEDING_ALGORITHMS[kind]}") for name, kind in order]
    labels = []
    branch = "common"
    pending = []  # space point makers waiting for the seeder that follows them
    for k, ident in enumerate(identifiers):
        new = None
        if "HoughEventCollector" in ident:
            new = "hough"
        else:
            for j, (name, alg) in enumerate(opening):
                if ident == alg:
                    new = name
                    del opening[j]
                    break
        labels.append(branch)
        if ident.endswith("SpacePointMaker"):
            pending.append(k)
            continue
        owner = new or branch
        for j in pending:
            labels[j] = owner
        pending = []
        labels[k] = owner
        if new is not None and "HoughEventCollector" not in ident:
            branch = new
    for j in pending:
        labels[j] = branch
    return labels


def timing_by_branch(rows, branches=None):
    """The Sequencer's (identifier, seconds) rows split into 'common' and the branches
    ('hough' and 'triplet' always there; ``branches`` as for branch_labels)."""
    out = {"common": [], "hough": [], "triplet": []}
    for row, branch in zip(rows, branch_labels([ident for ident, _ in rows], branches), strict=True):
        out.setdefault(branch, []).append(row)
    return out
