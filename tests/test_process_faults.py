"""Faults against ``acts-hough process`` (issue 17): bad options, bad shards, damaged
outputs, two runs on one folder, kills and a full disk.

The kill, two-run and worker tests start real ``acts-hough process`` subprocesses;
the full disk is a small tmpfs where the machine lets us mount one, else a file
size limit (RLIMIT_FSIZE), which fails writes the same way.
"""

from __future__ import annotations

import json
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest

from acts_hough.cli import main
from acts_hough.dataset.outputs import shard_paths
from acts_hough.dataset.process import run
from acts_hough.dataset.resume import LOCK_NAME, FolderLock
from acts_hough.io.schema import ShardError
from acts_hough.io.shards import discover_shards, read_shard

from .conftest import DATA, EVENT_DISPLAY, other_engine_warning, sigint_as_in_a_terminal
from .test_dataset import OPTIONS, _shards, _tables


def _process(*args):
    return main(["process", *map(str, args), "-q"])


def _summary(out):
    return json.loads((pathlib.Path(out) / "summary.json").read_text())


def _rewrite_column(path, name, change):
    """Rewrite one list column of a Parquet shard: ``change(k, values) -> values`` per event."""
    t = pq.read_table(path)
    rows = [change(k, np.asarray(v)) for k, v in enumerate(t.column(name).to_pylist())]
    i = t.schema.get_field_index(name)
    pq.write_table(t.set_column(i, name, pa.array([np.asarray(r).tolist() for r in rows])), path)


# ------------------------------------------------------------------ options


@pytest.mark.parametrize("chunk", ["-5", "0"])
def test_a_classifier_chunk_below_one_stops_before_any_event(chunk, tmp_path, capsys):
    rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", "--set", 'classifier.model="nominal"',
                  "--set", f"classifier.chunk={chunk}")
    assert rc == 2
    assert "chunk must be an integer >= 1" in capsys.readouterr().err
    assert not (tmp_path / "out" / "shards").exists()


@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "0", "-3"])
def test_a_field_that_is_not_finite_and_positive_is_refused(value, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", f"--bfield={value}")
    assert info.value.code == 2
    assert "--bfield" in capsys.readouterr().err


@pytest.mark.parametrize("setting, message", [
    ("accumulator.n_phi=abc", "expected an integer, got 'abc'"),
    ("peaks.threshold=2.5", "expected an integer, got 2.5"),
    ("seeds.one_per_layer=1", "expected true or false"),
    ("accumulator=3", "this is a section"),
    ("classifier.threshold=\"abc\"", "must be a number in"),
])
def test_a_setting_of_the_wrong_type_is_named(setting, message, tmp_path, capsys):
    rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", "--set", setting)
    err = capsys.readouterr().err
    assert rc == 2 and message in err and "Traceback" not in err


@pytest.mark.parametrize("setting, message", [
    # issue 28: NaN and Infinity from JSON passed every check written as ``value < low``
    ("slices.z0_max_mm=NaN", "expected a finite number, got nan"),
    ("slices.half_width=NaN", "expected a finite number, got nan"),
    ("seeds.theta_tolerance=NaN", "expected a finite number, got nan"),
    ("accumulator.qpt_max=Infinity", "expected a finite number, got inf"),
    ("ridges.qpt_window=NaN", "expected a finite number, got nan"),
    ("slices.centres=[0, NaN]", "slices.centres must be a finite number, got nan"),
    # and values out of range were taken without a word
    ("rz.min_layers=0", "rz.min_layers must be >= 3 and <= 255, got 0"),
    ("seeds.coarse_z_mm=-1", "seeds.coarse_z_mm must be >= 0, got -1.0"),
    ("slices.excluded_pixel_barrel_layers=-5", "slices.excluded_pixel_barrel_layers must be >= 0, got -5"),
    ("classifier.n_threads=500", "classifier n_threads must be at most 256, got 500"),
])
def test_a_setting_that_is_not_finite_or_out_of_range_stops_before_any_event(setting, message, tmp_path,
                                                                              capsys):
    rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", "--set", setting)
    err = capsys.readouterr().err
    assert rc == 2 and f"--set {setting!r}: {message}" in err and "Traceback" not in err, err
    assert not (tmp_path / "out" / "shards").exists()


@pytest.mark.parametrize("option", ["--threads", "-j"])
def test_a_thread_or_worker_count_beyond_the_bound_is_refused(option, tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", option, "100000")
    assert info.value.code == 2 and "must be at most 256, got 100000" in capsys.readouterr().err


@pytest.mark.parametrize("damage", ["truncated", "not json", "missing"])
def test_a_broken_model_stops_process_with_one_message(damage, tmp_path, capsys):
    from acts_hough.hough.classifier import default_model_path

    model = tmp_path / "m.onnx"
    src = default_model_path("small")
    if damage == "truncated":
        model.write_bytes(src.read_bytes()[:5000])
    elif damage == "not json":
        model.write_bytes(src.read_bytes())
        model.with_suffix(".json").write_text("{threshold: 0.5")
    rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", "-j", "1",
                  "--set", f'classifier.model="{model}"')
    err = capsys.readouterr().err
    assert rc == 2 and "Traceback" not in err and "m." in err
    assert {"truncated": "not a loadable ONNX model", "not json": "is not valid JSON",
            "missing": "not found"}[damage] in err


def test_output_folders_that_cannot_be_made_or_written(tmp_path, capsys):
    src = EVENT_DISPLAY / "event_1.json"
    a_file = tmp_path / "file"
    a_file.write_text("x")
    cases = [(a_file / "out", "is a file"), (a_file, "is not a folder")]
    if os.geteuid() == 0:  # root writes anywhere a mode allows: use places no one can write
        cases += [(pathlib.Path("/proc/acts-hough-out"), "cannot create"),
                  (pathlib.Path("/proc/self"), "cannot write to")]
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        cases += [(locked / "out", "cannot create"), (locked, "cannot write to")]
    for out, message in cases:
        assert _process(src, "-o", out) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err, (out, err)


# ------------------------------------------------------------------- shards


def test_a_shard_whose_events_all_failed_is_failed_not_done(tmp_path, capsys):
    (hits, _), = _shards(tmp_path / "in", n=1, events=2)
    _rewrite_column(hits, "x", lambda k, v: np.full(len(v), np.nan))
    assert _process(tmp_path / "in", "-o", tmp_path / "out", "-j", "1") == 1
    s = _summary(tmp_path / "out")
    assert s["shards"]["failed"] == 1 and s["shards"]["done"] == 0
    assert "all 2 events failed" in s["failed_shards"][0]["reason"]
    assert "non-finite" in s["failed_shards"][0]["reason"]
    shard, = discover_shards([hits])
    assert not shard_paths(tmp_path / "out", shard.name)["done"].exists()  # retried next run
    assert "all 2 events failed" in capsys.readouterr().out


@pytest.mark.parametrize("damage, message", [
    ("not parquet", "not a readable Parquet file"),
    ("no layer_id", "tracker_hits: missing column(s) layer_id"),
    ("particles without px", "particles: missing column(s) px"),
])
def test_a_run_whose_every_shard_is_unusable_stops_before_any_work_naming_the_file(damage, message, tmp_path,
                                                                                   capsys):
    """Issue 28: each shard's schema is checked up front (before: exit 1, per shard)."""
    (hits, parts), = _shards(tmp_path / "in", n=1, events=1)
    if damage == "not parquet":
        hits.write_bytes(b"PAR1 this is not parquet")
    else:
        path, column = (hits, "layer_id") if damage == "no layer_id" else (parts, "px")
        pq.write_table(pq.read_table(path).drop([column]), path)
    assert _process(tmp_path / "in", "-o", tmp_path / "out") == 2
    err = capsys.readouterr().err
    assert f"no usable shard: {hits if damage != 'particles without px' else parts}: {message}" in err, err
    assert not (tmp_path / "out" / "shards").exists()


def test_failed_events_make_a_nonzero_exit_and_are_listed(tmp_path):
    (hits, _), = _shards(tmp_path / "in", n=1, events=3)
    # one event with a layer id beyond 16 bits: before, it became another volume's layer
    _rewrite_column(hits, "layer_id", lambda k, v: v.astype(np.int64) + (65536 if k == 1 else 0))
    assert _process(tmp_path / "in", "-o", tmp_path / "out", "-j", "1") == 1
    s = _summary(tmp_path / "out")
    assert s["shards"]["done"] == 1 and s["totals"]["events"] == 2
    (fe,) = s["failed_events"]
    assert fe["event_id"] == 1 and "layer_id" in fe["reason"] and "out of range" in fe["reason"]


@pytest.mark.parametrize("which", ["tracker_hits", "particles"])
def test_duplicate_event_ids_fail_the_shard(which, tmp_path):
    (hits, parts), = _shards(tmp_path / "in", n=1, events=2)
    path = hits if which == "tracker_hits" else parts
    t = pq.read_table(path)
    pq.write_table(pa.concat_tables([t, t.slice(0, 1)]), path)
    assert _process(tmp_path / "in", "-o", tmp_path / "out", "-j", "1") == 1
    (failed,) = _summary(tmp_path / "out")["failed_shards"]
    assert f"{which}: event_id 0 appear(s) in more than one row" in failed["reason"]


# ------------------------------------------------------------ ids (issue 28)


def _rewrite_event_ids(path, ids):
    t = pq.read_table(path)
    pq.write_table(t.set_column(t.schema.get_field_index("event_id"), "event_id", pa.array(ids)), path)


def _first_event_error(path):
    shard, = discover_shards([path])
    with pytest.raises(ShardError) as info:
        list(read_shard(shard))
    return str(info.value)


@pytest.mark.parametrize("which, ids, message", [
    ("tracker_hits", [1.2, 1.7], "tracker_hits: event_id must hold integers, got 1.2 (2 value(s))"),
    ("particles", [0.0, 0.5], "particles: event_id must hold integers, got 0.5"),
    ("tracker_hits", [None, 1], "tracker_hits: event_id has 1 null row(s)"),
    ("tracker_hits", [-1, 1], "tracker_hits: event_id must be >= 0, got -1"),
])
def test_event_ids_that_are_not_whole_numbers_fail_the_shard(which, ids, message, tmp_path):
    """Before: 1.2 and 1.7 both became event 1, matched to event 1's particles, exit 0."""
    (hits, parts), = _shards(tmp_path / "in", n=1, events=2)
    _rewrite_event_ids(hits if which == "tracker_hits" else parts, ids)
    assert message in _first_event_error(hits)


@pytest.mark.parametrize("which, change, message", [
    ("particles", lambda v: np.r_[-3, v[1:]], "particles: event 0: particle_id must be >= 0, got -3"),
    ("particles", lambda v: np.r_[np.nan, v[1:]], "particles: event 0: particle_id must hold integers, "
                                                   "got null or NaN"),
    ("particles", lambda v: np.r_[v[1], v[1:]], "particles: event 0: particle_id 2 appears 2 times"),
    ("particles", lambda v: np.array([None, *v[1:]], object), "particle_id must hold integers, got null"),
    ("tracker_hits", lambda v: np.r_[0.5, v[1:]], "tracker_hits: event 0: particle_id must hold integers, "
                                                  "got 0.5"),
])
def test_particle_ids_that_are_null_nan_negative_or_repeated_fail_the_shard(which, change, message, tmp_path):
    """Before: negative ids made the noise id a reconstructable particle, null and NaN
    ones became 2**63, a repeated id changed the reconstructable count, without a word."""
    (hits, parts), = _shards(tmp_path / "in", n=1, events=2)
    _rewrite_column(hits if which == "tracker_hits" else parts, "particle_id",
                    lambda k, v: change(v) if k == 0 else v)
    assert message in _first_event_error(hits)


def test_a_bad_id_fails_its_shard_and_the_others_go_on(tmp_path):
    (hits, _), _ = _shards(tmp_path / "in", n=2, events=1)
    _rewrite_event_ids(hits, [0.5])
    assert _process(tmp_path / "in", "-o", tmp_path / "out", "-j", "1") == 1
    s = _summary(tmp_path / "out")
    assert s["shards"]["done"] == 1 and "event_id must hold integers" in s["failed_shards"][0]["reason"]


def test_particles_whose_event_ids_match_no_event_give_a_warning(tmp_path, capsys):
    (hits, parts), = _shards(tmp_path / "in", n=1, events=1)
    _rewrite_event_ids(parts, [100])
    assert _process(tmp_path / "in", "-o", tmp_path / "out", "-j", "1") == 0
    s = _summary(tmp_path / "out")
    assert s["totals"]["truth_events"] == 0 and s["totals"]["events_without_particles"] == 1
    (w,) = s["warnings"]
    assert w["file"] == str(parts) and "1 of the 1 events" in w["warning"]
    assert "warning:" in capsys.readouterr().out


def test_the_noise_id_in_a_particle_table_is_no_particle(tmp_path):
    (hits, parts), = _shards(tmp_path / "in", n=1, events=1)
    _rewrite_column(parts, "particle_id", lambda k, v: np.r_[0, v[1:]])
    shard, = discover_shards([hits])
    ev, = read_shard(shard)
    assert 0 not in ev.particles.particle_id and len(ev.particles) == len(pq.read_table(parts)["px"][0]) - 1


def _event_display(tmp_path, edit):
    data = json.loads((EVENT_DISPLAY / "event_1.json").read_text())
    edit(data)
    path = tmp_path / "event.json"
    path.write_text(json.dumps(data))
    return path


def test_a_fractional_event_display_id_is_refused(tmp_path):
    path = _event_display(tmp_path, lambda d: d["metadata"].update(event_id=3.9))  # before: event 3
    assert "metadata.event_id must hold integers, got 3.9" in _first_event_error(path)


def test_a_hit_in_an_unknown_volume_is_dropped_and_counted_not_the_event(tmp_path):
    """Before: its layer id -1 was refused as out of range, which failed the event."""
    path = _event_display(tmp_path, lambda d: d["all_tracker_hits"][0].update(volume_id=99))
    assert _process(path, "-o", tmp_path / "out", "-j", "1", "--model", "none") == 0
    s = _summary(tmp_path / "out")
    assert s["totals"]["events"] == 1 and s["totals"]["hits_dropped"] >= 1


@pytest.mark.parametrize("jobs", ["1", "2"])
@pytest.mark.parametrize("model, card, message", [
    ("nan_output", None, "NaN or infinite outputs"),
    ("float64_image", None, "input 'image' is tensor(double)"),  # issue 28: failed every event
    ("good", '{"engine": "v2"}', "engine must be a JSON object"),  # issue 28: a traceback
])
def test_a_broken_model_or_card_stops_before_any_shard_naming_the_file(model, card, message, jobs, tmp_path,
                                                                      capsys):
    path = tmp_path / f"{model}.onnx"
    path.write_bytes((DATA / "broken_models" / f"{model}.onnx").read_bytes())
    if card is not None:
        path.with_suffix(".json").write_text(card)
    rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out", "-j", jobs,
                  "--set", f'classifier.model="{path}"')
    err = capsys.readouterr().err
    assert rc == 2 and message in err and f"{model}." in err and "Traceback" not in err, err
    assert not (tmp_path / "out" / "shards").exists()


def test_a_model_giving_nan_on_real_windows_fails_its_events_with_the_reason(tmp_path):
    """It passes the start-up check (NaN only where a window has hits): each event is
    checked still."""
    with other_engine_warning():
        rc = _process(EVENT_DISPLAY / "event_1.json", "-o", tmp_path / "out",
                      "--set", f'classifier.model="{DATA / "broken_models" / "nan_on_hits.onnx"}"')
    assert rc == 1
    (failed,) = _summary(tmp_path / "out")["failed_shards"]
    assert "NaN or infinite outputs" in failed["reason"]


# ------------------------------------------------------------------- resume


@pytest.mark.parametrize("damage", ["truncate seeds", "truncate perf", "delete perf", "flip a byte of peaks",
                                    "truncate done"])
def test_resume_redoes_a_shard_whose_outputs_were_damaged(damage, tmp_path):
    _shards(tmp_path / "in", n=2, events=2)
    out = tmp_path / "out"
    first = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
    reference = _tables(out)
    victim = shard_paths(out, discover_shards([tmp_path / "in"])[0].name)
    verb, what = damage.split()[0], damage.split()[-1]
    path = victim[what]
    data = path.read_bytes()
    if verb == "truncate":
        path.write_bytes(data[: len(data) // 2])
    elif verb == "delete":
        path.unlink()
    else:
        path.write_bytes(data[:100] + bytes([data[100] ^ 1]) + data[101:])
    again = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
    assert again["shards"] == {"total": 2, "done": 1, "skipped": 1, "failed": 0}
    assert again["metrics"] == first["metrics"]
    for k, t in _tables(out).items():
        assert t.equals(reference[k])


def test_resume_redoes_the_shards_of_another_model_card(tmp_path):
    """Issue 28: a card's working point edited from 0.04 to 0.99, and the rerun kept the
    outputs of the old one ("1 already done")."""
    from acts_hough.hough.classifier import default_model_path

    _shards(tmp_path / "in", n=1, events=1)
    model = tmp_path / "m.onnx"
    model.write_bytes(default_model_path().read_bytes())
    card = json.loads(default_model_path().with_suffix(".json").read_text())
    args = (tmp_path / "in", "-o", tmp_path / "out", "-j", "1", "--model", model)
    for threshold, expected in ((0.04, "done"), (0.04, "skipped"), (0.99, "done")):
        model.with_suffix(".json").write_text(json.dumps({**card, "threshold": threshold}))
        assert _process(*args) == 0
        assert _summary(tmp_path / "out")["shards"][expected] == 1, (threshold, expected)


def test_an_output_folder_inside_the_inputs_is_not_read_back(tmp_path):
    """Issue 28: on the rerun its own summary.json, done.json, seeds and peaks were new
    shards (exit 1, bogus failed shards); another run's output folder there too."""
    _shards(tmp_path / "in", n=1, events=1)
    for out, expected in ((tmp_path / "in" / "out", "done"), (tmp_path / "in" / "out", "skipped"),
                          (tmp_path / "in" / "other", "done")):
        assert _process(tmp_path / "in", "-o", out, "-j", "1", "--model", "none") == 0
        assert _summary(out)["shards"] == {"total": 1, "done": 0, "skipped": 0, "failed": 0, expected: 1}


def test_a_second_run_on_a_busy_folder_is_refused_and_leaves_the_first_alone(tmp_path, capsys):
    _shards(tmp_path / "in", n=1, events=1)
    out = tmp_path / "out"
    out.mkdir()
    stale = out / "shards" / ".x.seeds.parquet.tmp-1"
    stale.parent.mkdir()
    stale.write_bytes(b"the first run's file")
    with FolderLock(out):  # the first run
        assert _process(tmp_path / "in", "-o", out) == 2
        err = capsys.readouterr().err
        assert "in use by another acts-hough process run (pid" in err
        assert stale.exists()
    assert _process(tmp_path / "in", "-o", out) == 0  # free again: the leftovers go
    assert not stale.exists()


# ------------------------------------------------ real processes: kill, workers


def _start(inputs, out, *extra):
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    return subprocess.Popen([sys.executable, "-m", "acts_hough.cli", "process", str(inputs), "-o", str(out),
                             "-q", *extra], stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env,
                            start_new_session=True, preexec_fn=sigint_as_in_a_terminal)


def _wait_for(predicate, timeout, what):
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def _children(pid):
    """Direct children of pid (Linux /proc)."""
    out = []
    for d in pathlib.Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid):
    try:
        stat = pathlib.Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_at_random_points_then_resume_gives_identical_outputs(tmp_path):
    """Two runs on one folder are refused while the first works; a kill -9 of the first
    at a random moment (seeded), then a resume, gives the outputs of an uninterrupted run."""
    _shards(tmp_path / "in", n=8, events=3, n_pileup=150)
    reference_out = tmp_path / "reference"
    reference = run([tmp_path / "in"], reference_out, OPTIONS, jobs=1, progress=False)
    rng = np.random.default_rng(17)
    for trial in range(2):
        out = tmp_path / f"out{trial}"
        first = _start(tmp_path / "in", out, "-j", "1", "--batch-events", "2")
        lock = out / LOCK_NAME
        _wait_for(lambda lock=lock, pid=first.pid: lock.is_file() and f"pid {pid}" in lock.read_text(), 120,
                  "the first run")
        second = _start(tmp_path / "in", out, "-j", "1")
        _, err = second.communicate(timeout=120)
        assert second.returncode == 2 and b"in use by another acts-hough process run" in err
        # the moment is a point of the run (after k shards, part-way into the next), not
        # of the clock, which a fast or warm machine would have passed (issue 28: flaky)
        k = int(rng.integers(0, 4))
        _wait_for(lambda out=out, k=k, first=first: len(list((out / "shards").glob("*.done.json"))) >= k
                  or first.poll() is not None, 120, f"{k} shards done")
        time.sleep(rng.uniform(0.0, 0.2))
        killed = first.poll() is None
        if killed:
            first.send_signal(signal.SIGKILL)
        first.communicate(timeout=30)  # reads and closes its pipes
        # what the kill left: the resume does exactly the shards without their record
        # (a fast machine may have finished them all before the kill)
        n_left = 8 - len(list((out / "shards").glob("*.done.json")))
        assert n_left == 0 or killed
        again = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
        assert again["shards"]["failed"] == 0 and again["shards"]["total"] == 8
        assert again["shards"]["done"] == n_left and again["shards"]["skipped"] == 8 - n_left
        assert again["metrics"] == reference["metrics"]
        assert _tables(out).keys() == _tables(reference_out).keys()
        for k, t in _tables(out).items():
            assert t.equals(_tables(reference_out)[k])
        assert not list((out / "shards").glob(".*.tmp-*"))


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_workers_end_when_their_parent_is_killed(tmp_path):
    _shards(tmp_path / "in", n=4, events=4)
    proc = _start(tmp_path / "in", tmp_path / "out", "-j", "2")
    _wait_for(lambda: len(_children(proc.pid)) >= 2, 120, "two workers")
    workers = _children(proc.pid)
    time.sleep(1.0)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)  # reads and closes its pipes
    _wait_for(lambda: not any(_alive(w) for w in workers), 30, "the workers to end")


def _workers(pid):
    """The pool workers among the children of ``pid`` (not multiprocessing's resource tracker)."""
    def cmdline(k):
        try:
            return pathlib.Path(f"/proc/{k}/cmdline").read_bytes()
        except OSError:
            return b""
    return [k for k in _children(pid) if b"spawn_main" in cmdline(k)]


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_killed_worker_fails_no_other_shard(tmp_path):
    """Issue 28: one worker of a -j 2 run killed (as the OOM killer would) failed every
    queued shard with BrokenProcessPool. The pool is rebuilt, the shards it held redone."""
    _shards(tmp_path / "in", n=3, events=1)
    proc = _start(tmp_path / "in", tmp_path / "out", "-j", "2")
    _wait_for(lambda: len(_workers(proc.pid)) >= 2, 120, "two workers")
    os.kill(_workers(proc.pid)[0], signal.SIGKILL)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err.decode()
    assert _summary(tmp_path / "out")["shards"] == {"total": 3, "done": 3, "skipped": 0, "failed": 0}


@pytest.mark.slow
@pytest.mark.timing  # its 3 s bound holds on an idle machine, not beside other tests
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("jobs, target, signum", [("1", "parent", signal.SIGTERM), ("2", "group", signal.SIGINT)])
def test_ctrl_c_stops_at_once_with_the_summary_of_what_was_done(jobs, target, signum, tmp_path):
    """Issue 28: at -j 2 a SIGINT to the parent let every queued shard run, then gave a
    traceback and no summary; at -j 1 a traceback. ``group``: the terminal's Ctrl-C,
    which reaches the workers too (they leave it to the parent, which ends them);
    SIGTERM, a batch system's stop, is taken the same way (exit 143)."""
    # enough work that the run cannot end on its own before the signal's effect is seen
    n_shards = 8 if jobs == "2" else 4
    _shards(tmp_path / "in", n=n_shards, events=6, n_pileup=150)
    out = tmp_path / "out"
    proc = _start(tmp_path / "in", out, "-j", jobs, "--batch-events", "2")
    lock = out / LOCK_NAME
    _wait_for(lambda: lock.is_file() and f"pid {proc.pid}" in lock.read_text(), 120, "the run")
    if jobs == "2":
        _wait_for(lambda: len(_workers(proc.pid)) >= 2, 120, "two workers")
    time.sleep(0.3)
    assert proc.poll() is None, "the run ended before the signal: give it more work"
    t0 = time.monotonic()
    os.killpg(proc.pid, signum) if target == "group" else proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert time.monotonic() - t0 < 3.0
    assert proc.returncode == 128 + signum and b"interrupted" in err and b"Traceback" not in err, err.decode()
    s = _summary(out)
    assert s["interrupted"] and s["shards"]["done"] + s["shards"]["failed"] == n_shards and s["shards"]["failed"] >= 1
    files = {p.name for p in (out / "shards").glob("*")}  # none when the workers had written nothing
    assert not [f for f in files if ".tmp-" in f]  # nothing half written
    for f in files:  # and no output that its done record does not vouch for
        assert f.rsplit(".", 2)[0] + ".done.json" in files, f
    if jobs == "1":  # the resume of what was left (the same at -j 2)
        again = run([tmp_path / "in"], out, OPTIONS, jobs=1, progress=False)
        assert again["shards"]["failed"] == 0 and again["shards"]["skipped"] == s["shards"]["done"]


def _signal_taken(signum):
    """What the handler of acts_hough.signals does when ``signum`` arrives: the raised stop."""
    from acts_hough import signals

    try:
        signals._raise_stopped(signum, None)
    except KeyboardInterrupt as stop:
        return stop


def test_a_stop_signal_taken_inside_a_kernel_stops_the_shard_instead_of_failing_it(tmp_path, monkeypatch):
    """A signal that arrives while the engine's compiled call runs surfaces as a
    SystemError caused by the Stopped (seen at -j 1 under SIGTERM): the shard is not
    reported failed for it, the stop goes on to the run, whose summary says interrupted."""
    import acts_hough.dataset.worker as worker
    from acts_hough import signals

    monkeypatch.setattr(signals, "_taken", [])  # what this test's signal leaves is its own

    def kernel_returned_with_the_signal(*args, **kwargs):
        raise SystemError("CPUDispatcher(...) returned a result with an exception set") \
            from _signal_taken(signal.SIGTERM)

    _shards(tmp_path / "in", n=2, events=2)
    monkeypatch.setattr(worker, "_seed_events", kernel_returned_with_the_signal)
    with pytest.raises(signals.Stopped):
        run([tmp_path / "in"], tmp_path / "out", OPTIONS, jobs=1, progress=False)
    s = _summary(tmp_path / "out")
    assert s["interrupted"] and s["shards"]["done"] == 0
    assert not list((tmp_path / "out" / "shards").glob("*.tmp-*"))


def test_a_stop_signal_a_library_swallowed_still_stops_the_run_after_the_event(tmp_path, monkeypatch):
    """CI, -j 1 under SIGTERM: the signal arrived while numba loaded awkward's plugin, whose
    import turned the exception into an ImportError that numba only warned about; the run
    went on to the end and exited 0. The signal is recorded and raised again after the event."""
    import acts_hough.dataset.worker as worker
    from acts_hough import signals

    monkeypatch.setattr(signals, "_taken", [])
    seen = []

    def event_during_which_a_library_swallowed_the_signal(ev, seeder, options):
        seen.append(ev.event_id)
        if len(seen) == 2:
            _signal_taken(signal.SIGTERM)  # raised, caught and dropped by the "library"
        return original(ev, seeder, options)

    original = worker.process_event
    _shards(tmp_path / "in", n=2, events=3)
    monkeypatch.setattr(worker, "process_event", event_during_which_a_library_swallowed_the_signal)
    with pytest.raises(signals.Stopped):
        run([tmp_path / "in"], tmp_path / "out", OPTIONS, jobs=1, progress=False)
    assert len(seen) == 2  # not one event more
    s = _summary(tmp_path / "out")
    assert s["interrupted"] and s["shards"]["done"] == 0 and s["shards"]["failed"] == 2
    assert not list((tmp_path / "out" / "shards").glob("*.tmp-*"))


def test_a_command_after_a_stopped_one_starts_clean(monkeypatch):
    """In one process (a notebook, these tests), the stop a command ended on is not
    raised again in the next command."""
    from acts_hough import cli, signals

    monkeypatch.setattr(signals, "_taken", [])
    monkeypatch.setattr(cli, "build_parser", lambda argv: (_ for _ in ()).throw(_signal_taken(signal.SIGTERM)))
    assert cli.main(["process"]) == 128 + signal.SIGTERM
    signals.raise_if_stopped()  # nothing left


# ---------------------------------------------------------------- full disk


def _small_tmpfs(path, size):
    """Mount a tmpfs of ``size`` at path; False where this machine does not allow it."""
    if os.geteuid() != 0 or not sys.platform.startswith("linux"):
        return False
    path.mkdir(parents=True, exist_ok=True)
    return subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                          capture_output=True).returncode == 0


def _file_size_limit(limit):
    def apply():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past the limit then fails with EFBIG
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


@pytest.mark.slow
def test_a_full_disk_fails_shard_by_shard_without_a_traceback_and_resumes(tmp_path):
    _shards(tmp_path / "in", n=3, events=2)
    out = tmp_path / "disk"
    mounted = _small_tmpfs(out, "24k")
    try:
        cmd = [sys.executable, "-m", "acts_hough.cli", "process", str(tmp_path / "in"), "-o", str(out),
               "-q", "-j", "1"]
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=300,
                             preexec_fn=None if mounted else _file_size_limit(6000))
        assert res.returncode in (1, 2), res.stderr
        assert "Traceback" not in res.stderr, res.stderr
        full = "No space left on device" if mounted else "File too large"
        assert full in res.stdout + res.stderr
        assert res.stderr.count("FAILED") + res.stdout.count("failed:") >= 2  # every shard was tried
        assert not list((out / "shards").glob(".*.tmp-*"))  # no temporary file left behind
        if mounted:  # room again: the resume finishes the work
            subprocess.run(["mount", "-o", "remount,size=16m", str(out)], check=True)
        again = run([tmp_path / "in"], out if mounted else tmp_path / "roomy", OPTIONS, jobs=1, progress=False)
        assert again["shards"]["failed"] == 0 and again["shards"]["total"] == 3
    finally:
        if mounted:
            subprocess.run(["umount", str(out)], check=False)
