"""The arbiter's options: `python -m services.arbiter --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

import math
from dataclasses import dataclass

from common.contract import ARBITER_DEADLINE_S, MODES
from common.options import option
from services.arbiter.recovery import RecoveryConfig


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
    recovery: str = option("on", "notice a robot the shield holds still while the policy asks to move, and back it "
                                 "up and turn it toward open space, every command through the shield (needs --shield "
                                 "on; off is the arbiter without it exactly)", metavar="on|off")
    stuck_after: float = option(RecoveryConfig.stuck_after_s, "simulated seconds asked to move without progress "
                                                              "before a robot is stuck", metavar="S")
    fleet: bool = option(False, "serve every robot: nav/*/scan, policy, risk and episode in, each robot's "
                                "nav/<robot>/cmd_vel out, each paired apart; status and liveliness stay under --robot")

    # Checked here rather than with argparse's choices, whose error is the whole usage block:
    # a bad option is one line, as for every other option.
    def __post_init__(self):
        if self.shield not in ("on", "off"):
            raise ValueError(f"--shield must be on or off, got {self.shield!r}")
        if self.recovery not in ("on", "off"):
            raise ValueError(f"--recovery must be on or off, got {self.recovery!r}")
        if not (math.isfinite(self.stuck_after) and self.stuck_after > 0):
            raise ValueError(f"--stuck-after must be a positive number of seconds, got {self.stuck_after}")
        if self.mode not in MODES:
            raise ValueError(f"unknown --mode {self.mode!r} (known: {', '.join(MODES)})")
        if not (math.isfinite(self.deadline) and self.deadline > 0):
            raise ValueError(f"--deadline must be a positive number of seconds, got {self.deadline}")

    @property
    def recovers(self) -> bool:
        """Whether the recovery runs: its commands are only as safe as the shield makes them,
        and --shield off is the seed's arbiter, which had none."""
        return self.recovery == "on" and self.shield == "on"

    def recovery_config(self) -> RecoveryConfig:
        return RecoveryConfig(stuck_after_s=self.stuck_after)
