"""The package layering of issue 12: the libraries below the services, no service reaching
into another. Read from the source (every import statement, local ones included), so a
lazy import inside a function counts as much as one at the top. And the house's rules of
issue 28: no import circles, the layers held, ruff clean, no function over 60 lines."""
from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

from conftest import ROOT


def imports(package: str) -> dict[str, set[str]]:
    """Each module file of `package` (repo-relative path) -> the absolute modules it imports."""
    found = {}
    for path in sorted((ROOT / package).rglob("*.py")):
        names = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names |= {a.name for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names |= {node.module} | {f"{node.module}.{a.name}" for a in node.names}
        found[str(path.relative_to(ROOT))] = names
    return found


def offending(package: str, forbidden: tuple[str, ...]) -> list[str]:
    return sorted(f"{path}: {name}" for path, names in imports(package).items() for name in names
                  if name.split(".")[0] in forbidden)


def test_common_imports_no_service_library_or_torch():
    assert offending("common", ("services", "navpolicy", "navsim", "wary", "torch")) == []


def test_libraries_import_no_service_and_no_command():
    assert offending("navpolicy", ("services", "wary")) == []
    assert offending("navsim", ("services", "wary", "navpolicy", "torch")) == []


def test_no_service_imports_another():
    crossing = []
    for path, names in imports("services").items():
        parts = path.split("/")
        if len(parts) < 3:          # services/__init__.py
            continue
        own = parts[1]
        crossing += [f"{path}: {name}" for name in names
                     if name.startswith("services.") and name.split(".")[1] != own]
    assert crossing == []


def test_reading_recordings_into_arrays_does_not_load_torch():
    # wary collect extracts a dataset after every run; torch's import is ~1.4 s of it.
    code = "import sys, navpolicy.dataset, navpolicy.preprocess; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


PACKAGES = ("common", "navpolicy", "navsim", "services", "wary", "worlds")


def module_graph() -> dict[str, set[str]]:
    """Each project module -> the project modules it imports (relative and lazy imports too)."""
    files = {}
    for package in PACKAGES:
        for path in (ROOT / package).rglob("*.py"):
            name = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            files[name.removesuffix(".__init__")] = path

    def known(name: str) -> str | None:    # `from pkg.mod import f` imports pkg.mod
        while name and name not in files:
            name = name.rpartition(".")[0]
        return name or None

    graph = {}
    for name, path in files.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets = set()
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets |= {known(a.name) for a in node.names}
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                    base = f"{anchor}.{base}" if base else anchor
                targets |= {known(f"{base}.{a.name}") for a in node.names}
        graph[name] = targets - {None, name}
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected set of more than one module (Tarjan), each sorted."""
    index, low, stack, on_stack, circles = {}, {}, [], set(), []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            members = []
            while (w := stack.pop()) != v:
                on_stack.discard(w)
                members.append(w)
            on_stack.discard(v)
            if members:
                circles.append(sorted(members + [v]))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return circles


def test_the_circle_finder_finds_a_circle_and_a_chain_is_none():
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_no_import_circles_anywhere_in_the_project():
    graph = module_graph()
    assert "wary.study.phases" in graph and "wary.study.seed" in graph["wary.study.phases"]   # the graph is read
    assert import_circles(graph) == []


# The layers, lowest first: a module may import its own layer and those below it.
LAYERS = {"common": 0, "navpolicy": 1, "navsim": 1, "worlds": 1, "services": 2, "wary": 3}


def test_no_import_goes_up_the_layers():
    upward = sorted(f"{m} -> {t}" for m, targets in module_graph().items() for t in targets
                    if LAYERS[t.split(".")[0]] > LAYERS[m.split(".")[0]])
    assert upward == []


def test_ruff_finds_nothing():
    # The linter is configured in pyproject.toml ([tool.ruff]); `ruff check --fix` mends most.
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", "."], cwd=ROOT,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stdout[-4000:] + out.stderr[-2000:]


MAX_FUNCTION_LINES = 60
# Split by the parallel change; remove when merged.
LONG_FOR_NOW: set[str] = set()


def project_sources() -> list[Path]:
    """Every .py file of the project outside tests/ (no virtual environment, build or hidden folder)."""
    found = []
    for folder, dirs, files in os.walk(ROOT):
        dirs[:] = [d for d in dirs if not d.startswith(".") and d not in ("tests", "build", "__pycache__")
                   and not d.endswith(".egg-info")]
        found += [Path(folder) / name for name in files if name.endswith(".py")]
    return sorted(found)


def function_lengths() -> dict[str, int]:
    """`path:function` -> its lines, from the def line to the last one, for every function and method."""
    lengths = {}
    for path in project_sources():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = f"{path.relative_to(ROOT)}:{node.name}"
                lengths[name] = max(lengths.get(name, 0), node.end_lineno - node.lineno + 1)
    return lengths


def test_no_function_is_over_60_lines():
    lengths = function_lengths()
    assert "wary/cli.py:main" in lengths and not any(name.startswith("tests/") for name in lengths)   # the walk reads
    over = sorted(f"{name} ({n} lines)" for name, n in lengths.items()
                  if n > MAX_FUNCTION_LINES and name not in LONG_FOR_NOW)
    assert over == []
    split = sorted(name for name in LONG_FOR_NOW if lengths.get(name, 0) <= MAX_FUNCTION_LINES)
    assert split == [], "split now: take them out of LONG_FOR_NOW"
