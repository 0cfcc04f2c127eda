"""acts_hough.dataset: ColliderML-layout shards (acts_hough.io) in, seeds / peaks / metrics out."""

import json
import math
import pathlib

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from acts_hough import HoughSeeder, SpacePoints
from acts_hough.dataset.options import ProcessOptions
from acts_hough.dataset.outputs import shard_paths
from acts_hough.dataset.process import run
from acts_hough.dataset.worker import process_shard
from acts_hough.hough.metrics import PeakPerformance, evaluate_peaks
from acts_hough.io.colliderml import coarse_z_layers
from acts_hough.io.shards import discover_shards, read_shard
from acts_hough.io.strips import STEREO_HALF_ANGLE, endcap_long_strip_mask, strip_crossing
from acts_hough.io.synthetic import write_toy_shard
from acts_hough.seeder_config import build_config

from .conftest import EVENT_DISPLAY as DISPLAY
from .conftest import GEOMETRY_JSON, NEEDS_DASK, other_engine_warning

OPTIONS = ProcessOptions(build_config(preset_name="colliderml"), batch_events=2)


def _shards(folder, n=2, events=3, **kw):
    kw = {"n_muons": 4, "n_pileup": 30, **kw}
    return [write_toy_shard(folder, f"toy{k}", n_events=events, seed=k, first_event=10 * k, **kw)
            for k in range(n)]


def _tables(out):
    return {p.name: pq.read_table(p) for p in sorted((pathlib.Path(out) / "shards").glob("*.parquet"))}


def test_round_trip_matches_the_engine(tmp_path):
    (hits, parts), = _shards(tmp_path / "in", n=1, events=3)
    summary = run([hits], tmp_path / "out", OPTIONS, jobs=1, progress=False)
    assert summary["shards"] == {"total": 1, "done": 1, "skipped": 0, "failed": 0}
    assert summary["totals"]["events"] == 3 and summary["totals"]["truth_events"] == 3

    shard, = discover_shards([hits])
    assert shard.particles == str(parts)
    seeder = HoughSeeder(OPTIONS.config)
    seeds = pq.read_table(shard_paths(tmp_path / "out", shard.name)["seeds"]).to_pylist()
    peaks = pq.read_table(shard_paths(tmp_path / "out", shard.name)["peaks"]).to_pylist()
    perfs = []
    for ev, srow, prow in zip(read_shard(shard), seeds, peaks, strict=True):
        assert srow["event_id"] == prow["event_id"] == ev.event_id
        h = ev.hits
        # ColliderML's barrel long strips are coarse in z, its end-cap ones in r (the process preset)
        coarse = np.isin(h["volume_id"], [v for v, _ in coarse_z_layers(seeder.profile)])
        coarse_r = endcap_long_strip_mask(h["volume_id"], h["layer_id"], seeder.profile)
        sp = SpacePoints(h["x"], h["y"], h["z"], h["volume_id"], h["layer_id"], particle_id=h["particle_id"],
                         coarse_z=coarse, coarse_r=coarse_r)
        res = seeder.run(sp)
        assert len(srow["seed_hits"]) == len(res.seeds) > 0
        for k, hits_k in enumerate(srow["seed_hits"]):
            assert hits_k == res.seeds.points_of(k).tolist()
        np.testing.assert_allclose(srow["seed_qpt"], res.peaks.qpt[res.seeds.peak], rtol=1e-6)
        assert srow["seed_slice"] == res.peaks.slice[res.seeds.peak].tolist()
        assert [len(p) for p in prow["peak_hits"]] == np.diff(res.peaks.offsets).tolist()
        perfs.append(evaluate_peaks(res.peaks, sp, ev.particles, seeder.profile)["finding"])
    direct = PeakPerformance.concatenate(perfs).summary()
    got = summary["metrics"]["finding"]
    for key in ("technical_efficiency", "duplicate_rate", "fake_rate", "reconstructable_particles"):
        assert got[key] == pytest.approx(direct[key])
    assert got["technical_efficiency"] > 0.9
    on_disk = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert on_disk["metrics"]["finding"]["reconstructable_particles"] == direct["reconstructable_particles"]


def test_reader_keeps_the_colliderml_columns(tmp_path):
    (hits, _), = _shards(tmp_path, n=1, events=2)
    names = pq.read_schema(hits).names
    assert names[0] == "event_id"
    assert {"true_x", "time", "detector", "surface_id", "particle_id"} <= set(names)
    ev = next(read_shard(discover_shards([tmp_path])[0]))
    assert ev.particles is not None and len(ev.particles) == 34
    assert np.all(ev.particles.pt > 0) and ev.hits["particle_id"].dtype == np.uint64


def test_corrupt_and_incomplete_shards_are_reported_and_the_others_processed(tmp_path, capsys):
    from acts_hough.cli import main

    _shards(tmp_path / "in", n=2, events=2)
    bad = tmp_path / "in" / "tracker_hits" / "broken.tracker_hits.parquet"
    bad.write_bytes(b"PAR1 this is not parquet")
    t = pq.read_table(tmp_path / "in" / "tracker_hits" / "toy0.tracker_hits.parquet").drop(["layer_id"])
    pq.write_table(t, tmp_path / "in" / "tracker_hits" / "nolayer.tracker_hits.parquet")
    rc = main(["process", str(tmp_path / "in"), "-o", str(tmp_path / "out"), "-j", "1", "-q"])
    assert rc == 1
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["shards"]["done"] == 2 and summary["shards"]["failed"] == 2
    reasons = {pathlib.Path(f["file"]).name: f["reason"] for f in summary["failed_shards"]}
    assert "not a readable Parquet file" in reasons["broken.tracker_hits.parquet"]
    assert "missing column(s) layer_id" in reasons["nolayer.tracker_hits.parquet"]
    out = capsys.readouterr()
    assert "broken.tracker_hits.parquet" in out.out and "layer_id" in out.out
    assert len(_tables(tmp_path / "out")) == 4  # seeds + peaks of the two good shards


def test_resume_after_an_interrupted_run(tmp_path):
    _shards(tmp_path / "in", n=3, events=2)
    out = tmp_path / "out"
    first = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
    reference = _tables(out)
    # interrupt: the last shard lost its done marker, a half-written temporary is left
    shards = discover_shards([tmp_path / "in"])
    victim = shard_paths(out, shards[-1].name)
    victim["done"].unlink()
    stale = victim["seeds"].with_name(f".{victim['seeds'].name}.tmp-999")
    stale.write_bytes(b"partial")
    again = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
    assert again["shards"] == {"total": 3, "done": 1, "skipped": 2, "failed": 0}
    assert again["throughput"]["events_processed_now"] == 2
    assert not stale.exists()
    assert _tables(out).keys() == reference.keys()
    for k, t in _tables(out).items():
        assert t.equals(reference[k])
    assert again["metrics"]["finding"] == first["metrics"]["finding"]
    # other options: nothing is skipped
    other = ProcessOptions(build_config(preset_name="colliderml", settings=["peaks.threshold=7"]))
    with other_engine_warning():
        assert all(process_shard(s, out, other)["status"] == "done" for s in shards[:1])


def test_resume_redoes_shards_after_an_engine_or_model_change(tmp_path, monkeypatch):
    import acts_hough.dataset.options as proc

    _shards(tmp_path / "in", n=1, events=1)
    out = tmp_path / "out"
    run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
    (shard,) = discover_shards([tmp_path / "in"])
    assert process_shard(shard, out, OPTIONS)["status"] == "skipped"
    # the same options with another classifier model file: another fingerprint
    model = tmp_path / "m.onnx"
    model.write_bytes(b"one")
    with_model = ProcessOptions(build_config(preset_name="colliderml", settings=[f"classifier.model={model}"]))
    before = with_model.fingerprint()
    model.write_bytes(b"two")
    assert with_model.fingerprint() != before
    # the engine's code changed (here: its fingerprint): the shard is redone
    monkeypatch.setattr(proc, "engine_fingerprint", lambda config: "another engine")
    assert process_shard(shard, out, OPTIONS)["status"] == "done"


@pytest.mark.extra
def test_dask_local_cluster_matches_the_process_pool(tmp_path):
    distributed = pytest.importorskip("distributed", reason=NEEDS_DASK)
    _shards(tmp_path / "in", n=2, events=2)
    pool = run([tmp_path / "in"], tmp_path / "pool", OPTIONS, jobs=2, progress=False)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster:
        dask = run([tmp_path / "in"], tmp_path / "dask", OPTIONS,
                   scheduler=cluster.scheduler_address, progress=False)
    assert dask["shards"]["done"] == pool["shards"]["done"] == 2
    assert dask["throughput"]["workers"] == 2
    a, b = _tables(tmp_path / "pool"), _tables(tmp_path / "dask")
    assert a.keys() == b.keys() and len(a) == 4
    for k in a:
        assert a[k].equals(b[k]), k
    assert dask["metrics"] == pool["metrics"]


def test_chain_dataset_layout(tmp_path):
    """The chain's particles.parquet / tracker_hits.parquet (acts_hough/acts/outputs.py)."""
    (hits, parts), = _shards(tmp_path / "gen", n=1, events=2)
    h = pq.read_table(hits)
    p = pq.read_table(parts)
    run_dir = tmp_path / "chain"
    run_dir.mkdir()
    sp_index = pa.array([list(range(len(r))) for r in h.column("x").to_pylist()])
    chain_hits = h.select(["event_id", "x", "y", "z", "particle_id", "volume_id", "layer_id"])
    pq.write_table(chain_hits.append_column("space_point_index", sp_index), run_dir / "tracker_hits.parquet")
    pq.write_table(p.select(["event_id", "particle_id", "pdg_id", "charge", "mass", "energy",
                             "px", "py", "pz", "vx", "vy", "vz", "time"]), run_dir / "particles.parquet")
    summary = run([run_dir], tmp_path / "out", OPTIONS, jobs=1, progress=False)
    assert summary["shards"]["done"] == 1 and summary["totals"]["truth_events"] == 2
    assert summary["metrics"]["finding"]["technical_efficiency"] > 0.9


def test_strip_crossing_recovers_the_point():
    rng = np.random.default_rng(3)
    step = 2 * math.pi / 48
    axis = rng.integers(0, 48, 50) * step
    rho = rng.uniform(760, 880, 50)  # along the module axis
    w = rng.uniform(-40, 40, 50)  # across
    true = (rho * np.cos(axis) - w * np.sin(axis), rho * np.sin(axis) + w * np.cos(axis))
    centres = []
    for a in (axis - STEREO_HALF_ANGLE, axis + STEREO_HALF_ANGLE):  # near, far
        # the strip through the true point, its centre at rho = 820 along the axis
        t = (820.0 - rho) / np.cos(a - axis)
        centres.append((true[0] + t * np.cos(a), true[1] + t * np.sin(a)))
    x, y = strip_crossing(*centres[0], *centres[1])
    np.testing.assert_allclose(x, true[0], atol=1e-6)
    np.testing.assert_allclose(y, true[1], atol=1e-6)


def test_real_colliderml_events(tmp_path):
    """The seeder finds the particles above 1 GeV of three real ODD ttbar events (3 T)."""
    files = sorted(DISPLAY.glob("event_*.json"))
    summary = run(files, tmp_path / "out", OPTIONS, jobs=1, progress=False)
    assert summary["shards"]["done"] == 3
    m = summary["metrics"]["finding"]
    # 51 of 55 (event 0's vertex is at z = 196 mm: none of its particles counts);
    # the 4 lost: two with 7-8 hits that stop after 4 Hough layers, two that lose
    # energy (their hits fit pT 3.8 and 0.75 GeV, not the 4.5 and 1.5 given)
    assert m["reconstructable_particles"] == 55
    assert m["technical_efficiency"] >= 0.92
    assert summary["totals"]["strips_paired"] > 80  # end-cap long-strip pairs
    # layers derived from r / z agree with the ODD table of the shared geometry
    from acts_hough.io.event_display import read_event_display

    layers = json.loads(GEOMETRY_JSON.read_text())["layers"]
    ev = read_event_display(files[1])
    r = np.hypot(ev.hits["x"], ev.hits["y"])
    for lay in layers:
        m = (ev.hits["volume_id"] == lay["volume_id"]) & (ev.hits["layer_id"] == lay["layer_id"])
        if lay["kind"] == "barrel":
            assert np.all(np.abs(r[m] - lay["r_mm"]) < 25)
        else:
            assert np.all((ev.hits["z"][m] >= lay["sensor_z_min_mm"] - 1)
                          & (ev.hits["z"][m] <= lay["sensor_z_max_mm"] + 1))


def test_real_colliderml_events_run_without_a_network_trained_elsewhere(tmp_path):
    """Real Geant4 events at 3 T: the shipped network was trained at 2 T on the ODD, so
    the seeder runs without it, and the summary says so and why."""
    from acts_hough.hough.classifier import default_model_path

    files = sorted(DISPLAY.glob("event_*.json"))
    config = build_config(preset_name="colliderml")
    assert config.classifier.model == str(default_model_path())  # the one the engine would load
    with pytest.warns(UserWarning, match="not trained here .field 3 T, trained at 2 T"):
        assert HoughSeeder(config).classifier is None
    summary = run(files, tmp_path / "out", ProcessOptions(config, batch_events=2), jobs=1, progress=False)
    network = summary["options"]["network"]
    assert not network["runs"] and "field 3 T" in network["reason"] and network["model"].endswith(".onnx")
    finding, filtering = summary["metrics"]["finding"], summary["metrics"]["filtering"]
    assert filtering["peaks_per_event"] == finding["peaks_per_event"]


def test_real_colliderml_events_through_the_shipped_cnn_forced(tmp_path):
    """Forced to run at 3 T, which no training sample resembles (2 T, Fatras): the
    default network keeps every particle that has a seed."""
    from acts_hough.hough.metrics import evaluate_peak_selections
    from acts_hough.io.event_display import read_event_display
    from acts_hough.io.events import event_space_points

    files = sorted(DISPLAY.glob("event_*.json"))
    config = build_config(preset_name="colliderml", settings=["classifier.force=true"])
    with pytest.warns(UserWarning, match="forced to run where it was not trained"):
        assert HoughSeeder(config).classifier is not None
    summary = run(files, tmp_path / "out", ProcessOptions(config, batch_events=2), jobs=1, progress=False)
    assert summary["options"]["network"]["runs"]
    finding, filtering = summary["metrics"]["finding"], summary["metrics"]["filtering"]
    assert filtering["peaks_per_event"] < finding["peaks_per_event"]
    assert filtering["fake_rate"] <= finding["fake_rate"]
    seeder = HoughSeeder(config)
    found = {"finding": 0, "seeded": 0, "kept": 0}
    for f in files:
        ev = read_event_display(f)
        points, _, _ = event_space_points(ev, seeder.profile, "auto", coarse_z=True)
        r = seeder.run(points)
        seeded = np.zeros(len(r.peaks), bool)
        seeded[r.candidate_seeds.peak] = True
        m = evaluate_peak_selections(r.peaks, points, ev.particles, seeder.profile,
                                     {"finding": slice(None), "seeded": seeded, "kept": r.peaks.kept})
        for k, v in m.items():
            found[k] += int((v.particle_n_peaks > 0).sum())
    # the cleaning may leave a found particle without a seed; the network loses none that has one
    assert found["kept"] == found["seeded"] >= found["finding"] - 2
    assert found["seeded"] >= 45


def test_the_run_summary_adds_shards_as_the_concatenated_metrics_would(tmp_path):
    """summary.StageCounts (one shard's truth arrays at a time) gives exactly the
    figures of PeakPerformance.concatenate(every shard).summary()."""
    from acts_hough.dataset.outputs import STAGES, read_perf
    from acts_hough.dataset.summary import StageCounts

    _shards(tmp_path / "in", n=3, events=2)
    summary = run([tmp_path / "in"], tmp_path / "out", OPTIONS, jobs=1, progress=False)
    perfs = [read_perf(shard_paths(tmp_path / "out", sh.name)["perf"]) for sh in discover_shards([tmp_path / "in"])]
    n_slices = OPTIONS.config.slices.n_slices
    for stage in STAGES:
        whole = PeakPerformance.concatenate(p[stage] for p in perfs).summary(n_slices)
        counts = StageCounts(n_slices)
        for p in perfs:
            counts.add(p[stage])
        assert counts.summary() == whole == summary["metrics"][stage]
        assert whole["reconstructable_particles"] > 0 and whole["events"] == 6


def test_every_particle_found_in_the_real_colliderml_events_keeps_a_seed():
    """Issue 29's goal on the three real events: a particle that peak finding finds
    (a peak whose majority is its points) also has a seed of its own. Particle 377 of
    event 2 lost its seed to its end-cap strip pairs' r (test_seeds has the case)."""
    from acts_hough.hough.metrics import associate, reconstructable
    from acts_hough.io.event_display import read_event_display
    from acts_hough.io.events import event_space_points

    seeder = HoughSeeder(OPTIONS.config)
    n_found = 0
    for f in sorted(DISPLAY.glob("event_*.json")):
        ev = read_event_display(f)
        points, _, _ = event_space_points(ev, seeder.profile, "auto", coarse_z=True)
        res = seeder.run(points)
        wanted = set(np.asarray(ev.particles.particle_id, np.uint64)[reconstructable(ev.particles, points,
                                                                                      seeder.profile)].tolist())
        found = wanted & set(associate(res.peaks.offsets, res.peaks.rows, points.particle_id).tolist())
        seeded = wanted & set(associate(res.seeds.offsets, res.seeds.rows, points.particle_id).tolist())
        assert found <= seeded, (f.name, sorted(found - seeded))
        n_found += len(found)
    assert n_found == 52
