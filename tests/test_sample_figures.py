"""benchmarks/sample_figures.py's chain mode: the runs of one sample's events (with the
network, without it, the triplet) joined into one row of figures, and the runs that
are not of the same events refused."""

import copy
import json
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
RUN = REPO / "tests" / "data" / "chain_runs" / "ttbar"  # a hough,triplet chain run


@pytest.fixture(scope="module")
def sample_figures():
    sys.path.insert(0, str(REPO / "benchmarks"))
    try:
        import sample_figures
    finally:
        sys.path.remove(str(REPO / "benchmarks"))
    return sample_figures


def _run(tmp_path, name, edit):
    summary = copy.deepcopy(json.loads((RUN / "summary.json").read_text()))
    edit(summary)
    folder = tmp_path / name
    folder.mkdir()
    (folder / "summary.json").write_text(json.dumps(summary))
    return folder


def _no_network(summary):
    """The same events' Hough-only run with --model none: more fake seeds, a slower CKF."""
    del summary["seeders"]["triplet"]
    hough = summary["seeders"]["hough"]
    hough["engine"]["network"] = {"model": None, "runs": False, "reason": "--model none"}
    hough["tracking"]["efficiency"] -= 0.01
    hough["seeding"]["fake_seeds_per_event"] = 12.5
    hough["tracking"]["time_per_event_s"] *= 2.0


def _hough_only(summary):
    del summary["seeders"]["triplet"]
    summary["seeders"]["hough"]["seeding"]["fake_seeds_per_event"] = 10.0


def test_joined_runs_give_each_their_figures(tmp_path, sample_figures):
    with_net = _run(tmp_path, "net", _hough_only)
    none = _run(tmp_path, "none", _no_network)
    both = sample_figures.chain_figures(with_net, none, RUN)  # RUN: its triplet branch
    base = json.loads((RUN / "summary.json").read_text())["seeders"]
    hough, triplet = base["hough"]["tracking"]["efficiency"], base["triplet"]["tracking"]["efficiency"]
    assert both["runs"] == {"hough": str(with_net), "no network": str(none), "triplet": str(RUN)}
    assert both["triplet_ckf_efficiency"]["value"] == pytest.approx(triplet)
    assert both["hough_minus_triplet"]["value"] == pytest.approx(hough - triplet)
    assert both["hough_minus_triplet"]["error"] > 0
    assert both["network_minus_none"]["value"] == pytest.approx(0.01)
    assert both["fake_seeds_network_over_none"] == pytest.approx(0.8)
    assert both["ckf_time_network_over_none"] == pytest.approx(0.5)
    # one run of both seeders gives the same as the Hough run and the triplet run apart
    alone = sample_figures.chain_figures(RUN)
    assert alone["hough_minus_triplet"] == sample_figures.chain_figures(with_net, RUN)["hough_minus_triplet"]
    assert alone["network_minus_none"] is None


def test_runs_of_other_events_or_roles_refused(tmp_path, sample_figures):
    with_net = _run(tmp_path, "net", _hough_only)

    def other_seed(summary):
        _no_network(summary)
        summary["seed"] += 1

    with pytest.raises(SystemExit, match="not the events of"):
        sample_figures.chain_figures(with_net, _run(tmp_path, "other", other_seed))
    with pytest.raises(SystemExit, match="both give the triplet figures"):
        sample_figures.chain_figures(RUN, _run(tmp_path, "triplet", lambda s: s["seeders"].pop("hough")))
    with pytest.raises(SystemExit, match="ran no network; name the run with the network first"):
        sample_figures.chain_figures(_run(tmp_path, "none", _no_network), with_net)
    with pytest.raises(SystemExit, match="neither a Hough run without a network nor a triplet run"):
        sample_figures.chain_figures(RUN, _run(tmp_path, "empty", lambda s: s["seeders"].clear()))
    with pytest.raises(SystemExit, match="neither a Hough run without a network nor a triplet run"):
        sample_figures.chain_figures(with_net, _run(tmp_path, "net2", _hough_only))  # a rerun: nothing new
