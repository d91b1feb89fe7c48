"""The arbiter's options: `python -m services.arbiter --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from common.contract import ARBITER_DEADLINE_S, MODES
from common.options import option


@dataclass(frozen=True)
class ArbiterConfig:
    deadline: float = option(ARBITER_DEADLINE_S, "wall seconds after a scan to wait for its policy and risk "
                                                 "before a stale stop", metavar="S")
    mode: str = option("full", "what sets alpha: the full matrix, its uncertainty row, its risk column, or 1.0",
                       metavar="|".join(MODES))
    matrix: str | None = option(None, "decision matrix and thresholds, JSON or YAML (none: the seed's)",
                                metavar="FILE")
    shield: str = option("on", "pass every command through the shield, which slows, turns or stops it so the "
                               "robot can always stop before contact (off is the seed's arbiter exactly)",
                         metavar="on|off")
    fleet: bool = option(False, "serve every robot: nav/*/scan, policy, risk and episode in, each robot's "
                                "nav/<robot>/cmd_vel out, each paired apart; status and liveliness stay under --robot")

    # Checked here rather than with argparse's choices, whose error is the whole usage block:
    # a bad option is one line, as for every other option.
    def __post_init__(self):
        if self.shield not in ("on", "off"):
            raise ValueError(f"--shield must be on or off, got {self.shield!r}")
        if self.mode not in MODES:
            raise ValueError(f"unknown --mode {self.mode!r} (known: {', '.join(MODES)})")
        if not (math.isfinite(self.deadline) and self.deadline > 0):
            raise ValueError(f"--deadline must be a positive number of seconds, got {self.deadline}")
