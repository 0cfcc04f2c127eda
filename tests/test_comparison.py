"""The comparison of every seeder and configuration (issue 25): branch naming, the
timing.csv labels, and the report's table and Pareto plot on a recorded chain summary."""

from __future__ import annotations

from pathlib import Path

import pytest

from acts_hough.timing import branch_labels

DATA = Path(__file__).parent / "data" / "comparison_run"


def test_timing_rows_go_to_their_branch_in_order():
    ids = ["Reader:HepMC3Reader", "Algorithm:FatrasSimulation", "Algorithm:SpacePointMaker",
           "Algorithm:HoughSeedingAlgorithm", "Algorithm:TrackFindingAlgorithm", "Algorithm:SpacePointMaker",
           "Algorithm:GridTripletSeedingAlgorithm", "Algorithm:TrackFindingAlgorithm",
           "Algorithm:GridTripletSeedingAlgorithm", "Algorithm:TrackFindingAlgorithm",
           "Algorithm:TruthSeedingAlgorithm", "Algorithm:TrackFindingAlgorithm", "Algorithm:HoughEventCollector"]
    branches = [("hough", "hough"), ("triplet_default", "triplet"), ("triplet_physmon", "triplet"),
                ("truth", "truth")]
    assert branch_labels(ids, branches) == ["common", "common", "hough", "hough", "hough", "triplet_default",
                                            "triplet_default", "triplet_default", "triplet_physmon",
                                            "triplet_physmon", "truth", "truth", "hough"]
    # without the branches: the chain's default pair
    assert branch_labels(ids[:8])[-1] == "triplet"


@pytest.mark.acts
def test_branches_are_named_by_seeder_and_configuration():
    from acts_hough.acts.seeding import Seeder, branch_specs

    one = branch_specs("hough,triplet,truth", ("physmon",))
    assert [(b.name, b.seeder, b.triplet_config) for b in one] == [
        ("hough", Seeder.Hough, None), ("triplet", Seeder.Triplet, "physmon"), ("truth", Seeder.Truth, None)]
    several = branch_specs(["both", "orthogonal", "adaptive-hough"], ("default", "retuned"))
    assert [b.name for b in several] == ["hough", "triplet_default", "triplet_retuned", "orthogonal_default",
                                         "orthogonal_retuned", "adaptive-hough"]
    assert several[-1].prefix == "adaptive_hough_"
    with pytest.raises(ValueError):
        branch_specs("cnn")


def test_the_report_compares_every_branch(tmp_path):
    from acts_hough.report.build import build_report

    build_report([DATA], tmp_path / "report")
    md = (tmp_path / "report" / "report.md").read_text()
    section = md.split("## Every seeder and configuration on the same events", 1)[1].split("\n## ", 1)[0]
    for name in ("hough", "triplet_default", "triplet_physmon", "orthogonal_default", "orthogonal_physmon",
                 "truth"):
        assert f"\n| {name} | " in section
    assert "| adaptive-hough | not run: killed by SIGSEGV" in section
    assert (tmp_path / "report" / "figures" / "comparison_comparison_run_pareto.png").stat().st_size > 10000


def test_times_and_rows_of_a_branch():
    import json

    from acts_hough.report.runs import Run
    from acts_hough.report.sections.comparison import HEADERS, branch_times, comparison_rows

    run = Run.load(DATA)
    e = run.seeders["hough"]
    seed, ckf, total = branch_times(e)
    assert seed == e["seeding"]["time_per_event_s"]
    assert ckf == pytest.approx(seed + e["seeding"]["param_estimation_time_per_event_s"]
                                + e["tracking"]["time_per_event_s"])
    assert total > ckf
    rows = comparison_rows(run)
    assert all(len(r) == len(HEADERS) for r in rows)
    assert json.loads((DATA / "summary.json").read_text())["seeders"]["triplet_physmon"]["config"] == "physmon"
