"""The shield's parts (services/arbiter/shield.py) against oracles written here: the Burger's
footprint from turtlebot3_burger.urdf, the README's parameters, the rigid-body arc of a
differential drive, and the stopping rule "hold one period, then brake at 1.0 m/s^2".

Axle frame (x forward, y left); the LiDAR sits 0.032 m behind the axle. Footprint: the
collision box x -0.102..0.038, y +-0.070 and the wheels x +-0.033, y +-0.089.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from services.arbiter.shield import BURGER, ShieldConfig, clearance, obstacle_points, safe_scale, shield_command, sweep, time_to_contact

BOX = (-0.102, 0.038, -0.070, 0.070)
WHEELS = (-0.033, 0.033, -0.089, 0.089)
LIDAR_X = -0.032
INC = 2 * math.pi / 360
CONFIG = ShieldConfig()


def rect_distance(px, py, rect):
    """Signed distance from a point to one rectangle: outside, to its nearest point; inside,
    minus the distance to its nearest side."""
    x0, x1, y0, y1 = rect
    if x0 <= px <= x1 and y0 <= py <= y1:
        return -min(px - x0, x1 - px, py - y0, y1 - py)
    nx, ny = min(max(px, x0), x1), min(max(py, y0), y1)
    return math.hypot(px - nx, py - ny)


def footprint_distance(px, py):
    return min(rect_distance(px, py, BOX), rect_distance(px, py, WHEELS))


def pose_at(v, w, t):
    """Where the axle is after t seconds of (v, w) from the origin: the exact arc."""
    if w == 0.0:
        return v * t, 0.0, 0.0
    return v / w * math.sin(w * t), v / w * (1 - math.cos(w * t)), w * t


def clearance_along(points, v, w, t):
    """Least footprint clearance of the points with the robot at time t along (v, w)."""
    x, y, th = pose_at(v, w, t)
    c, s = math.cos(th), math.sin(th)
    return min(footprint_distance(c * (px - x) + s * (py - y), -s * (px - x) + c * (py - y)) for px, py in points)


def least_clearance_stopping(points, v, w, latency=0.2, accel=1.0, angular_accel=12.5, dt=0.002):
    """Least clearance over: (v, w) held for `latency`, then both braked at their limits
    (the one that takes longer sets the time; both scale down together, keeping the arc)."""
    tau = max(abs(v) / accel, abs(w) / angular_accel)
    pose, least = np.zeros(3), math.inf
    t = 0.0
    while t <= latency + tau + dt:
        k = 1.0 if t <= latency else max(0.0, 1.0 - (t - latency) / tau) if tau else 0.0
        x, y, th = pose
        c, s = math.cos(th), math.sin(th)
        least = min(least, min(footprint_distance(c * (px - x) + s * (py - y), -s * (px - x) + c * (py - y))
                               for px, py in points))
        pose = pose + dt * np.array([k * v * c, k * v * s, k * w])
        t += dt
    return least


# -- the documented constants ----------------------------------------------------------------

def test_the_footprint_is_the_burgers_box_and_wheels():
    assert BURGER.rects == (BOX, WHEELS)
    # The farthest point from the axle is the box's rear corner.
    assert BURGER.radius == pytest.approx(math.hypot(0.102, 0.070))


def test_the_parameters_are_the_readmes():
    c = ShieldConfig()
    assert (c.latency_s, c.margin_m, c.turn_margin_m, c.accel, c.step_m, c.ttc_horizon_s, c.ttc_step_m,
            c.creep_v, c.creep_w, c.tolerance_m) == (0.2, 0.03, 0.02, 1.0, 0.01, 2.0, 0.02, 0.02, 0.10, 1e-4)
    assert c.angular_accel == pytest.approx(2 * 1.0 / 0.160)         # 12.5 rad/s^2 on the spot
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.margin_m = 0.0


# -- the scan as points ------------------------------------------------------------------------

def test_beams_become_points_in_the_axle_frame_at_the_scans_own_angles():
    r = np.array([1.0, 2.0, np.inf, np.nan, 0.5], np.float32)
    points, nan_beams = obstacle_points(r, 0.5, 0.25)
    assert nan_beams == 1 and points.shape == (3, 2), "+inf and NaN make no point"
    for (px, py), dist, angle in zip(points, (1.0, 2.0, 0.5), (0.5, 0.75, 1.5)):
        assert (px, py) == pytest.approx((LIDAR_X + dist * math.cos(angle), dist * math.sin(angle)), abs=1e-9)


@pytest.mark.parametrize("angle, on_hull", [
    (0.0, (0.038, 0.0)),                       # the box's front face
    (math.pi, (-0.102, 0.0)),                  # its rear face
    (math.pi / 2, (LIDAR_X, 0.089)),           # the left wheel's outer face, beyond the box's side
    (-math.pi / 2, (LIDAR_X, -0.089)),
    (math.atan2(0.070, 0.070), (0.038, 0.070)),  # the box's front-left corner
    (math.atan2(-0.070, -0.070), (-0.102, -0.070)),
])
def test_a_neg_inf_beam_is_a_point_on_the_hull(angle, on_hull):
    points, _ = obstacle_points(np.array([-np.inf]), angle, INC)
    assert tuple(points[0]) == pytest.approx(on_hull, abs=1e-9)
    assert clearance(points)[0] == pytest.approx(0.0, abs=1e-9)


# -- clearance and the sweep ---------------------------------------------------------------------

@pytest.mark.parametrize("point", [(0.138, 0.0), (-0.202, 0.0), (0.0, 0.189), (0.0, -0.3), (0.138, 0.17),
                                   (-0.2, -0.17), (0.0, 0.0), (0.03, 0.065), (0.0, 0.08), (-0.1, 0.0),
                                   (0.035, -0.085), (0.05, 0.08)])
def test_clearance_is_the_signed_distance_to_box_and_wheels(point):
    assert clearance(np.array([point]))[0] == pytest.approx(footprint_distance(*point), abs=1e-12)


@pytest.mark.parametrize("v, w", [(0.2, 0.0), (-0.15, 0.0), (0.2, 1.0), (0.1, -2.5), (0.0, 2.84), (0.22, 9e-7),
                                  (0.2, 0.6)])
def test_the_sweep_follows_the_exact_arc(v, w):
    rng = np.random.default_rng(int(abs(w) * 1e3 + abs(v) * 1e3))
    points = rng.uniform(-0.6, 0.6, (40, 2))
    times = np.linspace(0.0, 1.5, 16)
    gaps = sweep(points, v, w, times)
    assert gaps.shape == (16, 40)
    for i, t in enumerate(times):
        for j in (0, 7, 19, 39):
            assert gaps[i, j] == pytest.approx(clearance_along([points[j]], v, w, t), abs=1e-9), (t, points[j])


# -- how far the command may go ----------------------------------------------------------------------

SCENES = {
    "wall ahead": [(0.038 + 0.03 + g, y) for g in (0.06,) for y in np.linspace(-0.3, 0.3, 31)],
    "post on the left arc": [(0.25, 0.12)],
    "post ahead right": [(0.18, -0.05)],
    "wall behind": [(-0.102 - 0.08, y) for y in np.linspace(-0.3, 0.3, 31)],
    "pillar beside": [(0.0, 0.089 + 0.05)],
    # 0.064 m beyond the margin: 0.22 m/s needs 0.068 m (0.044 held, 0.024 braking), so the
    # last stretch of the braking is what decides.
    "wall at the edge": [(0.038 + 0.03 + 0.064, y) for y in np.linspace(-0.3, 0.3, 31)],
}


@pytest.mark.parametrize("scene", sorted(SCENES))
@pytest.mark.parametrize("v, w", [(0.22, 0.0), (0.2, 1.0), (0.15, -1.5), (-0.2, 0.0), (0.0, 2.84), (0.1, 0.3)])
def test_the_scaled_command_can_stop_with_the_margin_and_is_not_slower_than_it_must_be(scene, v, w):
    points = np.array(SCENES[scene])
    k = safe_scale(points, v, w, 0.2, CONFIG, CONFIG.margin_m)
    assert 0.0 <= k <= 1.0
    start = clearance(points).min()
    floor = min(CONFIG.margin_m, start)
    # Safe: k times the command, held 0.2 s and braked, keeps the margin (or, from within
    # it, does not come closer), to the sweep's 0.01 m resolution.
    assert least_clearance_stopping(points, k * v, k * w) >= floor - 0.012, (k, scene)
    # Not needlessly slow: a little more than k would break it.
    if k < 1.0:
        more = min(1.0, k + 0.1)
        assert least_clearance_stopping(points, more * v, more * w) < floor + 0.012, (k, scene)


def test_nothing_in_reach_or_no_command_is_full_scale():
    far = np.array([[3.0, 3.0]])
    assert safe_scale(far, 0.22, 0.0, 0.2, CONFIG, 0.03) == 1.0
    assert safe_scale(np.zeros((0, 2)), 0.22, 1.0, 0.2, CONFIG, 0.03) == 1.0
    assert safe_scale(np.array([[0.05, 0.0]]), 0.0, 0.0, 0.2, CONFIG, 0.03) == 1.0


def test_a_longer_latency_asks_for_more_room():
    points = np.array(SCENES["wall ahead"])
    assert safe_scale(points, 0.22, 0.0, 0.4, CONFIG, 0.03) < safe_scale(points, 0.22, 0.0, 0.2, CONFIG, 0.03)
    # Without braking time (an infinite acceleration) only the held period counts: 0.06 m
    # of room beyond the margin, 0.4 s at 0.22 m/s would take 0.088 m.
    instant = dataclasses.replace(CONFIG, accel=math.inf, angular_accel=math.inf)
    assert safe_scale(points, 0.22, 0.0, 0.4, instant, 0.03) == pytest.approx(0.06 / 0.4 / 0.22, abs=0.06)


@pytest.mark.parametrize("gap, v", [(0.33, 0.22), (0.1, 0.1), (0.3, -0.2), (0.05, 0.2)])
def test_ttc_is_the_time_to_touch_at_the_commanded_speed(gap, v):
    if v > 0:
        points = np.array([(0.038 + gap, y) for y in np.linspace(-0.2, 0.2, 21)])
    else:
        points = np.array([(-0.102 - gap, y) for y in np.linspace(-0.2, 0.2, 21)])
    assert time_to_contact(points, v, 0.0, CONFIG) == pytest.approx(gap / abs(v), abs=2e-3)
    assert time_to_contact(points, -v, 0.0, CONFIG) == math.inf, "driving away never touches"
    assert time_to_contact(points, 0.0, 0.0, CONFIG) == math.inf


def test_ttc_on_an_arc_and_beyond_the_horizon():
    # Turning on the spot counter-clockwise, the box's rear face (x = -0.102) sweeps round
    # a post 0.1137 m from the axle at 170 degrees: they meet where rho cos(theta) = -0.102.
    rho = math.hypot(0.102, 0.070) - 0.01
    post = np.array([[rho * math.cos(math.radians(170)), rho * math.sin(math.radians(170))]])
    expected = math.radians(170) - math.acos(-0.102 / rho)
    assert time_to_contact(post, 0.0, 1.0, CONFIG) == pytest.approx(expected, abs=0.02)
    assert time_to_contact(post, 0.0, 2.0, CONFIG) == pytest.approx(expected / 2, abs=0.01)
    far = np.array([[0.038 + 0.5, 0.0]])
    assert time_to_contact(far, 0.2, 0.0, CONFIG) == math.inf, "2.5 s away: beyond the 2 s horizon"


def test_ttc_is_zero_when_touching_and_pushing_on_and_free_when_backing_off():
    touching = np.array([(0.038, y) for y in np.linspace(-0.05, 0.05, 11)])
    assert time_to_contact(touching, 0.1, 0.0, CONFIG) == 0.0
    assert time_to_contact(touching, -0.1, 0.0, CONFIG) == math.inf
    # Touching one point, another ahead of the other side: the touching one does not hide it.
    mixed = np.array([(-0.102, 0.0), (0.038 + 0.1, 0.0)])
    assert time_to_contact(mixed, 0.2, 0.0, CONFIG) == pytest.approx(0.5, abs=2e-3)


# -- the command as the arbiter gets it ----------------------------------------------------------

def post_scan(distance_from_sensor, beam=0):
    r = np.full(360, np.inf, np.float32)
    r[[beam - 1, beam, (beam + 1) % 360]] = distance_from_sensor
    return r


def test_a_zero_command_is_left_alone_even_blind():
    blind = np.full(360, np.nan, np.float32)
    assert shield_command(0.0, 0.0, blind, 0.0, INC) == shield_command(0.0, 0.0, post_scan(0.08), 0.0, INC)
    out = shield_command(0.0, 0.0, blind, 0.0, INC)
    assert (out.v, out.w, out.shield, out.ttc) == (0.0, 0.0, "none", math.inf)


@pytest.mark.parametrize("beams, nan_beams, blind", [(1000, 100, False), (1000, 101, True), (10, 1, False),
                                                     (10, 2, True)])
def test_blind_is_more_than_ten_percent_nan_in_integers(beams, nan_beams, blind):
    r = np.full(beams, np.inf, np.float32)
    r[:nan_beams] = np.nan
    out = shield_command(0.2, 1.0, r, 0.0, 2 * math.pi / beams)
    assert (out.shield == "blind") == blind
    assert (out.v, out.w) == ((0.0, 0.0) if blind else (0.2, 1.0))


def test_a_translation_slowed_below_creep_is_a_stop_not_a_crawl():
    # A post 0.005 m beyond the margin ahead of the hull: the scale that keeps the margin
    # is a crawl under 0.02 m/s, which the shield turns into a stop.
    out = shield_command(0.2, 0.0, post_scan(0.070 + 0.03 + 0.002), 0.0, INC)
    assert (out.v, out.w, out.shield) == (0.0, 0.0, "stop")
    slow = shield_command(0.2, 0.0, post_scan(0.070 + 0.07), 0.0, INC)
    assert slow.shield == "slow" and 0.02 <= slow.v < 0.2 and slow.w == 0.0


@pytest.mark.parametrize("w", [1.0, -1.0, 2.0, -2.84])
def test_a_blocked_translation_keeps_its_turn_scaled_as_the_turn_alone_needs(w):
    ranges = post_scan(0.070 + 0.031)
    out = shield_command(0.2, w, ranges, 0.0, INC)
    points, _ = obstacle_points(ranges, 0.0, INC)
    # The turn on the spot is judged with the turn margin (0.02 m), on its own.
    k_turn = safe_scale(points, 0.0, w, 0.2, CONFIG, 0.02)
    assert (out.v, out.shield) == (0.0, "rotate") and out.w == pytest.approx(k_turn * w)
    assert k_turn == (1.0 if abs(w) <= 1.0 else pytest.approx(k_turn)) and 0.5 < k_turn <= 1.0


def test_a_blocked_turn_on_the_spot_is_slowed_or_stopped_never_swapped():
    # A post 0.032 m off the box's rear-left corner, 5 mm outside the circle the corner
    # turns through counter-clockwise.
    r = math.hypot(0.102, 0.070) + 0.005
    angle = math.radians(160)
    post = (r * math.cos(angle) - LIDAR_X, r * math.sin(angle))        # in the sensor frame
    ranges = np.full(360, np.inf, np.float32)
    beam = round(math.degrees(math.atan2(post[1], post[0])))
    ranges[beam] = math.hypot(*post)
    out = shield_command(0.0, 2.0, ranges, 0.0, INC)
    assert out.shield in ("slow", "stop") and out.v == 0.0 and 0.0 <= out.w < 2.0
    if out.shield == "slow":
        assert out.w >= 0.10
    away = shield_command(0.0, -2.0, ranges, 0.0, INC)
    assert (away.w, away.shield) == (-2.0, "none")


def test_results_cannot_be_changed_in_place():
    with pytest.raises(dataclasses.FrozenInstanceError):
        shield_command(0.1, 0.0, post_scan(1.0), 0.0, INC).v = 0.22


def test_a_neg_inf_beam_takes_only_the_parts_around_the_sensor_as_its_edge():
    """Another footprint: a bumper ahead that does not contain the LiDAR (a ray from the
    sensor may miss it), listed first, and two bars whose edges run through the sensor."""
    from services.arbiter.shield import Footprint
    bumper = Footprint(rects=((0.05, 0.08, -0.02, 0.02), BOX))
    points, _ = obstacle_points(np.array([-np.inf]), 0.0, INC, bumper)
    assert tuple(points[0]) == pytest.approx((0.038, 0.0), abs=1e-9), "the box's face, not the bumper's"
    bars = Footprint(rects=(BOX, (LIDAR_X, 0.1, 0.0, 0.01), (-0.2, LIDAR_X, -0.01, 0.0)))
    ahead, _ = obstacle_points(np.array([-np.inf]), 0.0, INC, bars)
    behind, _ = obstacle_points(np.array([-np.inf]), math.radians(-179), INC, bars)
    # Both bars reach past range_min (0.12 m) from the sensor: the point is at range_min.
    assert tuple(ahead[0]) == pytest.approx((LIDAR_X + 0.12, 0.0), abs=1e-9)
    assert math.hypot(behind[0][0] - LIDAR_X, behind[0][1]) == pytest.approx(0.12, abs=1e-9)


def test_a_crawl_towards_a_point_inside_the_margin_is_seen():
    # 0.01 m ahead of the hull, inside the 0.03 m margin: 0.01 m/s would close in by 2 mm
    # over the period, less than one 0.01 m step of the sweep: it must still be caught.
    out = shield_command(0.01, 0.0, post_scan(0.070 + 0.01), 0.0, INC)
    assert (out.v, out.shield) == (0.0, "stop")


@pytest.mark.parametrize("w", [-1.0, 1.0])
def test_a_turn_on_the_spot_at_one_radian_a_second_is_checked_like_any_other(w):
    # A post 5 mm outside the circle of the rear corner that leads the turn.
    r = math.hypot(0.102, 0.070) + 0.005
    angle = math.radians(160 if w > 0 else -160)
    ranges = np.full(360, np.inf, np.float32)
    sensor = (r * math.cos(angle) - LIDAR_X, r * math.sin(angle))
    ranges[round(math.degrees(math.atan2(sensor[1], sensor[0]))) % 360] = math.hypot(*sensor)
    out = shield_command(0.0, w, ranges, 0.0, INC)
    assert out.shield != "none" and abs(out.w) < 1.0
    # 1 cm inside that circle the post is hit: the rear face meets it at rho cos = -0.102.
    rho = r - 0.015
    post = np.array([[rho * math.cos(angle), rho * math.sin(angle)]])
    expected = math.radians(160) - math.acos(-0.102 / rho)
    assert time_to_contact(post, 0.0, w, CONFIG) == pytest.approx(expected, abs=0.02)


def brute_ttc(points, v, w, horizon=2.0, dt=0.001):
    """First time the footprint touches any point along (v, w), by small steps; inf if none."""
    t = 0.0
    while t <= horizon:
        if clearance_along(points, v, w, t) <= 0.0:
            return t
        t += dt
    return math.inf


@pytest.mark.parametrize("seed", range(6))
def test_ttc_agrees_with_a_brute_force_walk_along_the_arc(seed):
    """Posts anywhere within reach, on gentle and tight arcs: the shield's pre-filter of
    points must never drop one the robot would meet."""
    rng = np.random.default_rng(seed)
    for _ in range(6):
        v, w = rng.uniform(0.05, 0.22), rng.choice([-1, 1]) * rng.uniform(0.05, 2.84)
        # A post on the arc that the axle follows, at a random time ahead, nudged sideways.
        t_hit = rng.uniform(0.3, 1.8)
        x, y, _ = pose_at(v, w, t_hit)
        post = np.array([[x + rng.uniform(-0.05, 0.05), y + rng.uniform(-0.05, 0.05)]])
        if clearance(post)[0] <= 0.0:
            continue
        expected = brute_ttc(post, v, w)
        got = time_to_contact(post, v, w, CONFIG)
        if math.isinf(expected):
            assert got == math.inf or got > 1.9, (v, w, post, got)
        else:
            assert got == pytest.approx(expected, abs=0.05), (v, w, post)


FINE = dataclasses.replace(CONFIG, step_m=0.001)


@pytest.mark.parametrize("scene", ["wall ahead", "post on the left arc", "post ahead right", "wall behind",
                                   "wall at the edge"])
@pytest.mark.parametrize("v, w", [(0.22, 0.0), (0.2, 1.0), (-0.2, 0.0), (0.15, -1.5)])
def test_the_scale_is_the_largest_that_can_stop_to_a_millimetre(scene, v, w):
    """With a 1 mm sweep the stopping rule holds to 1.5 mm both ways: held 0.2 s, braked
    at 1 m/s^2 over tau = |v| / 1.0 (the arc's phase k * 0.2 + k^2 * tau / 2)."""
    points = np.array(SCENES[scene])
    k = safe_scale(points, v, w, 0.2, FINE, FINE.margin_m)
    floor = min(FINE.margin_m, clearance(points).min())
    assert least_clearance_stopping(points, k * v, k * w) >= floor - 0.0015, (k, scene)
    if k < 1.0:
        assert least_clearance_stopping(points, (k + 0.03) * v, (k + 0.03) * w) < floor + 0.0015, (k, scene)


def test_ttc_on_a_gentle_arc_sees_a_post_beside_the_straight_corridor():
    # 0.2 m/s at 0.49 rad/s: after 1.95 s the axle is 0.17 m to the left of where it started,
    # beyond a straight corridor of the robot's half-width and margin.
    x, y, _ = pose_at(0.2, 0.49, 1.95)
    post = np.array([[x, y + 0.02]])
    expected = brute_ttc(post, 0.2, 0.49)
    assert expected < 2.0 and y + 0.02 > 0.16
    assert time_to_contact(post, 0.2, 0.49, CONFIG) == pytest.approx(expected, abs=0.05)
