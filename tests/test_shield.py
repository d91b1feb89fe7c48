"""The shield against the cases that break naive ones (issue 14): the expected values come
from the robot's specification, written here as literals, and from MuJoCo itself.

The Burger (turtlebot3_burger.urdf): a 0.140 m square collision box centred under the LiDAR,
0.032 m behind the wheel axle; wheels at y = +-0.080, 0.018 m wide, radius 0.033 m. Limits:
0.22 m/s, 2.84 rad/s, 1.0 m/s^2 per wheel. A command holds for one 0.2 s control period.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from navsim.core import Simulation
from services.arbiter.shield import shield_command

BEAMS = 360
INC = 2 * math.pi / BEAMS
ANGLES = np.arange(BEAMS) * INC
HULL_FRONT_FROM_SENSOR = 0.070       # box half-side; the sensor sits at the box's centre
LATENCY = 0.2
ACCEL = 1.0
MAX_V = 0.22


def wall_ahead(gap_from_sensor: float) -> np.ndarray:
    """Ranges of a flat wall across the robot's path, `gap_from_sensor` ahead of the LiDAR."""
    c = np.cos(ANGLES)
    with np.errstate(divide="ignore"):
        r = np.where(c > 1e-9, gap_from_sensor / c, np.inf)
    r[r > 3.5] = np.inf
    return r.astype(np.float32)


def stopping_distance(v: float) -> float:
    """Held for one period, then braked at the wheel limit."""
    return abs(v) * LATENCY + v * v / (2 * ACCEL)


# -- geometry against one scan ---------------------------------------------------------------

@pytest.mark.parametrize("gap", [0.02, 0.04, 0.06, 0.08, 0.10, 0.15])
def test_forward_into_a_wall_is_slowed_to_what_can_stop_in_time(gap):
    # A shield that ignored the period of latency would allow 0.22 m/s at a 0.06 m gap
    # (braking alone takes 0.024 m); one that measured from the sensor instead of the hull
    # would see 0.13 m and allow it too. Either breaks the inequality below.
    out = shield_command(MAX_V, 0.0, wall_ahead(HULL_FRONT_FROM_SENSOR + gap), 0.0, INC)
    assert 0.0 <= out.v <= MAX_V and stopping_distance(out.v) <= gap
    if stopping_distance(MAX_V) > gap:
        assert out.v < MAX_V and out.shield in ("slow", "stop")


def test_a_clear_scan_leaves_the_command_alone():
    out = shield_command(0.2, 1.5, np.full(BEAMS, np.inf, np.float32), 0.0, INC)
    assert (out.v, out.w, out.shield, out.ttc) == (0.2, 1.5, "none", math.inf)


def test_a_wall_far_enough_leaves_full_speed():
    out = shield_command(MAX_V, 0.0, wall_ahead(HULL_FRONT_FROM_SENSOR + 0.5), 0.0, INC)
    assert (out.v, out.shield) == (MAX_V, "none")


def test_the_wheels_are_part_of_the_footprint():
    # The wheels' outer faces are 0.089 m off the centreline, 0.019 m beyond the box. A post
    # that will pass 0.105 m off the centreline clears the box by 0.035 m, more than the
    # documented 0.03 m margin, but the wheel by only 0.016 m: the shield must slow.
    beam = 41                      # 0.12 m ahead of the sensor
    r = np.full(BEAMS, np.inf, np.float32)
    r[beam] = 0.105 / math.sin(ANGLES[beam])
    out = shield_command(MAX_V, 0.0, r, 0.0, INC)
    assert out.shield != "none" and out.v < MAX_V


def test_ttc_is_the_gap_over_the_speed():
    gap = 0.33
    out = shield_command(MAX_V, 0.0, wall_ahead(HULL_FRONT_FROM_SENSOR + gap), 0.0, INC)
    assert out.ttc == pytest.approx(gap / MAX_V, abs=0.05)
    assert shield_command(0.0, 0.0, wall_ahead(0.3), 0.0, INC).ttc == math.inf


def test_a_neg_inf_beam_ahead_is_contact():
    # -inf: a return closer than range_min (0.12 m), i.e. against the hull.
    r = np.full(BEAMS, np.inf, np.float32)
    r[[358, 359, 0, 1, 2]] = -np.inf
    forward = shield_command(0.1, 0.0, r, 0.0, INC)
    assert (forward.v, forward.w) == (0.0, 0.0) and forward.shield == "stop"
    assert forward.ttc == 0.0
    backward = shield_command(-0.1, 0.0, r, 0.0, INC)
    assert (backward.v, backward.shield) == (-0.1, "none")


def test_a_touching_beam_behind_does_not_hide_a_wall_ahead():
    # A -inf beam (noise near a wall, say) behind the robot is contact there, and forward
    # motion does not come closer to it; the wall ahead must still slow the robot.
    gap = 0.04
    r = wall_ahead(HULL_FRONT_FROM_SENSOR + gap)
    r[180] = -np.inf
    out = shield_command(MAX_V, 0.0, r, 0.0, INC)
    assert out.v < MAX_V and stopping_distance(out.v) <= gap


def test_a_robot_already_touching_does_not_push_on():
    # A sensor that sees inside range_min 0.12 (range_min 0 here): a wall 5 mm inside the
    # box's front face. Navigation2 issue 4355: points already inside the footprint must
    # still stop motion into them.
    r = wall_ahead(HULL_FRONT_FROM_SENSOR - 0.005)
    for v, w in [(0.05, 0.0), (0.2, 0.0), (0.1, 1.0)]:
        out = shield_command(v, w, r, 0.0, INC)
        assert out.v <= 0.0, (v, w, out)
    # Turning on the spot swings the front corners forward, deeper into the wall.
    assert shield_command(0.0, 1.0, r, 0.0, INC).w == 0.0
    away = shield_command(-0.1, 0.0, r, 0.0, INC)
    assert (away.v, away.shield) == (-0.1, "none")


def test_blocked_forward_keeps_a_safe_rotation():
    # A thin post 0.031 m ahead of the hull: no room to go on, but a turn on the spot moves
    # the front face by millimetres only, so a policy turning away is let turn.
    r = np.full(BEAMS, np.inf, np.float32)
    r[[359, 0, 1]] = HULL_FRONT_FROM_SENSOR + 0.031
    out = shield_command(0.2, 1.0, r, 0.0, INC)
    assert out.shield == "rotate" and out.v == 0.0 and 0.0 < out.w <= 1.0
    straight = shield_command(0.2, 0.0, r, 0.0, INC)
    assert (straight.v, straight.w, straight.shield) == (0.0, 0.0, "stop")


@pytest.mark.parametrize("nan_beams, blind", [(36, False), (37, True)])
def test_too_many_nan_beams_is_blind(nan_beams, blind):
    # The contract: more than 10% NaN beams is a sensor fault.
    r = np.full(BEAMS, np.inf, np.float32)
    r[:nan_beams] = np.nan
    out = shield_command(0.2, 0.0, r, 0.0, INC)
    assert (out.shield == "blind") == blind
    assert (out.v == 0.0) == blind


# -- closed loop in MuJoCo: the ground truth of contact -----------------------------------------

def world_file(tmp_path, geoms: str) -> str:
    path = tmp_path / "world.xml"
    path.write_text(f"<mujoco><worldbody>{geoms}</worldbody></mujoco>")
    return str(path)


def drive(world: str, spawn, command, ticks: int, shield: bool):
    """(obstacles touched, least ground-truth clearance, final pose, shield words)."""
    sim = Simulation(world, spawn, seed=3)
    touched, least, words = [], math.inf, []
    for k in range(ticks):
        v, w = command(k)
        if shield:
            out = shield_command(v, w, sim.scan(), 0.0, INC)
            v, w = out.v, out.w
            words.append(out.shield)
        touched += sim.step(v, w)
        least = min(least, sim.clearance())
    return touched, least, sim.pose(), words


WALL_AT_1M = '<geom name="wall" type="box" pos="1.0 0 0.2" size="0.05 1 0.2"/>'


def test_full_speed_at_a_wall_stops_short_of_it(tmp_path):
    world = world_file(tmp_path, WALL_AT_1M)
    assert drive(world, (0, 0, 0), lambda k: (MAX_V, 0.0), 40, shield=False)[0] == ["wall"]
    touched, least, (x, _, _), words = drive(world, (0, 0, 0), lambda k: (MAX_V, 0.0), 40, shield=True)
    assert touched == [] and least > 0.0
    # ... and it still gets there: the hull's front (x + 0.038) within 0.1 m of the wall.
    assert 0.95 - (x + 0.038) < 0.1


def test_reversing_into_a_wall_stops_short_of_it(tmp_path):
    world = world_file(tmp_path, WALL_AT_1M)
    spawn = (0.0, 0.0, math.pi)          # back to the wall
    assert drive(world, spawn, lambda k: (-MAX_V, 0.0), 40, shield=False)[0] == ["wall"]
    touched, least, _, _ = drive(world, spawn, lambda k: (-MAX_V, 0.0), 40, shield=True)
    assert touched == [] and least > 0.0


def test_an_arc_that_clips_a_corner(tmp_path):
    # A box whose corner the hull's front-left corner meets on a left turn, while the
    # straight path and the sensor's own arc pass it.
    world = world_file(tmp_path, '<geom name="box" type="box" pos="0.35 0.30 0.2" size="0.1 0.1 0.2"/>')
    def arc(k):
        return (0.15, 0.6)
    assert drive(world, (0, 0, 0), arc, 30, shield=False)[0] == ["box"]
    touched, least, _, words = drive(world, (0, 0, 0), arc, 30, shield=True)
    assert touched == [] and least > 0.0 and set(words) - {"none"}


def test_rotation_with_a_pillar_beside_the_rear_corner(tmp_path):
    # The box's rear corners sweep a circle of radius hypot(0.102, 0.070) = 0.124 m about
    # the axle; a 0.02 m pillar centred 0.135 m behind it is 0.013 m off the rear face, so a
    # disc or a sensor-centred square would call the turn safe.
    world = world_file(tmp_path, '<geom name="pillar" type="cylinder" pos="-0.135 0 0.2" size="0.02 0.2"/>')
    def spin(k):
        return (0.0, 2.84)
    assert drive(world, (0, 0, 0), spin, 10, shield=False)[0] == ["pillar"]
    touched, least, _, words = drive(world, (0, 0, 0), spin, 10, shield=True)
    assert touched == [] and least > 0.0 and "stop" in words


def test_starting_against_a_wall_it_backs_off_but_never_pushes(tmp_path):
    world = world_file(tmp_path, WALL_AT_1M)
    front_gap = 0.003
    spawn = (0.95 - 0.038 - front_gap, 0.0, 0.0)
    touched, least, (x, _, _), words = drive(world, spawn, lambda k: (MAX_V, 0.5), 15, shield=True)
    assert touched == [] and least > 0.0
    touched, _, (x_back, _, _), _ = drive(world, spawn, lambda k: (-0.1, 0.0), 10, shield=True)
    assert touched == [] and x_back < spawn[0] - 0.1
