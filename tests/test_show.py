"""``acts-hough show``: the pictures of one event, and markers that agree with the metrics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from acts_hough.cli import main
from acts_hough.hough.classifier import default_model_path
from acts_hough.show.cli import Drawing, make_pictures

from .conftest import EVENT_DISPLAY
from .test_dataset import _shards


def _pngs_ok(record, gallery=True):
    from pathlib import Path

    files = [record["files"]["plane"], *record["files"]["peaks"], *record["files"]["missed"]]
    files += [record["files"]["gallery"]] if gallery else []
    for f in files:
        data = Path(f).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000, f
    return files


def test_show_on_a_real_colliderml_event_agrees_with_process(tmp_path):
    src = EVENT_DISPLAY / "event_1.json"
    assert main(["process", str(src), "-o", str(tmp_path / "proc"), "-q"]) == 0
    metrics = json.loads((tmp_path / "proc" / "summary.json").read_text())["metrics"]["finding"]
    # the shard itself, every picture; the process run that read it, the plane and one
    # peak (the same drawing code: what is checked there is that the counts agree)
    for source, drawing in ((src, Drawing(per_group=4)), (tmp_path / "proc", Drawing(peaks=(0,), per_group=0))):
        rec = make_pictures(source, tmp_path / "pics", drawing)
        s, c = rec["slice"], rec["counts"]
        assert c["peaks"] == round(metrics["peaks_per_event_by_slice"][s]) > 0
        # as many true peaks drawn (true + their duplicates) as the metrics count
        assert c["true"] + c["duplicate"] == round(metrics["true_peaks_per_event_by_slice"][s])
        assert c["fake"] == c["peaks"] - c["true"] - c["duplicate"]
        fs = rec["fake_seeds"]
        assert fs["fake_peaks"] == c["fake"] and fs["seeds_pure"] <= fs["seeds_75pct_one_particle"] <= fs["with_a_seed"]
        assert sum(v["peaks"] for v in rec["by_category"].values()) == c["peaks"]
        assert s == int(np.argmax(metrics["peaks_per_event_by_slice"]))  # the busiest by default
        assert len(rec["files"]["peaks"]) == (3 if source == src else 1)
        _pngs_ok(rec, gallery=drawing.per_group > 0)
    # another slice, zoomed, a chosen peak, without the gallery
    rec = make_pictures(src, tmp_path / "zoom", Drawing(slice_index=3, peaks=(0,), phi_range=(-1, 1),
                                                        qpt_range=(-0.5, 0.5), per_group=0))
    assert rec["slice"] == 3 and rec["peaks_drawn"][0]["peak"] == 0 and "gallery" not in rec["files"]
    assert c["peaks"] and rec["counts"]["peaks"] == round(metrics["peaks_per_event_by_slice"][3])


def test_show_with_the_cnn_labels_kept_and_rejected(tmp_path):
    (hits, _), = _shards(tmp_path / "in", n=1, events=2, n_pileup=200)
    # a ColliderML-style shard (3 T): the network, trained at 2 T, runs only when forced
    with pytest.warns(UserWarning, match="forced to run where it was not trained"):
        rec = make_pictures(hits, tmp_path / "pics", Drawing(event=1, per_group=5),
                            named={"model": "small", "force_model": True})
    c = rec["counts"]
    assert rec["event"] == 1 and rec["classifier"] == str(default_model_path("small"))
    assert c["kept"] + c["rejected"] == c["peaks"]
    assert set(rec["gallery"]) == {"true, kept", "true, rejected", "fake, kept", "fake, rejected"}
    assert sum(len(v) for v in rec["gallery"].values()) > 0
    _pngs_ok(rec)


@pytest.mark.parametrize("argv, message", [
    (["nowhere.parquet"], "no such file or folder"),
    ([str(EVENT_DISPLAY / "event_1.json"), "--event", "99"], "has no event 99"),
    ([str(EVENT_DISPLAY / "event_1.json"), "--slice", "13"], "slice must be in 0..12"),
    ([str(EVENT_DISPLAY / "event_1.json"), "--peak", "100000"], "--peak must be in"),
    ([str(EVENT_DISPLAY)], "no summary.json"),
])
def test_show_names_what_is_wrong(argv, message, tmp_path, capsys):
    assert main(["show", *argv, "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err
