"""The project's copy of the service contract against the shared one it was taken from.

The shared contract may move ahead of the project's copy (a new version lands there first),
so a difference is a warning, not a failure: it says the copy, and maybe the code, needs a
look. Where the shared folder is absent (a user's clone), there is nothing to compare."""
import warnings
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COPY = ROOT / "docs" / "CONTRACT.md"
SHARED = ROOT.parent / "shared" / "contract" / "CONTRACT.md"


def test_the_project_carries_its_contract():
    text = COPY.read_text()
    assert text.startswith("# Service contract, version 2")
    for key in ("nav/<r>/scan", "nav/<r>/policy", "nav/<r>/risk", "nav/<r>/cmd_vel", "nav/model"):
        assert key in text


def test_the_copy_matches_the_shared_contract():
    if not SHARED.is_file():
        return
    if SHARED.read_text() != COPY.read_text():
        warnings.warn(f"{COPY.relative_to(ROOT)} differs from {SHARED}: the shared contract moved on; "
                      f"read the difference and update the copy (and the code)", UserWarning, stacklevel=2)
