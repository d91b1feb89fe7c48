"""The README is an index: short, its two commands, and links that resolve.

Every relative link in README.md and docs/ must name a file of the repository (and, for a
markdown file, a heading of it where the link gives one); the README keeps CI's test command
verbatim; each row of the README's results table says numbers that the page it points to
says too, so a figure moved to docs/ cannot drift from the one the index shows."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").rglob("*.md"))
TEST_COMMAND = ("python3.11 -m venv .venv && .venv/bin/pip install -e '.[test]' && "
                "scripts/prepare-docker.sh && .venv/bin/python -m pytest")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
NUMBER = re.compile(r"\d[\d,]*(?:\.\d+)?")


def prose(text: str) -> str:
    """The text without fenced code blocks and inline code, where brackets are not links."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.M | re.S)
    return re.sub(r"`[^`\n]*`", "", text)


def slug(heading: str) -> str:
    """GitHub's anchor for a heading: lower case, punctuation dropped, spaces to '-'."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def anchors(path: Path) -> set[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(), flags=re.M | re.S)
    return {slug(m.group(1)) for m in re.finditer(r"^#{1,6}\s+(.+?)\s*#*$", text, flags=re.M)}


def links(path: Path) -> list[str]:
    return [m.group(1) for m in LINK.finditer(prose(path.read_text()))]


def test_the_readme_is_an_index_of_at_most_250_lines():
    assert len(README.read_text().splitlines()) <= 250


def test_the_readme_keeps_ci_test_command_verbatim():
    lines = README.read_text().splitlines()
    assert TEST_COMMAND in lines
    # .ci/run runs the same command, quietly.
    ci = (ROOT / ".ci" / "run").read_text().splitlines()
    assert TEST_COMMAND in [line.replace("pip install -q ", "pip install ") for line in ci]


@pytest.mark.parametrize("path", [README, *DOCS], ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(path):
    broken = []
    for target in links(path):
        if re.match(r"[a-z][a-z0-9+.-]*:", target):        # https:, mailto:
            continue
        file, _, anchor = target.partition("#")
        dest = (path.parent / file).resolve() if file else path
        if not dest.exists():
            broken.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: no such heading")
    assert not broken, f"{path.relative_to(ROOT)}: {broken}"


def results_rows() -> list[list[str]]:
    text = README.read_text()
    section = text[text.index("\n## Results\n"):]
    rows = [[c.strip() for c in line.strip().strip("|").split("|")]
            for line in section.splitlines() if line.startswith("| ")]
    return rows[1:]                                          # the header


def test_the_results_table_has_its_rows():
    rows = results_rows()
    assert len(rows) >= 10 and all(len(r) == 4 for r in rows)


@pytest.mark.parametrize("row", results_rows(), ids=lambda r: r[0][:40])
def test_each_result_is_said_on_the_page_it_points_to(row):
    what, result, measured, details = row
    pages = [(README.parent / t).resolve() for t in LINK.findall(details)]
    assert pages, f"no page for {what!r}"
    text = "".join(p.read_text() for p in pages)
    numbers = set(NUMBER.findall(what + " " + result + " " + measured))
    missing = sorted(n for n in numbers if n not in text)
    assert not missing, f"{what!r}: {missing} not in {details}"
