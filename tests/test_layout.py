"""The package's shape (issue 16): small modules and functions, no import cycle, and an
engine (``acts_hough.hough``) that knows no detector, no dataset and no acts."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "acts_hough"
MAX_MODULE_LINES = 400
MAX_FUNCTION_LINES = 80


def _modules():
    return sorted(p for p in PACKAGE.rglob("*.py") if "__pycache__" not in p.parts)


def _name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """The acts_hough modules ``path`` imports, at any depth (lazy imports included)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("acts_hough")}
        elif isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("acts_hough"):
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return out


def _top_level_imports(path: Path) -> set[str]:
    """The acts_hough modules ``path`` imports when it is imported (not inside functions)."""
    out = set()
    for node in ast.parse(path.read_text()).body:
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("acts_hough"):
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("acts_hough")}
    return out


def test_modules_are_small():
    long = {_name(p): n for p in _modules() if (n := len(p.read_text().splitlines())) > MAX_MODULE_LINES}
    assert not long, f"modules over {MAX_MODULE_LINES} lines: {long}"


def test_functions_are_small():
    long = {}
    for p in _modules():
        for node in ast.walk(ast.parse(p.read_text())):
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                n = node.end_lineno - node.lineno + 1
                if n > MAX_FUNCTION_LINES:
                    long[f"{_name(p)}.{node.name}"] = n
    assert not long, f"functions over {MAX_FUNCTION_LINES} lines: {long}"


def test_no_import_cycle():
    """Among the imports made at import time (a lazy import inside a function may go
    anywhere); a cycle would make the import order matter."""
    known = {_name(p): p for p in _modules()}
    graph = {m: {i for i in _top_level_imports(p) if i in known and i != m} for m, p in known.items()}
    # importing a submodule imports its packages first
    for m in list(graph):
        graph[m] |= {".".join(i.split(".")[:k]) for i in graph[m] for k in range(1, i.count(".") + 1)} & set(known)
        graph[m].discard(m)
    state, stack = {}, []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1 and not m.startswith(n + "."):  # a package importing its own module is fine
                cycle = stack[stack.index(n):] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


@pytest.mark.parametrize("forbidden", ["acts_hough.detectors", "acts_hough.io", "acts_hough.dataset",
                                       "acts_hough.acts", "acts_hough.training", "acts_hough.report"])
def test_engine_knows_no_detector_dataset_or_acts(forbidden):
    for p in sorted((PACKAGE / "hough").glob("*.py")):
        bad = {i for i in _imports(p) if i == forbidden or i.startswith(forbidden + ".")}
        assert not bad, f"{_name(p)} imports {sorted(bad)}"
        tree = ast.parse(p.read_text())
        assert not any(isinstance(n, ast.Import) and any(a.name == "acts" or a.name.startswith("acts.")
                                                         for a in n.names) for n in ast.walk(tree)), p


def test_readme_engine_table_names_every_engine_module():
    """The README's engine table and acts_hough/hough/ list the same modules."""
    import re

    readme = (PACKAGE.parent / "README.md").read_text()
    table = readme.split("## The engine", 1)[1].split("\n\n", 3)[2]
    named = set()
    for row in table.splitlines()[2:]:
        named |= set(re.findall(r"`([\w./]+\.py)`", row.split("|")[2]))
    engine = {p.name for p in (PACKAGE / "hough").glob("*.py") if p.name != "__init__.py"}
    assert engine <= named, f"engine modules missing from the README's table: {sorted(engine - named)}"
    for name in named:
        assert (PACKAGE / "hough" / name).resolve().is_file(), f"README's engine table names {name}, not in the code"


#: the package's layers, lowest first: a module imports its own part of the package
#: and the layers below it, never one above nor a sibling of its layer (lazy imports
#: included). The adapters (dataset, acts, training) know nothing of each other; show
#: and report draw with figure_style; report shows the seeder's insides with show.
LAYERS = (
    {"edm", "numba_cache", "atomic", "extras", "signals", "timing", "histograms"},
    {"figure_style"},  # the look and the writing of every figure
    {"hough"},
    {"detectors"},  # data: layouts, layer tables, digitization; no acts
    {""},  # acts_hough/__init__.py: the API (HoughConfig, HoughSeeder, SpacePoints, ...)
    {"io"},
    {"argtypes", "seeder_config"},
    {"cli_options"},
    {"dataset", "acts", "training"},  # the adapters
    {"show"},
    {"report"},
    {"cli", "demo"},
)


def _part(module: str) -> str:
    """The top-level part of the package a module belongs to ("" for the package itself)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _imported_modules(path: Path, known) -> set[str]:
    """The package's modules ``path`` imports at any depth (``from acts_hough import x``:
    the module x where x is one)."""
    return {i for i in _imports(path) if i in known} | {
        i.rsplit(".", 1)[0] for i in _imports(path) if i not in known and i.rsplit(".", 1)[0] in known}


def test_dependencies_point_one_way():
    layer_of = {part: k for k, parts in enumerate(LAYERS) for part in parts}
    known = {_name(p): p for p in _modules()}
    assert {_part(m) for m in known} <= set(layer_of), \
        f"parts of the package in no layer: {sorted({_part(m) for m in known} - set(layer_of))}"
    wrong = []
    for m, p in known.items():
        for i in _imported_modules(p, known):
            a, b = _part(m), _part(i)
            if a != b and layer_of[b] >= layer_of[a]:
                wrong.append(f"{m} -> {i}")
    assert not wrong, "imports against the layers (edm -> hough -> detectors -> io -> adapters -> " \
                      "show -> report -> cli): " + ", ".join(sorted(wrong))


def test_the_detectors_data_know_no_acts():
    for p in sorted((PACKAGE / "detectors").rglob("*.py")):
        tree = ast.parse(p.read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
        assert not {n for n in names if n == "acts" or n.startswith("acts.")}, f"{_name(p)} imports acts"
