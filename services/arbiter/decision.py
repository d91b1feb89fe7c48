"""The arbiter's decision: policy mean x speed factor alpha from a 3x3 matrix. Pure, no Zenoh.

Rows are the uncertainty level of the policy's MC-dropout spread u, columns the level of the
LiDAR risk R. The seed's matrix and thresholds are the defaults; a file can replace them
(`load_matrix`). Modes change only alpha:

- full: matrix[u-level][risk-level]
- uncertainty: matrix[u-level][low] (risk_level still reported)
- safety: matrix[low][risk-level] (unc_level "none")
- passthrough: 1.0 (unc_level "none")

Every mode needs both inputs; whatever cannot be decided is a stop (v = w = alpha = 0):
`stale` when an input did not come in time, `invalid` when one came but cannot be used.

The matrix's command then passes through the shield (shield.py, `apply_shield`), which
may only slow it down or turn it into a rotation or a stop; alpha stays the matrix's.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

from common.contract import LEVELS, NO_LEVEL, RISK_HIGH, RISK_MEDIUM, U_HIGH, U_MEDIUM, USES_UNCERTAINTY
from common.files import read_json_or_yaml
from common.messages import scan_ranges
from common.robot import MAX_V, MAX_W
from services.arbiter.shield import ShieldConfig, shield_command

# How far an input's stamp may be from its scan's and still answer that scan: far above
# float rounding (a sender computing 7 * 0.2 gets 1.4000000000000001, another 1.4), far below
# any control period, so an input from another scan with the same seq is still caught.
STAMP_TOLERANCE_S = 1e-3

SEED_FACTORS = ((1.0, 0.8, 0.5),
                (0.6, 0.4, 0.2),
                (0.3, 0.2, 0.0))


class MatrixError(ValueError):
    """A decision-matrix file that cannot be used; the message says what is wrong."""


@dataclass(frozen=True)
class DecisionMatrix:
    unc_medium: float = U_MEDIUM
    unc_high: float = U_HIGH
    risk_medium: float = RISK_MEDIUM
    risk_high: float = RISK_HIGH
    factors: tuple[tuple[float, ...], ...] = SEED_FACTORS

    def unc_level(self, u: float) -> str:
        return _level(u, self.unc_medium, self.unc_high)

    def risk_level(self, risk: float) -> str:
        return _level(risk, self.risk_medium, self.risk_high)

    def factor(self, unc_level: str, risk_level: str) -> float:
        return self.factors[LEVELS.index(unc_level)][LEVELS.index(risk_level)]


def _level(x: float, medium: float, high: float) -> str:
    if x >= high:
        return "high"
    if x >= medium:
        return "medium"
    return "low"


@dataclass(frozen=True)
class Command:
    v: float
    w: float
    alpha: float
    unc_level: str
    risk_level: str
    reason: str
    v_policy: float
    w_policy: float
    shield: str = "none"       # what the shield did; "none" also when it is off
    ttc: float = math.inf      # s to first contact along the matrix's command


def apply_shield(cmd: Command, scan: dict, latency: float | None = None, enforce: bool = True,
                 config: ShieldConfig = ShieldConfig()) -> Command:
    """The matrix's command `cmd` made safe against its (decoded) scan. With `enforce`
    off (the seed's arbiter) the command stays as it is and only its ttc is filled in."""
    out = shield_command(cmd.v, cmd.w, scan_ranges(scan), scan["angle_min"],
                         scan["angle_increment"], latency, config)
    if not enforce:
        return replace(cmd, ttc=out.ttc)
    return replace(cmd, v=out.v, w=out.w, shield=out.shield, ttc=out.ttc)


def command_for(mode: str, matrix: DecisionMatrix, stamp: float,
                policy: dict | None, risk: dict | None) -> Command:
    """The command for one scan (its `stamp`) from its decoded policy and risk, either None if missing."""
    v_policy = policy["v"] if policy is not None else 0.0
    w_policy = policy["w"] if policy is not None else 0.0
    uses_u = mode in USES_UNCERTAINTY
    u = policy["u"] if policy is not None else None
    # An unknown risk is reported as the worst; an unknown or unused u as "none".
    risk_level = matrix.risk_level(risk["risk"]) if risk is not None else "high"
    unc_level = matrix.unc_level(u) if uses_u and u is not None else NO_LEVEL

    def stop(reason: str) -> Command:
        return Command(0.0, 0.0, 0.0, unc_level, risk_level, reason, v_policy, w_policy)

    if policy is None or risk is None:
        return stop("stale")
    # Same seq but another stamp: the inputs answer some other scan (e.g. a restarted sim).
    if abs(policy["stamp"] - stamp) > STAMP_TOLERANCE_S or abs(risk["stamp"] - stamp) > STAMP_TOLERANCE_S:
        return stop("invalid")
    if uses_u and u is None:
        return stop("invalid")

    if mode == "full":
        alpha = matrix.factor(unc_level, risk_level)
    elif mode == "uncertainty":
        alpha = matrix.factor(unc_level, "low")
    elif mode == "safety":
        alpha = matrix.factor("low", risk_level)
    else:
        alpha = 1.0
    return Command(_clamp(alpha * v_policy, MAX_V), _clamp(alpha * w_policy, MAX_W), alpha,
                   unc_level, risk_level, "ok", v_policy, w_policy)


def _clamp(x: float, limit: float) -> float:
    return max(-limit, min(limit, x))


# -- matrix files ----------------------------------------------------------------------

MATRIX_FILE_HELP = f"""\
JSON or YAML map, every key optional (missing ones keep the seed's value):
  uncertainty: {{medium: {U_MEDIUM:.2f}, high: {U_HIGH:.2f}}}   # u thresholds, 0 < medium < high
  risk: {{medium: {RISK_MEDIUM:.2f}, high: {RISK_HIGH:.2f}}}          # risk thresholds, 0 < medium < high <= 1
  factors: [[1.0, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, 0.0]]
                                            # rows u low/medium/high, columns risk low/medium/high;
                                            # each in [0, 1], never rising with u or risk"""


def load_matrix(path: str | Path) -> DecisionMatrix:
    """The matrix in a JSON (.json) or YAML file; MatrixError says what is wrong with it."""
    try:
        data = read_json_or_yaml(path, str(path))
    except ValueError as exc:
        raise MatrixError(str(exc)) from None
    try:
        return matrix_from_map(data)
    except MatrixError as exc:
        raise MatrixError(f"{path}: {exc}") from None


def matrix_from_map(data) -> DecisionMatrix:
    if not isinstance(data, dict):
        raise MatrixError(f"expected a map with uncertainty, risk and factors, got {type(data).__name__}")
    unknown = set(data) - {"uncertainty", "risk", "factors"}
    if unknown:
        raise MatrixError(f"unknown key(s) {', '.join(sorted(map(str, unknown)))} "
                          f"(known: uncertainty, risk, factors)")
    seed = DecisionMatrix()
    unc_medium, unc_high = _thresholds(data.get("uncertainty"), "uncertainty",
                                       (seed.unc_medium, seed.unc_high), upper=math.inf)
    # Risk never exceeds 1, so a threshold above it would silently switch a level off.
    risk_medium, risk_high = _thresholds(data.get("risk"), "risk",
                                         (seed.risk_medium, seed.risk_high), upper=1.0)
    factors = _factors(data.get("factors", seed.factors))
    return DecisionMatrix(unc_medium, unc_high, risk_medium, risk_high, factors)


def _number(x, where: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        raise MatrixError(f"{where} must be a finite number, got {x!r}")
    return float(x)


def _thresholds(spec, name: str, default: tuple[float, float], upper: float) -> tuple[float, float]:
    if spec is None:
        return default
    if not isinstance(spec, dict) or set(spec) - {"medium", "high"}:
        raise MatrixError(f"{name} must be a map with medium and high, got {spec!r}")
    medium = _number(spec.get("medium", default[0]), f"{name}.medium")
    high = _number(spec.get("high", default[1]), f"{name}.high")
    if not 0.0 < medium < high <= upper:
        bound = "" if math.isinf(upper) else f" <= {upper:g}"
        raise MatrixError(f"{name} thresholds out of order: need 0 < medium < high{bound}, "
                          f"got medium {medium:g}, high {high:g}")
    return medium, high


def _factors(spec) -> tuple[tuple[float, ...], ...]:
    if (not isinstance(spec, (list, tuple)) or len(spec) != 3
            or any(not isinstance(row, (list, tuple)) or len(row) != 3 for row in spec)):
        raise MatrixError(f"factors must be 3 rows of 3 numbers, got {spec!r}")
    rows = tuple(tuple(_number(x, f"factors[{i}][{j}]") for j, x in enumerate(row))
                 for i, row in enumerate(spec))
    for i in range(3):
        for j in range(3):
            if not 0.0 <= rows[i][j] <= 1.0:
                raise MatrixError(f"factors[{i}][{j}] = {rows[i][j]:g} is outside [0, 1]")
            # A matrix that speeds up as things get worse is a typo, not a policy.
            if j and rows[i][j] > rows[i][j - 1]:
                raise MatrixError(f"factors[{i}][{j}] = {rows[i][j]:g} is above factors[{i}][{j - 1}]: "
                                  f"alpha must not rise with risk")
            if i and rows[i][j] > rows[i - 1][j]:
                raise MatrixError(f"factors[{i}][{j}] = {rows[i][j]:g} is above factors[{i - 1}][{j}]: "
                                  f"alpha must not rise with uncertainty")
    return rows
