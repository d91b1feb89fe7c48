"""The package layering of issue 12: the libraries below the services, no service reaching
into another. Read from the source (every import statement, local ones included), so a
lazy import inside a function counts as much as one at the top."""
from __future__ import annotations

import ast
import subprocess
import sys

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
