"""The shield: the last word on every command, from the current scan and the robot's real
footprint. Pure numpy, no Zenoh.

The seed's matrix trusts the policy's direction and only scales its speed by u and a risk
read from distances to the sensor; a policy that is wrong and sure of itself drives into
what it is aimed at. The shield instead asks where the command takes the robot, the way
Nav2's collision_monitor "approach" model does:

1. The scan becomes obstacle points in the axle frame (the frame the robot turns about).
   `-inf` beams (a return closer than range_min) are points on the hull itself: contact.
   `+inf` is clear; `NaN` is ignored, unless more than 10% of the beams are NaN: then the
   shield cannot see and the robot stops (`blind`).
2. The footprint (hull box and wheels, below) is swept along the command's arc. The robot
   holds a command for one control period (`latency_s`) and can only then brake, at the
   wheels' acceleration limit. Moving at k times the command, it covers the arc's phase
   k * latency + k^2 * tau / 2 before it stands still, tau being the time it needs to stop
   from the full command. The command is scaled by the largest k for which that stretch of
   the arc keeps `margin_m` of clearance (`slow`).
3. A robot already closer than the margin (or touching) may make any move that does not
   bring it closer still: moving away, or along a wall. It may never push on. (Nav2's
   collision_monitor once stopped checking points already inside the footprint, so a robot
   in contact kept pushing: navigation2 issue 4355.)
4. Where forward or backward motion is blocked, a rotation in place that is itself safe is
   kept (`rotate`), so a good policy turns away instead of deadlocking; else `stop`.

`ttc` is the time to first contact along the unshielded command at its commanded speed,
+inf when none within `ttc_horizon_s`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.robot import LIDAR_OFFSET_X, MAX_ACCEL, RANGE_MIN, WHEEL_SEPARATION


@dataclass(frozen=True)
class Footprint:
    """Rectangles (x_min, x_max, y_min, y_max) in metres in the axle frame (x forward), whose
    union is the part of the robot that can touch an obstacle."""
    rects: tuple[tuple[float, float, float, float], ...]

    @property
    def radius(self) -> float:
        """Farthest footprint point from the axle: what a rotation in place sweeps."""
        return max(math.hypot(max(abs(x0), abs(x1)), max(abs(y0), abs(y1)))
                   for x0, x1, y0, y1 in self.rects)


# TurtleBot3 Burger, turtlebot3_burger.urdf as in worlds/robots/turtlebot3_burger.xml: the
# 0.140 m collision box centred 0.032 m behind the axle, and the wheels (radius 0.033 m,
# width 0.018 m, centres at y +-0.080), which stand 0.019 m out of the box on each side.
BURGER = Footprint(rects=((-0.102, 0.038, -0.070, 0.070),
                          (-0.033, 0.033, -0.089, 0.089)))

# When more than this share of beams is NaN the scan cannot show an obstacle (the contract's
# sensor-fault rule for safety, applied here too).
BLIND_PERCENT = 10

WORDS = ("none", "slow", "rotate", "stop", "blind")


@dataclass(frozen=True)
class ShieldConfig:
    """Every parameter of the shield, with its default and why."""
    footprint: Footprint = BURGER
    latency_s: float = 0.2           # a command holds for one control period (the seed's 5 Hz)
    margin_m: float = 0.03           # 3 sigma of the LiDAR's range noise (0.01 m)
    # A turn on the spot, once translation is blocked, may come this close: it cannot gain
    # speed towards a point, and the full margin would leave a robot stopped at a margin's
    # distance unable to turn away (a turn brings a point ahead a few mm closer).
    turn_margin_m: float = 0.02
    accel: float = MAX_ACCEL         # m/s^2, wheel acceleration limit (the seed's Gazebo model)
    angular_accel: float = 2 * MAX_ACCEL / WHEEL_SEPARATION   # 12.5 rad/s^2 on the spot
    step_m: float = 0.01             # no footprint point moves farther between two samples
    ttc_horizon_s: float = 2.0       # ttc beyond this is reported as +inf
    ttc_step_m: float = 0.02         # ttc needs less resolution than the safety check
    creep_v: float = 0.02            # m/s: a translation scaled below this is blocked
    creep_w: float = 0.10            # rad/s: a rotation scaled below this is blocked
    # How much closer than now a sample may read before it counts as approaching: float
    # rounding of the sweep, far below the LiDAR's noise.
    tolerance_m: float = 1e-4


@dataclass(frozen=True)
class Shielded:
    v: float
    w: float
    shield: str      # one of WORDS
    ttc: float       # s, along the unshielded command; +inf when no contact ahead


def obstacle_points(ranges: np.ndarray, angle_min: float, angle_increment: float,
                    footprint: Footprint = BURGER) -> tuple[np.ndarray, int]:
    """(N x 2 points in the axle frame, NaN beam count) of a scan in the sensor frame."""
    ranges = np.asarray(ranges, dtype=np.float64)
    angles = angle_min + angle_increment * np.arange(ranges.size)
    near = np.isneginf(ranges)
    use = np.isfinite(ranges) | near
    dist = ranges.copy()
    if near.any():
        # A return closer than range_min is somewhere between the hull and range_min: take
        # it at the hull's edge, i.e. as contact, the worst it can be.
        dist[near] = _edge_distance(angles[near], footprint)
    dist, a = dist[use], angles[use]
    points = np.stack([dist * np.cos(a) + LIDAR_OFFSET_X, dist * np.sin(a)], axis=1)
    return points, int(np.isnan(ranges).sum())


def _edge_distance(angles: np.ndarray, footprint: Footprint) -> np.ndarray:
    """Distance from the sensor along each angle to the footprint's outer edge (never less
    than zero, never more than range_min: a -inf return is inside range_min)."""
    c, s = np.cos(angles), np.sin(angles)
    # Ray from the sensor (at LIDAR_OFFSET_X in the axle frame) out of each rectangle: the
    # union's exit distance is the largest rectangle exit along the ray.
    best = np.zeros_like(angles)
    ox = LIDAR_OFFSET_X
    for x0, x1, y0, y1 in footprint.rects:
        if not (x0 <= ox <= x1 and y0 <= 0.0 <= y1):
            continue        # a rectangle off the sensor: the ray may miss it altogether
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(c > 0, (x1 - ox) / c, np.where(c < 0, (x0 - ox) / c, np.inf))
            ty = np.where(s > 0, y1 / s, np.where(s < 0, y0 / s, np.inf))
        best = np.maximum(best, np.minimum(tx, ty))
    return np.minimum(best, RANGE_MIN)


def clearance(points: np.ndarray, footprint: Footprint = BURGER) -> np.ndarray:
    """Signed distance of each point (..., 2), in the robot's frame, to the footprint:
    positive outside, negative inside."""
    px, py = points[..., 0], points[..., 1]
    out = None
    for x0, x1, y0, y1 in footprint.rects:
        dx = np.maximum(x0 - px, px - x1)
        dy = np.maximum(y0 - py, py - y1)
        d = np.where((dx > 0) | (dy > 0),
                     np.hypot(np.maximum(dx, 0.0), np.maximum(dy, 0.0)),
                     np.maximum(dx, dy))
        out = d if out is None else np.minimum(out, d)
    return out


def sweep(points: np.ndarray, v: float, w: float, times: np.ndarray,
          footprint: Footprint = BURGER) -> np.ndarray:
    """Clearance of each point (columns) from the footprint at each time (rows) along the
    arc (v, w)."""
    theta = w * times
    # x = v/w sin(theta), y = v/w (1 - cos(theta)), written so w -> 0 stays exact.
    small = np.abs(theta) < 1e-6
    safe = np.where(small, 1.0, theta)
    x = v * times * np.where(small, 1.0 - theta ** 2 / 6, np.sin(safe) / safe)
    y = v * times * np.where(small, theta / 2, (1.0 - np.cos(safe)) / safe)
    c, s = np.cos(theta)[:, None], np.sin(theta)[:, None]
    dx = points[None, :, 0] - x[:, None]
    dy = points[None, :, 1] - y[:, None]
    local = np.stack([c * dx + s * dy, -s * dx + c * dy], axis=-1)
    return clearance(local, footprint)


def _within_reach(points: np.ndarray, v: float, w: float, horizon: float,
                  config: ShieldConfig) -> np.ndarray:
    """The points the footprint can meet within `horizon` along (v, w): near enough, and on
    the band the footprint sweeps (a corridor, or the annulus about the turning centre).
    Filtering first keeps the sweep to a handful of points in an open room."""
    slack = config.footprint.radius + config.margin_m
    reach = slack + abs(v) * horizon
    keep = np.einsum("ij,ij->i", points, points) <= reach * reach
    if abs(w) * horizon < 1e-9:
        keep &= np.abs(points[:, 1]) <= slack
    else:
        turn_radius = v / w                                   # signed, centre at (0, R)
        off_centre = np.hypot(points[:, 0], points[:, 1] - turn_radius)
        keep &= np.abs(off_centre - abs(turn_radius)) <= slack
    return points[keep]


def _times(v: float, w: float, horizon: float, step: float, radius: float) -> np.ndarray:
    speed = abs(v) + abs(w) * radius          # fastest footprint point
    n = max(1, math.ceil(horizon * speed / step))
    return np.linspace(0.0, horizon, n + 1)


def safe_scale(points: np.ndarray, v: float, w: float, latency: float,
               config: ShieldConfig, margin: float) -> float:
    """Largest k in [0, 1] such that k * (v, w) for `latency` seconds, then braking, keeps
    `margin` (or, from within it, never comes closer)."""
    if v == 0.0 and w == 0.0:
        return 1.0
    tau = max(abs(v) / config.accel, abs(w) / config.angular_accel)
    horizon = latency + tau / 2
    near = _within_reach(points, v, w, horizon, config)
    times = _times(v, w, horizon, config.step_m, config.footprint.radius)
    if near.shape[0] == 0:
        return 1.0
    gaps = sweep(near, v, w, times, config.footprint)
    # Each point on its own: one already inside the margin may not come closer, and it
    # must not hide the others' approach (a min over points would).
    floor = np.minimum(margin, gaps[0] - config.tolerance_m)
    bad = np.flatnonzero((gaps < floor).any(axis=1))
    if bad.size == 0:
        return 1.0
    # The last sample before the first violation is the stretch of arc known to be safe.
    phase = float(times[bad[0] - 1]) if bad[0] > 0 else 0.0
    if phase <= 0.0:
        return 0.0
    if tau == 0.0:
        return min(1.0, phase / latency)
    k = (-latency + math.sqrt(latency * latency + 2.0 * tau * phase)) / tau
    return min(1.0, max(0.0, k))


def time_to_contact(points: np.ndarray, v: float, w: float, config: ShieldConfig) -> float:
    """Seconds along (v, w) at its speed until the footprint first touches a point; +inf
    when none within the horizon. 0 when it touches now and the command pushes on."""
    if v == 0.0 and w == 0.0:
        return math.inf
    horizon = config.ttc_horizon_s
    near = _within_reach(points, v, w, horizon, config)
    times = _times(v, w, horizon, config.ttc_step_m, config.footprint.radius)
    if near.shape[0] == 0:
        return math.inf
    gaps = sweep(near, v, w, times, config.footprint)
    touching = gaps[0] <= config.tolerance_m
    # Touching already: contact now if the command presses on into such a point.
    if (gaps[1:, touching] < gaps[0, touching] - config.tolerance_m).any():
        return 0.0
    free = gaps[:, ~touching].min(axis=1) if (~touching).any() else np.full(times.shape, np.inf)
    hit = np.flatnonzero(free <= 0.0)
    if not hit.size:
        return math.inf
    # Between the last sample clear of contact and the first in it, linearly.
    k = hit[0]
    return float(times[k - 1] + (times[k] - times[k - 1]) * free[k - 1] / (free[k - 1] - free[k]))


def shield_command(v: float, w: float, ranges: np.ndarray, angle_min: float,
                   angle_increment: float, latency: float | None = None,
                   config: ShieldConfig = ShieldConfig()) -> Shielded:
    """The command (v, w) made safe against one scan."""
    latency = config.latency_s if latency is None else max(latency, config.latency_s)
    points, nan_beams = obstacle_points(ranges, angle_min, angle_increment, config.footprint)
    ttc = time_to_contact(points, v, w, config)
    if v == 0.0 and w == 0.0:
        return Shielded(0.0, 0.0, "none", ttc)
    if nan_beams * 100 > BLIND_PERCENT * np.asarray(ranges).size:
        return Shielded(0.0, 0.0, "blind", ttc)
    k = safe_scale(points, v, w, latency, config, config.margin_m)
    if k >= 1.0:
        return Shielded(v, w, "none", ttc)
    translating = v != 0.0
    if (abs(k * v) >= config.creep_v) if translating else (abs(k * w) >= config.creep_w):
        return Shielded(k * v, k * w, "slow", ttc)
    if translating and w != 0.0:
        k_turn = safe_scale(points, 0.0, w, latency, config, config.turn_margin_m)
        if abs(k_turn * w) >= config.creep_w:
            return Shielded(0.0, k_turn * w, "rotate", ttc)
    return Shielded(0.0, 0.0, "stop", ttc)

