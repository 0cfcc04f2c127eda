"""A dataset says what its events are (acts_hough.io.description): ``process`` and
``show`` seed a chain's dataset in the chain's field, not as ColliderML's 3 T files,
and refuse an option that contradicts the data."""

import json

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from acts_hough import HoughConfig, HoughSeeder
from acts_hough.cli import main
from acts_hough.dataset.outputs import shard_paths
from acts_hough.hough.classifier import ClassifierConfig
from acts_hough.io.dataset import write_dataset
from acts_hough.io.description import DESCRIPTION_KEY, read_description, shards_description
from acts_hough.io.events import event_space_points
from acts_hough.io.shards import discover_shards, read_shard
from acts_hough.io.synthetic import write_toy_shard
from acts_hough.seeder_config import build_data_config

#: what the ODD chain's dataset records (acts_hough.acts.fullchain.dataset_description)
ODD_2T = {"writer": "acts-hough chain", "detector": "odd", "bfield_tesla": 2.0, "preset": "none"}


def _described(folder, name="toy", description=ODD_2T, **kw):
    """A toy shard of 2 T events that says so (``description``; None: says nothing)."""
    return write_toy_shard(folder, name, n_events=3, description=description, bfield_tesla=2.0,
                           n_muons=6, n_pileup=20, **kw)


def _process(tmp_path, inputs, *options, out="out"):
    rc = main(["process", *map(str, inputs), "-o", str(tmp_path / out), "-j", "1", "-q", "--model", "none",
               *options])
    summary = tmp_path / out / "summary.json"
    return rc, json.loads(summary.read_text()) if summary.exists() else None


def test_the_chains_dataset_records_its_description_in_both_tables(tmp_path):
    rows = {7: ({"particle_id": [1, 2]}, {"x": [1.0, 2.0]}), 9: ({"particle_id": [3]}, {"x": [3.0]})}
    written = write_dataset(tmp_path, rows, ODD_2T)
    assert set(written) == {"particles", "tracker_hits"}
    for path in written.values():
        assert read_description(path) == ODD_2T
    assert shards_description(discover_shards([tmp_path])) == ODD_2T
    write_dataset(tmp_path / "bare", rows)  # as before: no description, as ColliderML's files
    assert shards_description(discover_shards([tmp_path / "bare"])) is None


def test_process_seeds_a_described_dataset_in_its_own_field(tmp_path):
    """Before, a chain's 2 T dataset was seeded as ColliderML's 3 T data, without a word."""
    _described(tmp_path / "described")
    _described(tmp_path / "bare", description=None)
    rc, described = _process(tmp_path, [tmp_path / "described"], out="described_out")
    assert rc == 0
    assert described["options"]["bfield_tesla"] == 2.0 and described["options"]["preset"] == "none"
    assert described["options"]["coarse_z"] is False
    assert described["hough_config"]["accumulator"]["bfield_tesla"] == 2.0
    rc, bare = _process(tmp_path, [tmp_path / "bare"], out="bare_out")
    assert rc == 0 and bare["options"]["bfield_tesla"] == 3.0 and bare["options"]["preset"] == "colliderml"
    # the seeds are the engine's in the events' own field (2 T, every point precise)
    shard, = discover_shards([tmp_path / "described"])
    seeder = HoughSeeder(HoughConfig(classifier=ClassifierConfig(model=None)))
    rows = pq.read_table(shard_paths(tmp_path / "described_out", shard.name)["seeds"]).to_pylist()
    for ev, row in zip(read_shard(shard), rows, strict=True):
        points, _, _ = event_space_points(ev, seeder.profile, "auto", False)
        res = seeder.run(points)
        assert row["seed_hits"] == [res.seeds.points_of(k).tolist() for k in range(len(res.seeds))]
    # and the 3 T reading of the same events gives other seeds
    assert bare["per_event"]["seeds"] != described["per_event"]["seeds"]


@pytest.mark.parametrize("option, words", [
    (["--bfield", "3"], "made in 2 T"),
    (["--preset", "colliderml"], "made in 2 T"),
    (["--set", "accumulator.bfield_tesla=3.0"], "made in 2 T"),
    (["--detector", "generic"], "of the 'odd' detector"),
])
def test_an_option_against_what_the_data_say_is_refused(tmp_path, capsys, option, words):
    _described(tmp_path / "in")
    rc, summary = _process(tmp_path, [tmp_path / "in"], *option)
    err = capsys.readouterr().err
    assert rc == 2 and summary is None, err
    assert words in err and "acts-hough chain" in err and "Traceback" not in err


def test_options_that_agree_with_the_data_are_taken(tmp_path):
    _described(tmp_path / "in")
    rc, summary = _process(tmp_path, [tmp_path / "in"], "--preset", "none", "--bfield", "2.0", "--set",
                           "peaks.threshold=6")
    assert rc == 0 and summary["hough_config"]["peaks"]["threshold"] == 6


def test_inputs_that_describe_their_events_differently_are_refused(tmp_path, capsys):
    _described(tmp_path / "in", "chain")
    _described(tmp_path / "in", "colliderml", description=None)
    rc, _ = _process(tmp_path, [tmp_path / "in"])
    err = capsys.readouterr().err
    assert rc == 2 and "describe their events differently" in err and "no description" in err


def test_a_malformed_description_is_a_clear_error(tmp_path, capsys):
    hits, _ = _described(tmp_path / "in")
    table = pq.read_table(hits)
    pq.write_table(table.replace_schema_metadata({DESCRIPTION_KEY: "{not json"}), hits)
    with pytest.raises(ValueError, match="not a description"):
        read_description(hits)
    rc, _ = _process(tmp_path, [tmp_path / "in"])
    err = capsys.readouterr().err
    assert rc == 2 and "not a description" in err and str(hits) in err and "Traceback" not in err


def test_a_description_naming_an_unknown_detector_is_refused():
    with pytest.raises(ValueError, match="odd-moved"):
        build_data_config({**ODD_2T, "detector": "odd-moved"})


def test_show_reads_a_described_shard_in_its_own_field(tmp_path):
    from acts_hough.show.source import open_event

    hits, _ = _described(tmp_path / "in")
    assert open_event(hits).config.accumulator.bfield_tesla == 2.0
    bare, _ = _described(tmp_path / "bare", description=None)
    assert open_event(bare).config.accumulator.bfield_tesla == 3.0


def test_an_empty_described_table_keeps_its_description(tmp_path):
    from acts_hough.io.description import description_metadata
    from acts_hough.io.writer import write_event_table

    path = write_event_table(tmp_path / "tracker_hits.parquet", [], description_metadata(ODD_2T))
    assert read_description(path) == ODD_2T
    assert pq.read_table(path).num_rows == 0 and pa.types.is_int64(pq.read_schema(path).field("event_id").type)
