"""LiDAR collision risk from one scan: pure numpy, no Zenoh.

A risk profile is data: distance bands (closer than `below` metres -> `risk`) and what the
distance is measured from. Each beam gets the risk of the tightest band its distance falls
in; the scan's risk R is the maximum over beams.

- `paper`: the seed's bands (1.0 below 0.05 m, 0.5 below 0.10 m, 0.1 below 0.20 m) on the
  range as measured from the sensor.
- `footprint` (default): the same bands on each beam's clearance beyond the robot's hull.
  On a real Burger the hull reaches 0.07-0.10 m from the LiDAR and the LDS-01 reports
  nothing under 0.12 m, so the paper's two upper bands can never fire from a measured range.
  Measured from the hull they can: a wall 0.15 m ahead is 0.08 m clear -> 0.5, and a box
  corner 0.12 m away on the 45 degree beam is 0.021 m clear -> 1.0.

Beams follow REP 117 and are read against the scan itself: -inf (a return closer than the
scan's range_min) counts as distance 0, i.e. contact; +inf (no return within range_max) is
clear; NaN (no valid reading) is ignored unless more than 10% of the beams are NaN, which is
a sensor fault: risk 1.0, level high. Finite values outside [range_min, range_max] are taken
as measured: a driver that reports them has seen something there, and only a close one can
raise the risk.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from common.contract import RISK_HIGH, RISK_MEDIUM, SEED_BANDS
from common.robot import hull_distance

# More than this percentage of NaN beams and the scan cannot be trusted to show an obstacle.
NAN_FAULT_PERCENT = 10


@dataclass(frozen=True)
class RiskProfile:
    name: str
    bands: tuple[tuple[float, float], ...]   # (below metres, risk), nearest band first
    from_hull: bool                          # distances are clearance beyond the hull
    summary: str

    def __post_init__(self):
        edges = [below for below, _ in self.bands]
        if not self.bands or edges != sorted(set(edges)) or edges[0] <= 0:
            raise ValueError(f"profile {self.name}: band edges must be positive and strictly increasing")
        risks = [risk for _, risk in self.bands]
        if any(not 0.0 <= r <= 1.0 for r in risks) or risks != sorted(risks, reverse=True):
            raise ValueError(f"profile {self.name}: band risks must lie in [0, 1], highest nearest")


PROFILES = {p.name: p for p in (
    RiskProfile("footprint", SEED_BANDS, from_hull=True,
                summary="the seed's bands on each beam's clearance beyond the robot's hull"),
    RiskProfile("paper", SEED_BANDS, from_hull=False,
                summary="the seed's bands on the range measured from the sensor"),
)}
DEFAULT_PROFILE = "footprint"


@dataclass(frozen=True)
class Risk:
    risk: float
    level: str
    min_range: float     # closest beam's range as measured; 0.0 for -inf, +inf when nothing returned
    bearing: float       # that beam's angle, rad (angle_min when no beam is usable)
    sensor_fault: bool   # more than 10% NaN beams
    nan_beams: int


def level_of(risk: float) -> str:
    if risk >= RISK_HIGH:
        return "high"
    if risk >= RISK_MEDIUM:
        return "medium"
    return "low"


def beam_angles(angle_min: float, angle_increment: float, n: int) -> np.ndarray:
    return angle_min + np.arange(n) * angle_increment


def is_sensor_fault(nan_beams: int, beams: int) -> bool:
    # In integers, so that exactly 10% is still a usable scan and one beam more is not.
    return nan_beams * 100 > NAN_FAULT_PERCENT * beams


def risk_from_scan(ranges: np.ndarray, angle_min: float, angle_increment: float,
                   profile: RiskProfile) -> Risk:
    ranges = np.asarray(ranges, dtype=np.float64)
    n = ranges.size
    angles = beam_angles(angle_min, angle_increment, n)
    nan = np.isnan(ranges)
    nan_beams = int(nan.sum())
    distance = np.where(np.isneginf(ranges), 0.0, ranges)

    usable = ~nan
    if usable.any():
        closest = int(np.flatnonzero(usable)[np.argmin(distance[usable])])
        min_range, bearing = float(distance[closest]), float(angles[closest])
    else:
        # Nothing measured at all: report contact, so a reader of min_range alone stops too.
        min_range, bearing = 0.0, float(angle_min)

    if is_sensor_fault(nan_beams, n):
        return Risk(1.0, "high", min_range, bearing, True, nan_beams)

    if profile.from_hull:
        distance = distance - hull_distance(angles)
    d = distance[usable]
    beam_risk = np.select([d < below for below, _ in profile.bands],
                          [risk for _, risk in profile.bands], default=0.0)
    risk = float(beam_risk.max()) if beam_risk.size else 0.0
    return Risk(risk, level_of(risk), min_range, bearing, False, nan_beams)
