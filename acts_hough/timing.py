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


def branch_labels(identifiers) -> list[str]:
    """The branch ('common', 'hough' or 'triplet') of each of the Sequencer's algorithms.

    The chain adds generation/simulation first, then each seeding branch (its space
    points, seeder, parameter estimation, seed and track performance, CKF); the space
    point maker right before a seeder belongs to it; the Hough event collector (truth
    and peak metrics) to the Hough branch.
    """
    labels = []
    branch = "common"
    pending = []  # space point makers waiting for the seeder that follows them
    for k, ident in enumerate(identifiers):
        if "HoughSeedingAlgorithm" in ident or "HoughEventCollector" in ident:
            new = "hough"
        elif "TripletSeeding" in ident or "SeedingAlgorithm" in ident:
            new = "triplet"
        else:
            new = None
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


def timing_by_branch(rows):
    """The Sequencer's (identifier, seconds) rows split into 'common', 'hough' and 'triplet'."""
    out = {"common": [], "hough": [], "triplet": []}
    for row, branch in zip(rows, branch_labels([ident for ident, _ in rows]), strict=True):
        out[branch].append(row)
    return out
