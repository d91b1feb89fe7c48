"""The scripted expert's controller against synthetic scans: walls, corridors, pillars, corners.

The robot sits at the origin facing +x; scans are ray-cast in numpy against line segments
and circles, with the contract's geometry (360 beams CCW from forward, 0.12-3.5 m, REP 117).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from common.robot import MAX_V, MAX_W
from services.expert.controller import ExpertParams, command_from_scan

INC = 2 * math.pi / 360
ANGLES = np.arange(360) * INC
RANGE_MIN, RANGE_MAX = 0.12, 3.5
PARAMS = ExpertParams()


def scan_of(segments=(), circles=(), noise=0.0, rng=None) -> np.ndarray:
    """Ranges from the origin to segments (x1, y1, x2, y2) and circles (x, y, r), REP 117."""
    d = np.stack([np.cos(ANGLES), np.sin(ANGLES)], axis=1)
    best = np.full(360, np.inf)
    for x1, y1, x2, y2 in segments:
        e = np.array([x2 - x1, y2 - y1])
        den = -d[:, 0] * e[1] + d[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (-x1 * e[1] + y1 * e[0]) / den
            s = (d[:, 0] * y1 - d[:, 1] * x1) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (s >= 0) & (s <= 1)
        best = np.where(hit & (t < best), t, best)
    for cx, cy, r in circles:
        b = -(d @ np.array([cx, cy]))
        disc = b * b - (cx * cx + cy * cy - r * r)
        t = -b - np.sqrt(np.maximum(disc, 0.0))
        best = np.where((disc >= 0) & (t > 0) & (t < best), t, best)
    if noise:
        best = best + rng.normal(0.0, noise, 360)
    ranges = np.where(best > RANGE_MAX, np.inf, best)
    return np.where(ranges < RANGE_MIN, -np.inf, ranges).astype(np.float32)


def command(ranges, angle_min=0.0, params=PARAMS):
    return command_from_scan(ranges, angle_min, INC, RANGE_MIN, RANGE_MAX, params)


def wall_ahead(distance, tilt_deg=0.0, half_length=2.0):
    """A straight wall crossing the forward axis at `distance`, turned by `tilt_deg`."""
    t = math.radians(tilt_deg)
    dx, dy = -math.sin(t) * half_length, math.cos(t) * half_length
    return (distance - dx, -dy, distance + dx, dy)


def random_scene(rng):
    """A few walls and 0.15 m pillars at random, none closer than the hull's reach."""
    segments, circles = [], []
    for _ in range(rng.integers(1, 4)):
        a, d, length = rng.uniform(0, 2 * math.pi), rng.uniform(0.25, 1.5), rng.uniform(0.5, 3.0)
        cx, cy, t = d * math.cos(a), d * math.sin(a), a + math.pi / 2
        segments.append((cx - length * math.cos(t) / 2, cy - length * math.sin(t) / 2,
                         cx + length * math.cos(t) / 2, cy + length * math.sin(t) / 2))
    for _ in range(rng.integers(0, 4)):
        a, d = rng.uniform(0, 2 * math.pi), rng.uniform(0.35, 2.0)
        circles.append((d * math.cos(a), d * math.sin(a), 0.15))
    return segments, circles


@pytest.fixture(scope="module")
def scenes():
    rng = np.random.default_rng(7)
    return [scan_of(*random_scene(rng)) for _ in range(60)]


def test_within_robot_limits_and_a_teleoperators_turn_rates(scenes):
    for ranges in scenes:
        v, w = command(ranges)
        assert 0.0 <= v <= MAX_V
        assert abs(w) <= min(MAX_W, PARAMS.turn_limit) + 1e-9


def test_open_space_cruises_straight():
    v, w = command(np.full(360, np.inf, np.float32))
    assert v == pytest.approx(PARAMS.cruise_speed, abs=1e-6)
    assert abs(w) < 1e-6


def test_inf_is_the_same_as_nothing_within_range():
    ranges = scan_of([wall_ahead(0.5, 20)])
    at_max = np.where(np.isposinf(ranges), RANGE_MAX, ranges)
    assert command(ranges) == pytest.approx(command(at_max), abs=1e-9)


def test_checker_wall_slows_and_turns_without_a_dead_stop():
    open_v, _ = command(np.full(360, np.inf, np.float32))
    ranges = np.full(360, 3.0, np.float32)
    ranges[list(range(0, 31)) + list(range(330, 360))] = 0.25
    v, w = command(ranges)
    assert v < open_v and abs(w) > 0.3


def test_slows_as_a_wall_ahead_comes_closer():
    speeds = [command(scan_of([wall_ahead(d)]))[0] for d in (2.0, 1.0, 0.6, 0.4, 0.25, 0.18)]
    # Never faster when closer (to 1e-6 m/s: the bend slowdown moves v by ~1e-8 far away).
    assert all(nearer <= farther + 1e-6 for farther, nearer in zip(speeds, speeds[1:]))
    assert speeds[0] == pytest.approx(PARAMS.cruise_speed, abs=1e-3)
    assert speeds[-1] < 0.02


def test_symmetric_wall_tie_break_is_deterministic_and_counter_clockwise():
    ranges = scan_of([wall_ahead(0.3)])
    first = command(ranges)
    assert all(command(ranges) == first for _ in range(3))
    assert first[1] > 0.3


def test_tie_break_is_continuous_as_the_wall_tilts():
    """Tilting the wall through square-on never makes w jump or flip abruptly."""
    tilts = np.linspace(-10, 10, 41)
    ws = np.array([command(scan_of([wall_ahead(0.35, t)]))[1] for t in tilts])
    assert np.abs(np.diff(ws)).max() < 0.1
    # Tilted one way the wall opens to the left (its left end is farther) and the robot turns
    # left; tilted the other way it turns right.
    assert ws[0] > 0.3 and ws[-1] < ws[0]


def test_turns_away_from_a_wall_close_on_one_side():
    left_wall = (-1.0, 0.2, 2.0, 0.2)
    v, w = command(scan_of([left_wall]))
    assert w < -0.05 and v < PARAMS.cruise_speed
    v, w = command(scan_of([(-1.0, -0.2, 2.0, -0.2)]))
    assert w > 0.05


@pytest.mark.parametrize("offset", [-0.08, 0.08])
def test_corridor_steers_back_to_the_centre(offset):
    # 0.8 m wide corridor; the robot sits `offset` m left (+) of its centre line.
    corridor = [(-2.0, 0.4 - offset, 3.5, 0.4 - offset), (-2.0, -0.4 - offset, 3.5, -0.4 - offset)]
    v, w = command(scan_of(corridor))
    assert v > 0.1
    assert w * offset < 0 and abs(w) > 0.02


def test_corridor_centred_goes_straight():
    v, w = command(scan_of([(-2.0, 0.4, 3.5, 0.4), (-2.0, -0.4, 3.5, -0.4)]))
    assert v > 0.15 and abs(w) < 0.02


def test_steers_for_the_gap_between_pillars_rather_than_into_one():
    # Pillars 1.1 m apart as in turtlebot3_world, the robot heading just left of the middle one.
    pillars = [(0.7, y - 0.05, 0.15) for y in (-1.1, 0.0, 1.1)]
    v, w = command(scan_of(circles=pillars))
    assert w > 0.05 and v > 0.05


def test_corner_turns_out_of_it():
    # Walls ahead and on the left: the only way out is to the right.
    v, w = command(scan_of([wall_ahead(0.35), (-1.0, 0.3, 0.35, 0.3)]))
    assert w < -0.3


def test_nan_beams_are_ignored():
    ranges = scan_of([wall_ahead(0.6, 15), (-1.0, -0.5, 2.0, -0.5)])
    unknown = ranges.copy()
    unknown[100:110] = np.nan   # beams that saw nothing but far space; unknown changes little
    assert command(unknown) == pytest.approx(command(ranges), abs=0.02)
    v, w = command(np.full(360, np.nan, np.float32))
    assert v == 0.0 and math.isfinite(w)


@pytest.mark.parametrize("layout", ["spread", "sector"])
def test_a_partly_blind_expert_slows_down_and_a_half_blind_one_stops(layout):
    """README (services/expert): as the share of valid beams falls from all to half, v ramps
    down to 0. Open space otherwise, so nothing else slows it."""
    speeds = []
    for nan_share in (0.0, 0.1, 0.25, 0.4, 0.5, 0.7, 1.0):
        ranges = np.full(360, np.inf, np.float32)
        n = round(nan_share * 360)
        blind = np.linspace(0, 360, n, endpoint=False).astype(int) if layout == "spread" else np.arange(90, 90 + n) % 360
        ranges[blind] = np.nan
        v, w = command(ranges)
        assert math.isfinite(w) and abs(w) <= MAX_W
        speeds.append(v)
    assert speeds[0] == pytest.approx(PARAMS.cruise_speed, abs=1e-6)
    assert speeds[0] > speeds[1] > speeds[2] > speeds[3] > 0.0, speeds
    assert speeds[2] < 0.75 * speeds[0], "a quarter of the beams blind is a clear slowdown"
    assert speeds[4:] == [0.0, 0.0, 0.0], speeds


def test_negative_inf_is_very_close():
    ranges = np.full(360, np.inf, np.float32)
    ranges[-3:], ranges[:4] = -np.inf, -np.inf
    v, w = command(ranges)
    assert v < 0.01 and abs(w) > 0.3
    ranges = np.full(360, np.inf, np.float32)
    ranges[40:60] = -np.inf          # something touching the front-left corner
    assert command(ranges)[1] < 0


def test_beam_zero_need_not_point_forward():
    """angle_min = -pi with the beams rolled by half a turn is the same scan."""
    ranges = scan_of([wall_ahead(0.5, 25), (-1.0, 0.35, 2.0, 0.35)], circles=[(0.8, -0.4, 0.15)])
    assert command(np.roll(ranges, 180), angle_min=-math.pi) == pytest.approx(command(ranges), abs=1e-9)


def test_a_read_only_scan_is_accepted_and_left_alone():
    ranges = scan_of([wall_ahead(0.4)])
    frozen = np.frombuffer(ranges.tobytes(), dtype="<f4")
    assert command(frozen) == command(ranges)


def test_lidar_noise_is_not_amplified(scenes):
    """1 cm of range noise on every beam moves the command by a small, bounded amount."""
    rng = np.random.default_rng(3)
    dv, dw = [], []
    for ranges in scenes:
        v0, w0 = command(ranges)
        for _ in range(3):
            v1, w1 = command(ranges + rng.normal(0.0, 0.01, 360).astype(np.float32))
            dv.append(abs(v1 - v0))
            dw.append(abs(w1 - w0))
    # Measured on these scenes: |dv| <= 0.01 m/s and |dw| <= 0.06 rad/s; the bound leaves room.
    assert max(dv) < 0.02 and max(dw) < 0.12
    assert np.median(dw) < 0.01


def test_lipschitz_in_the_scan(scenes):
    """|d command| / max |d range| stays bounded for random perturbations of every size."""
    rng = np.random.default_rng(4)
    ratios_v, ratios_w = [], []
    for ranges in scenes[:30]:
        v0, w0 = command(ranges)
        for scale in (0.002, 0.02):
            delta = rng.uniform(-scale, scale, 360).astype(np.float32)
            v1, w1 = command(ranges + delta)
            size = float(np.abs(delta).max())
            ratios_v.append(abs(v1 - v0) / size)
            ratios_w.append(abs(w1 - w0) / size)
    assert max(ratios_v) < 2.0      # m/s per m
    assert max(ratios_w) < 15.0     # rad/s per m


def test_parameters_are_one_dataclass():
    slower = dataclasses.replace(PARAMS, cruise_speed=0.1)
    v, _ = command(np.full(360, np.inf, np.float32), params=slower)
    assert v == pytest.approx(0.1, abs=1e-6)
