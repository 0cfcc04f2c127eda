"""Packaging: every third-party import is declared, extras fail with a clear message,
and the command line a user meets first behaves."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from .conftest import NEEDS_TRAIN, REPO

#: import names that differ from their distribution's name
IMPORT_NAMES = {"pyacts": {"acts"}, "dask": {"dask", "distributed"}}
SOURCE_FOLDERS = ("acts_hough", "scripts", "benchmarks")


def _requirement_name(req: str) -> str:
    return re.split(r"[\s\[<>=!~;]", req, maxsplit=1)[0].lower().replace("-", "_")


def declared_imports() -> tuple[set, dict]:
    """(import names of the core requirements, {import name: extra}) from pyproject.toml."""
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]

    def names(reqs):
        out = set()
        for r in reqs:
            n = _requirement_name(r)
            out |= IMPORT_NAMES.get(n, {n})
        return out

    core = names(project["dependencies"])
    extras = {}
    for extra, reqs in project["optional-dependencies"].items():
        for n in names(reqs):
            extras.setdefault(n, extra)
    return core, extras


def third_party_imports():
    """{(file, top-level module)} of every absolute import in the project's sources."""
    local = {p.stem for folder in SOURCE_FOLDERS for p in (REPO / folder).glob("*.py")}
    found = set()
    for folder in SOURCE_FOLDERS:
        for path in (REPO / folder).rglob("*.py"):
            tree = ast.parse(path.read_text(), filename=str(path))
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    mods = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    mods = [node.module]
                else:
                    continue
                for m in mods:
                    top = m.split(".")[0]
                    if top in sys.stdlib_module_names or top == "acts_hough" or top in local:
                        continue
                    found.add((str(path.relative_to(REPO)), top))
    return found


def test_every_third_party_import_is_declared():
    core, extras = declared_imports()
    undeclared = sorted((f, m) for f, m in third_party_imports() if m not in core and m not in extras)
    assert not undeclared, f"imports declared nowhere in pyproject.toml: {undeclared}"


def test_the_extras_registry_matches_pyproject():
    """acts_hough.extras names the extra pyproject.toml puts each optional package in."""
    from acts_hough.extras import EXTRA_OF

    core, extras = declared_imports()
    for module, extra in EXTRA_OF.items():
        assert module not in core and extras.get(module) == extra, module
    optional_used = {m for _, m in third_party_imports() if m not in core}
    assert optional_used <= set(EXTRA_OF), optional_used - set(EXTRA_OF)


def test_the_check_catches_an_undeclared_import(tmp_path, monkeypatch):
    """The parser sees imports inside functions too (as the optional ones are)."""
    tree = ast.parse("def f():\n    import scipy.stats\n    from optuna import samplers\n")
    mods = {n.names[0].name if isinstance(n, ast.Import) else n.module
            for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))}
    assert mods == {"scipy.stats", "optuna"}
    core, extras = declared_imports()
    assert "scipy" not in core and "scipy" not in extras


@pytest.mark.parametrize("module, extra", [("torch", "train"), ("optuna", "search"),
                                           ("distributed", "dask")])
def test_a_missing_extra_names_its_install_line(monkeypatch, module, extra):
    from acts_hough.extras import MissingExtra, require

    monkeypatch.setitem(sys.modules, module, None)  # import now raises ImportError
    with pytest.raises(MissingExtra, match=re.escape(f"acts-hough[{extra}]")):
        require(module, "this command")


def test_training_without_torch_says_which_extra(monkeypatch, capsys):
    from acts_hough.cli import main

    monkeypatch.setitem(sys.modules, "torch", None)
    assert main(["train", "train", "--windows", "w.npz", "--arch", "small"]) == 2
    err = capsys.readouterr().err
    assert "acts-hough[train]" in err and "download.pytorch.org/whl/cpu" in err


@pytest.mark.extra
def test_a_training_step_runs_through_the_training_commands_checks(tmp_path, capsys):
    # the step's own default (run_step) must not replace the command's main, whose
    # checks and one-line errors would then be skipped (a traceback instead)
    pytest.importorskip("torch", reason=NEEDS_TRAIN)
    from acts_hough.cli import main

    missing = tmp_path / "missing.npz"
    assert main(["train", "train", "--windows", str(missing), "--arch", "small"]) == 2
    assert f"no such file: {missing}" in capsys.readouterr().err


def _cli(*argv):
    """``python -m acts_hough.cli ARGV`` as a user runs it."""
    return subprocess.run([sys.executable, "-m", "acts_hough.cli", *argv], capture_output=True,
                          text=True, cwd=REPO, timeout=300)


@pytest.fixture
def cli(capsys, monkeypatch, tmp_path):
    """``acts-hough ARGV`` in this process (``acts_hough.cli.main``, what the command
    runs; the two tests above run the command itself): its exit code (argparse's too),
    stdout and stderr, in a fresh working folder. An exception fails the test."""
    from types import SimpleNamespace

    from acts_hough.cli import main

    monkeypatch.chdir(tmp_path)

    def run(*argv):
        try:
            code = main(list(argv))
        except SystemExit as exc:
            code = exc.code
        out, err = capsys.readouterr()
        return SimpleNamespace(returncode=code, stdout=out, stderr=err)

    return run


def test_help_lists_the_commands():
    res = _cli("--help")
    assert res.returncode == 0
    for command in ("demo", "chain", "process", "report"):
        assert command in res.stdout


def test_demo_rejects_zero_events_cleanly():
    res = _cli("demo", "-n", "0")
    assert res.returncode == 2
    assert "must be at least 1" in res.stderr and "Traceback" not in res.stderr


def test_every_command_is_one_parser_and_every_option_has_help():
    import argparse

    from acts_hough.cli import COMMANDS, build_parser

    for name, _, _ in COMMANDS:
        sub = next(a for a in build_parser([name])._actions if isinstance(a, argparse._SubParsersAction))
        parser = sub.choices[name]
        assert parser.get_default("func") is not None, name  # its module's main(args)
        actions = [a for a in parser._actions if not isinstance(a, argparse._SubParsersAction)]
        assert len(actions) >= 1, name
        assert all(a.help for a in actions), (name, [a.dest for a in actions if not a.help])
    # the seeder's shared options, defined once (acts_hough.cli_options), in every command that seeds
    for name, options in (("chain", {"--set", "--model", "--detector"}),
                          ("process", {"--set", "--model", "--detector", "--bfield"}),
                          ("show", {"--set", "--model", "--detector", "--bfield"})):
        sub = next(a for a in build_parser([name])._actions if isinstance(a, argparse._SubParsersAction))
        assert options <= set(sub.choices[name]._option_string_actions), name


def test_an_output_below_a_file_is_a_clear_error(tmp_path, cli):
    afile = tmp_path / "README.md"
    afile.write_text("x")
    for argv in (["process", str(REPO / "tests/data/colliderml_event_display/event_0.json"),
                  "-o", str(afile / "out")],
                 ["report", str(tmp_path), "-o", str(afile / "out")]):
        res = cli(*argv)
        assert res.returncode == 2, res.stderr
        assert "is a file" in res.stderr and "Traceback" not in res.stderr


def test_output_folder_problem(tmp_path):
    from acts_hough.atomic import output_folder_problem

    assert output_folder_problem(tmp_path) is None
    assert output_folder_problem(tmp_path / "no" / "such" / "folder") is None
    assert (tmp_path / "no" / "such" / "folder").is_dir() and not list((tmp_path / "no/such/folder").iterdir())
    assert "not a folder" in output_folder_problem(REPO / "README.md")
    assert "is a file" in output_folder_problem(REPO / "README.md" / "out")


@pytest.mark.parametrize("option, value", [("-n", "0"), ("--threads", "0"), ("--bfield", "0"),
                                           ("--bfield", "nan"), ("--pileup", "-5"), ("--seed", "-1")])
def test_demo_rejects_bad_numbers_cleanly(option, value, cli):
    res = cli("demo", option, value)
    assert res.returncode == 2
    assert option in res.stderr and "Traceback" not in res.stderr


def _unwritable(tmp_path):
    """A folder no one can write to, and a path no one can create."""
    import os

    if os.geteuid() == 0:  # root passes mode bits
        return Path("/proc/self"), Path("/proc/acts-hough-out")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    return locked, locked / "out"


def test_the_chain_refuses_an_output_it_cannot_write(tmp_path, cli):
    for out in _unwritable(tmp_path):
        res = cli("chain", "-n", "1", "-o", str(out))
        assert res.returncode == 2, res.stderr
        assert "--output: cannot" in res.stderr and "Traceback" not in res.stderr


def test_the_chain_refuses_a_truncated_model_before_generating(tmp_path, cli):
    from acts_hough.hough.classifier import default_model_path

    model = tmp_path / "cut.onnx"
    model.write_bytes(default_model_path("small").read_bytes()[:3000])
    res = cli("chain", "-n", "1", "-o", str(tmp_path / "out"), "--model", str(model))
    assert res.returncode == 2
    assert "cut.onnx: not a loadable ONNX model" in res.stderr and "Traceback" not in res.stderr
    assert not (tmp_path / "out" / "generated").exists()


def test_chain_command_has_the_scripts_options(cli):
    res = cli("chain", "--help")
    assert res.returncode == 0
    assert "usage: acts-hough chain" in res.stdout and "--ttbar" in res.stdout and "--loglevel" in res.stdout


def test_an_unknown_model_lists_the_shipped_ones(cli):
    res = cli("chain", "-n", "1", "--model", "doesnotexist")
    assert res.returncode == 2
    assert "nominal, medium, small, fast" in res.stderr and "Traceback" not in res.stderr


def test_short_times_print_in_their_unit():
    from acts_hough.acts.summary import format_duration

    assert format_duration(2.345) == "2.35 s"
    assert format_duration(0.0123) == "12.3 ms"
    assert format_duration(0.00042) == "420 us"
    assert format_duration(None) == "n/a"


def test_efficiency_errors_are_binomial_not_sqrt_content():
    import numpy as np

    from acts_hough.acts.outputs import binomial_errors

    err = binomial_errors(np.array([10.0, 5.0, 0.0, 0.0]), np.array([10.0, 10.0, 4.0, 0.0]))
    assert err == pytest.approx([0.0, np.sqrt(0.25 / 10), 0.0, 0.0])


def test_process_says_why_there_is_no_efficiency(tmp_path, cli):
    """An event display without its particles: seeds, and a reason for the missing metrics."""
    import json

    src = json.loads((REPO / "tests/data/colliderml_event_display/event_0.json").read_text())
    for h in src["all_tracker_hits"]:
        h["particle_id"] = 0
    src.pop("tracks", None)
    path = tmp_path / "event_0.json"
    path.write_text(json.dumps(src))
    res = cli("process", str(path), "-o", str(tmp_path / "out"), "-q", "-j", "1")
    assert res.returncode == 0, res.stderr
    assert "no reconstructable particle in the input" in res.stdout
