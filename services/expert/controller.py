"""The scripted expert: a smooth, memoryless map from one LiDAR scan to (v, w).

The policy learns to imitate this function from scans alone, so it is a pure function of
the scan: no state, no memory, and smooth in the ranges (soft minima and sigmoid weights
instead of thresholds, argmax or mode switches), so that a small network can fit it and
LiDAR noise is not amplified into the turn rate.

How it decides, in the sensor frame (the hull is a square of half-side HULL_HALF around
the sensor):

1. Every valid beam becomes an obstacle point.
2. For each of a fan of candidate headings it computes a *free distance*: how far the hull,
   turned to that heading, could drive straight before some point enters a corridor
   HULL_HALF + side_margin wide. It is a soft minimum over the points, each weighted by a
   sigmoid of how far inside the corridor it lies, so a gap too narrow for the robot has a
   short free distance and a doorway or a pillar gap wide enough has a long one.
3. Gap following: the turn rate is proportional to the lateral component of a
   free-distance-weighted mean of the heading directions (weights free^p times a von
   Mises preference for straight ahead). This steers towards deep, wide free space and
   centres the robot between symmetric obstacles.
4. The speed is a smooth step of the free distance along the arc the robot is about to
   take (the heading it will reach after `lookahead_s` at its turn rate) and of the
   clearance all round, so it slows when anything is close and stops before contact, and
   it slows in bends (to half at `bend_rate`), as a person driving would.
5. Where the free space is perfectly symmetric about the heading (a wall straight ahead,
   open on both sides) the gap term is zero; a small constant counter-clockwise bias,
   scaled by how blocked the way ahead is, breaks the tie the same way every time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from common.robot import HULL_HALF, MAX_V, MAX_W, hull_distance


@dataclass(frozen=True)
class ExpertParams:
    cruise_speed: float = 0.18        # m/s in open space
    turn_limit: float = 1.2           # rad/s, a soft (tanh) ceiling a teleoperator would keep to
    hull_half: float = HULL_HALF      # m, half-side of the square hull around the sensor
    side_margin: float = 0.10         # m, lateral room a corridor must leave beside the hull
    margin_softness: float = 0.03     # m, width of the sigmoid edge of that corridor
    softmin_temperature: float = 0.01  # m, of the soft minimum; it reads up to T*ln(n) short of the true one
    headings: int = 72                # candidate headings over the full circle
    depth_exponent: float = 2.0       # how strongly deeper free space attracts
    forward_preference: float = 1.5   # von Mises concentration of the preference for straight ahead
    turn_gain: float = 2.5            # rad/s per unit of lateral free-space component
    tie_break_turn: float = 0.6       # rad/s counter-clockwise when the way ahead is fully blocked
    stop_distance: float = 0.06       # m of free distance ahead at which v reaches zero
    cruise_distance: float = 0.7      # m of free distance ahead from which v is the cruise speed
    lookahead_s: float = 0.6          # s, the arc used for the speed is the heading reached after this
    near_clearance: float = 0.20      # m, clearance all round below which the robot slows further
    near_slowdown: float = 0.5        # fraction of speed kept when something touches the hull
    bend_rate: float = 0.5            # rad/s of turn at which a bend halves the speed, as a driver slows
    min_valid_fraction: float = 0.5   # of beams; below it the robot is blind and does not drive


def smoothstep(t: np.ndarray | float) -> np.ndarray | float:
    """0 below 0, 1 above 1, C1-smooth in between."""
    t = np.clip(t, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def _softmin(values: np.ndarray, temperature: float, axis: int = -1) -> np.ndarray:
    """-T log sum exp(-x/T): at most min(x), within T log(n) of it, smooth in every x."""
    m = values.min(axis=axis, keepdims=True)
    e = values - m
    e *= -1.0 / temperature
    np.exp(e, out=e)
    return (m - temperature * np.log(e.sum(axis=axis, keepdims=True))).squeeze(axis)


def obstacle_points(ranges, angle_min: float, angle_increment: float, range_min: float,
                    range_max: float, params: ExpertParams) -> tuple[np.ndarray, float]:
    """(N, 2) obstacle points in the sensor frame and the fraction of beams that were valid.

    REP 117: +inf means no return (nothing within range_max, so no point), -inf a return
    closer than range_min (placed on the hull: as close as anything can be), NaN unknown
    (dropped). Returns at range_max are dropped too: they are the same as +inf.
    """
    r = np.asarray(ranges, dtype=np.float64)
    angles = angle_min + angle_increment * np.arange(r.size)
    valid = ~np.isnan(r)
    near = np.isneginf(r)
    r = np.where(near, hull_distance(angles, params.hull_half), r)
    keep = valid & (r < range_max)
    pts = np.stack([r[keep] * np.cos(angles[keep]), r[keep] * np.sin(angles[keep])], axis=1)
    return pts, float(valid.mean()) if r.size else 0.0


def hull_clearance(points: np.ndarray, half: float) -> np.ndarray:
    """Euclidean distance from each point to the square hull (0 inside it)."""
    dx = np.maximum(np.abs(points[:, 0]) - half, 0.0)
    dy = np.maximum(np.abs(points[:, 1]) - half, 0.0)
    return np.hypot(dx, dy)


def free_distance(points: np.ndarray, headings: np.ndarray, range_max: float,
                  params: ExpertParams) -> np.ndarray:
    """Soft free distance of the hull driving straight along each heading (rad).

    In float32 and in place: the (headings x points) arrays are the expert's whole cost
    (0.5 ms a scan in float64 with a fresh array per operation, ~0.2 ms so), and the
    distances need no more than float32's 0.1 um here."""
    h, t = params.hull_half, params.softmin_temperature
    ahead_limit = range_max - h
    if len(points) == 0:
        return np.full(headings.shape, ahead_limit)
    f32 = np.float32
    px, py = points[None, :, 0].astype(f32), points[None, :, 1].astype(f32)
    c, s = np.cos(headings).astype(f32)[:, None], np.sin(headings).astype(f32)[:, None]
    along = px * c
    along += py * s                                                    # (H, N)
    lateral = py * c
    lateral -= px * s
    np.abs(lateral, out=lateral)
    # How much each point blocks the corridor: ~1 well inside it, ~0 well beside it, and
    # only points in front of the hull's rear count (those behind are left behind). The
    # product of the two sigmoids, sigmoid(x) = (1 + tanh(x / 2)) / 2, built in place.
    k = f32(0.5 / params.margin_softness)
    blocking = lateral
    blocking -= f32(h + params.side_margin)
    blocking *= -k
    np.tanh(blocking, out=blocking)
    blocking += f32(1.0)
    behind = along + f32(h)
    behind *= k
    np.tanh(behind, out=behind)
    behind += f32(1.0)
    blocking *= behind
    blocking *= f32(0.25)
    # A point that does not block is pushed out to the range limit, where it cannot lower
    # the soft minimum below what an empty corridor would give:
    # blocking * gap + (1 - blocking) * ahead_limit, with gap = max(along - h, 0).
    gap = along
    gap -= f32(h)
    np.maximum(gap, f32(0.0), out=gap)
    gap -= f32(ahead_limit)
    gap *= blocking
    gap += f32(ahead_limit)
    candidates = np.concatenate([gap, np.full((len(headings), 1), ahead_limit, dtype=f32)], axis=1)
    return np.maximum(_softmin(candidates, t), 0.0).astype(np.float64)


def command_from_scan(ranges, angle_min: float, angle_increment: float, range_min: float,
                      range_max: float, params: ExpertParams = ExpertParams()) -> tuple[float, float]:
    """The expert's (v m/s, w rad/s) for one scan; see the module docstring."""
    p = params
    if range_max <= p.hull_half:
        # A sensor that cannot see past the hull shows no free space at all: stop.
        return 0.0, 0.0
    points, valid_fraction = obstacle_points(ranges, angle_min, angle_increment, range_min, range_max, p)
    headings = np.linspace(-math.pi, math.pi, p.headings, endpoint=False)
    free = free_distance(points, headings, range_max, p)

    # Gap following: lateral component of the preference-weighted free-space direction.
    weights = (free / (range_max - p.hull_half)) ** p.depth_exponent * np.exp(
        p.forward_preference * (np.cos(headings) - 1.0))
    lateral = float((weights * np.sin(headings)).sum() / max(weights.sum(), 1e-9))

    ahead = float(free_distance(points, np.array([0.0]), range_max, p)[0])
    blocked = 1.0 - smoothstep((ahead - p.stop_distance) / (p.cruise_distance - p.stop_distance))
    w = p.turn_limit * math.tanh((p.turn_gain * lateral + p.tie_break_turn * blocked) / p.turn_limit)

    # Speed: free distance along the arc the turn rate is taking it (the smaller of the
    # straight-ahead and the look-ahead heading, softly), then the clearance all round.
    arc = float(free_distance(points, np.array([w * p.lookahead_s]), range_max, p)[0])
    path = float(_softmin(np.array([ahead, arc]), p.softmin_temperature))
    v = p.cruise_speed * float(smoothstep((path - p.stop_distance) / (p.cruise_distance - p.stop_distance)))
    if len(points):
        nearest = float(_softmin(hull_clearance(points, p.hull_half), p.softmin_temperature))
        v *= p.near_slowdown + (1.0 - p.near_slowdown) * float(smoothstep(nearest / p.near_clearance))
    # Slowing in bends ties v to w the way a teleoperator's hands do; without it v is the
    # cruise speed almost everywhere and carries no signal for the policy to learn.
    v /= 1.0 + (w / p.bend_rate) ** 2
    v *= float(smoothstep((valid_fraction - p.min_valid_fraction) / (1.0 - p.min_valid_fraction)))
    return float(np.clip(v, -MAX_V, MAX_V)), float(np.clip(w, -MAX_W, MAX_W))
