"""The constants of the service contract (shared/contract/CONTRACT.md, version 2), one home
each. Robot limits and hull geometry are in common/robot.py, keys in common/keys.py."""
from __future__ import annotations

# Uncertainty and risk levels (risk.level, cmd_vel.unc_level and risk_level); cmd_vel's
# unc_level is NO_LEVEL where a mode does not use uncertainty.
LEVELS = ("low", "medium", "high")
NO_LEVEL = "none"

# The seed's thresholds, the arbiter's defaults: u >= U_MEDIUM is medium, u >= U_HIGH high.
U_MEDIUM, U_HIGH = 0.10, 0.15
# Risk levels: medium from 0.50, high from 0.85.
RISK_MEDIUM, RISK_HIGH = 0.50, 0.85
# The seed's risk bands: closer than `below` metres -> that risk, nearest band first.
SEED_BANDS = ((0.05, 1.0), (0.10, 0.5), (0.20, 0.1))

# The arbiter's --mode: what sets alpha. The first two read u, and stop on u = nil.
MODES = ("full", "uncertainty", "safety", "passthrough")
USES_UNCERTAINTY = ("full", "uncertainty")
REASONS = ("ok", "stale", "invalid")   # cmd_vel.reason

# The worlds the sim ships (--world NAME); the seed's training world is the default.
WORLDS = ("empty", "house", "turtlebot3_world")
DEFAULT_WORLD = "turtlebot3_world"

DEFAULT_ROBOT = "tb3"   # --robot, NAV_ROBOT

# The arbiter's --deadline: half the seed's 0.2 s control period. The policy answers in a few
# ms, so 0.1 s is ample margin for a slow pass, and a stale stop still lands well inside the
# period it is for.
ARBITER_DEADLINE_S = 0.1
# In lockstep, simulated time waits for the stack, so the arbiter's wall-clock deadline only
# needs to fire before the sim's own (1 s): a generous one keeps a loaded machine from
# turning a slow answer into a stale stop, which would make a rerun differ from its run.
LOCKSTEP_ARBITER_DEADLINE_S = 0.5
