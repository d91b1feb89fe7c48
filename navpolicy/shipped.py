"""Where the shipped model lies, without torch: the launchers and the services' option
parsers name it, and a campaign's planning must not pay torch's import (2-3 CPU s) for a
path."""
from __future__ import annotations

from pathlib import Path

# The model `wary up` and the policy service load when given none (models/README.md).
DEFAULT_MODEL = Path(__file__).resolve().parents[1] / "models" / "default.pt"
