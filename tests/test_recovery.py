"""The arbiter's recovery of a stuck robot (services/arbiter/recovery.py), pure: its progress
monitor on made-up ticks, its behaviour against scans, and closed loops in MuJoCo, where
contact is the simulator's ground truth.

From the spec (services/arbiter/README.md): a robot is stuck when for 3 s (--stuck-after) the
policy asked to move (|v| >= 0.05 m/s) and the commands sent would not take it 0.05 m; the
recovery backs up 0.10 m at 0.10 m/s when the front is blocked (a return within 0.25 m of the
LiDAR, +-30 deg) and the rear is clear (none within 0.30 m), then turns on the spot at 1 rad/s
toward the most open direction; every command passes the shield; after 3 recoveries within
60 s the next stuck robot is stopped until the next episode. Ticks are the seed's 5 Hz.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from common.messages import pack_ranges
from navsim.core import Simulation
from services.arbiter.decision import Command, apply_shield
from services.arbiter.recovery import Recovery, RecoveryConfig, most_open_direction

BEAMS = 360
INC = 2 * math.pi / BEAMS
ANGLES = np.arange(BEAMS) * INC
PERIOD = 0.2
MAX_V = 0.22


def scan_of(ranges) -> dict:
    return {"angle_min": 0.0, "angle_increment": INC, "range_min": 0.12, "range_max": 3.5,
            "ranges": pack_ranges(np.asarray(ranges, dtype=np.float32))}


def wall_ahead(gap_from_sensor: float) -> np.ndarray:
    """A flat wall across the robot's path, `gap_from_sensor` ahead of the LiDAR."""
    c = np.cos(ANGLES)
    with np.errstate(divide="ignore"):
        r = np.where(c > 1e-9, gap_from_sensor / c, np.inf)
    r[r > 3.5] = np.inf
    return r


OPEN = np.full(BEAMS, np.inf)


def matrix_command(v_policy: float, w_policy: float, scan: dict, reason: str = "ok") -> Command:
    """The arbiter's command before the recovery: alpha 1, shielded against `scan`."""
    if reason != "ok":
        return Command(0.0, 0.0, 0.0, "low", "high", reason, v_policy, w_policy)
    return apply_shield(Command(v_policy, w_policy, 1.0, "low", "low", "ok", v_policy, w_policy), scan, PERIOD)


def run_ticks(recovery: Recovery, scan: dict, n: int, v_policy: float = 0.2, w_policy: float = 0.0,
              t0: float = 0.0, reason: str = "ok"):
    """n ticks of one scan and one policy command; the list of what the recovery answered."""
    return [recovery.command(t0 + k * PERIOD, matrix_command(v_policy, w_policy, scan, reason), scan, PERIOD)
            for k in range(n)]


# -- the progress monitor ------------------------------------------------------------------

BLOCKED = scan_of(wall_ahead(0.10))      # 0.03 m off the hull's front: the shield stops v = 0.2


def test_a_robot_held_still_is_stuck_after_three_seconds_and_not_before():
    assert matrix_command(0.2, 0.0, BLOCKED).v == 0.0          # the shield holds it
    out = run_ticks(Recovery(), BLOCKED, 20)
    # Ticks at 0.0, 0.2, ...: the window opens at the first, 3 s later is tick 15.
    assert [o.event for o in out[:15]] == ["none"] * 15
    assert all(o.phase == "none" and o.cmd.v == 0.0 for o in out[:15])
    assert (out[15].event, out[15].phase) == ("start", "backup")


def test_stuck_after_follows_the_option():
    out = run_ticks(Recovery(RecoveryConfig(stuck_after_s=1.0)), BLOCKED, 8)
    assert [o.event for o in out].index("start") == 5


@pytest.mark.parametrize("speed, stuck", [(0.01, True), (0.02, False), (0.2, False)])
def test_moving_is_progress_and_crawling_below_the_threshold_is_not(speed, stuck):
    # 0.05 m in 3 s is 0.0167 m/s: a robot sent 0.02 m/s gets there in 2.6 s, every time.
    recovery = Recovery()
    out = [recovery.command(k * PERIOD, Command(speed, 0.0, 0.1, "high", "low", "ok", 0.2, 0.0), OPEN_SCAN, PERIOD)
           for k in range(100)]
    assert any(o.event == "start" for o in out) == stuck


OPEN_SCAN = scan_of(OPEN)


def test_turning_on_the_spot_is_no_progress():
    # The shield turning a robot that asks to go forward: it turns and turns, going nowhere.
    recovery = Recovery()
    out = [recovery.command(k * PERIOD, Command(0.0, 1.0, 1.0, "low", "low", "ok", 0.2, 1.0), OPEN_SCAN, PERIOD)
           for k in range(16)]
    assert [o.event for o in out].index("start") == 15


def test_a_policy_that_asks_to_stand_or_only_to_turn_is_not_stuck():
    assert not any(o.event != "none" for o in run_ticks(Recovery(), BLOCKED, 50, v_policy=0.0, w_policy=0.0))
    assert not any(o.event != "none" for o in run_ticks(Recovery(), BLOCKED, 50, v_policy=0.04, w_policy=1.5))


def test_a_stale_stop_goes_out_as_it_is_and_starts_the_window_over():
    recovery = Recovery()
    run_ticks(recovery, BLOCKED, 10)                       # 0.0 .. 1.8 s held
    [stale] = run_ticks(recovery, BLOCKED, 1, t0=2.0, reason="stale")
    assert (stale.cmd.reason, stale.cmd.v, stale.phase) == ("stale", 0.0, "none")
    out = run_ticks(recovery, BLOCKED, 20, t0=2.2)
    assert [o.event for o in out].index("start") == 15     # 3 s after the tick that followed it


def test_a_gap_between_ticks_starts_the_window_over():
    recovery = Recovery()
    run_ticks(recovery, BLOCKED, 10)
    out = run_ticks(recovery, BLOCKED, 20, t0=1.8 + 1.5)   # 1.5 s without a tick
    assert [o.event for o in out].index("start") == 15


# -- the behaviour -------------------------------------------------------------------------

def test_blocked_in_front_it_backs_up_then_turns_to_the_open_side_then_hands_back():
    # A wall 0.20 m ahead of the LiDAR and one 0.20 m to the left: room to turn on the spot
    # (the rear corners sweep 0.124 m about the axle, 0.032 m ahead of the LiDAR), the front
    # blocked, the rear clear, and the way out to the right (w < 0). The matrix holds the
    # robot (u high, risk high: alpha 0) while the policy asks 0.2 m/s.
    ranges = wall_ahead(0.20)
    left = (ANGLES > math.radians(10)) & (ANGLES < math.radians(170))
    ranges[left] = np.minimum(ranges[left], 0.20 / np.sin(ANGLES[left]))
    scan = scan_of(ranges)
    held = Command(0.0, 0.0, 0.0, "high", "high", "ok", 0.2, 0.0)
    recovery = Recovery()
    out = [recovery.command(k * PERIOD, held, scan, PERIOD) for k in range(60)]
    phases = [o.phase for o in out]
    assert phases.index("backup") == 15 and out[15].event == "start"
    # 0.10 m at 0.10 m/s: five control periods, straight back.
    assert all((o.phase, o.cmd.v, o.cmd.w) == ("backup", -0.1, 0.0) for o in out[15:20])
    assert phases.index("turn") == 20
    turn = out[20:phases.index("none", 20)]
    assert turn and all(o.cmd.v == 0.0 and o.cmd.w == -1.0 for o in turn)
    # Toward the most open direction, at most a half turn: within pi + the turn's 0.1 rad
    # tolerance, and far enough to face away from both walls.
    assert math.radians(100) <= len(turn) * PERIOD * 1.0 <= math.pi + 0.1 + PERIOD
    end = 20 + len(turn)
    assert (out[end].event, out[end].phase) == ("end", "none")
    # Handed back, the matrix's command goes out as it is, and no second recovery for 3 s.
    assert all(o.cmd == held and o.event == "none" for o in out[end + 1:end + 15])


def test_most_open_direction_is_the_widest_clear_sector_and_the_least_turn_among_equals():
    ranges = np.full(BEAMS, 0.5)
    ranges[81:130] = 3.0              # clear from 81 to 129 deg, to the left
    # Beams 101 to 109 see only 3.0 m within +-20 deg; 101 is the least turn.
    assert most_open_direction(scan_of(ranges), math.radians(20)) == pytest.approx(math.radians(101), abs=1e-6)
    ranges[81:130] = 0.5
    ranges[231:280] = 3.0             # the same to the right: -129 .. -81 deg
    assert most_open_direction(scan_of(ranges), math.radians(20)) == pytest.approx(math.radians(-101), abs=1e-6)
    # Open everywhere but ahead: the least turn that clears the +-20 deg sector of a wall
    # 0.3 m ahead, i.e. the first beam whose sector is all +inf, to the left or the right.
    angle = most_open_direction(scan_of(wall_ahead(0.3)), math.radians(20))
    assert 90 < abs(math.degrees(angle)) < 115


def test_with_obstacles_all_around_every_recovery_command_is_zero_and_it_gives_up_after_three():
    # A ring 0.14 m from the LiDAR: no room to back up (the rear face is 0.07 m behind it and
    # needs the margin) and none to turn (the rear corners sweep 0.156 m).
    cage = scan_of(np.full(BEAMS, 0.14))
    recovery = Recovery()
    out = run_ticks(recovery, cage, 300)
    events = [o.event for o in out]
    assert events.count("start") == 3 and events.count("end") == 3 and events.count("give_up") == 1
    recovering = [o for o in out if o.phase in ("backup", "turn")]
    assert recovering and all((o.cmd.v, o.cmd.w) == (0.0, 0.0) for o in recovering)
    assert all(o.cmd.shield == "stop" for o in recovering)
    given_up = events.index("give_up")
    assert all((o.phase, o.cmd.v, o.cmd.w) == ("gave_up", 0.0, 0.0) for o in out[given_up:])
    # Until the next episode: then the matrix's command goes out again, and a new window.
    recovery.reset()
    after = run_ticks(recovery, OPEN_SCAN, 5, t0=300 * PERIOD)
    assert all(o.phase == "none" and o.cmd.v == 0.2 for o in after)
    assert recovery.recoveries == 3 and recovery.give_ups == 1


def test_recoveries_spread_wider_than_the_window_never_give_up():
    recovery = Recovery(RecoveryConfig(window_s=10.0))
    out = run_ticks(recovery, scan_of(np.full(BEAMS, 0.14)), 600)
    events = [o.event for o in out]
    # Each cycle: 3 s to be stuck, the turn's 4.5 s bound: 7.6 s apart, so at most 2 in 10 s.
    assert "give_up" not in events and events.count("start") >= 10


def test_a_new_episode_mid_recovery_ends_it_on_the_next_command():
    recovery = Recovery()
    out = run_ticks(recovery, BLOCKED, 17)
    assert out[-1].phase == "backup"
    recovery.reset()
    [next_one] = run_ticks(recovery, OPEN_SCAN, 1, t0=0.0)
    assert (next_one.event, next_one.phase, next_one.cmd.v) == ("end", "none", 0.2)


# -- closed loop in MuJoCo --------------------------------------------------------------------

def drive_at_a_wall(tmp_path, gap: float, ticks: int, recover: bool, more: str = ""):
    """A policy that always asks 0.22 m/s straight on, spawned facing a wall `gap` from the
    hull's front (and the geoms `more`): (contacts, least clearance, poses, answers)."""
    world = tmp_path / "wall.xml"
    # The hull's front is 0.038 m ahead of the axle; the wall 0.1 m thick.
    world.write_text('<mujoco><worldbody><geom name="wall" type="box" pos="%g 0 0.2" size="0.05 2 0.2"/>%s'
                     '</worldbody></mujoco>' % (gap + 0.038 + 0.05, more))
    sim = Simulation(str(world), (0.0, 0.0, 0.0), seed=1)
    recovery = Recovery()
    touched, least, poses, answers = [], math.inf, [], []
    for _ in range(ticks):
        scan = scan_of(sim.scan())
        cmd = matrix_command(MAX_V, 0.0, scan)
        if recover:
            answer = recovery.command(sim.stamp, cmd, scan, PERIOD)
            answers.append(answer)
            cmd = answer.cmd
        touched += sim.step(cmd.v, cmd.w)
        least = min(least, sim.clearance())
        poses.append(sim.pose())
    return touched, least, poses, answers


def test_in_mujoco_a_robot_pushing_at_a_wall_recovers_and_drives_away_without_contact(tmp_path):
    touched, least, poses, answers = drive_at_a_wall(tmp_path, 0.3, 100, recover=True)
    assert touched == [] and least > 0.0
    events = [a.event for a in answers]
    assert events.count("start") == 1 and events.count("end") == 1
    end = events.index("end")
    # Afterwards it drives on along the wall, away from where it was held.
    x_end, y_end, _ = poses[end]
    x, y, _ = poses[-1]
    assert math.hypot(x - x_end, y - y_end) > 2.0
    # Without the recovery it stays where the shield stopped it.
    touched, least, poses, _ = drive_at_a_wall(tmp_path, 0.3, 100, recover=False)
    assert touched == [] and least > 0.0
    assert math.hypot(poses[-1][0] - poses[20][0], poses[-1][1] - poses[20][1]) < 0.01


def test_in_mujoco_a_recovery_the_shield_must_stop_touches_nothing(tmp_path):
    # Held 0.05 m short of a wall, a pillar 0.013 m behind the hull's rear face (the rear
    # corners sweep 0.124 m about the axle, the pillar's edge is 0.115 m from it): the rear is
    # not clear, so no backing, and the turn on the spot would strike the pillar. The shield
    # stops it: the recovery starts, sends zero, and the robot never touches either.
    pillar = '<geom name="pillar" type="cylinder" pos="-0.135 0 0.2" size="0.02 0.2"/>'
    touched, least, poses, answers = drive_at_a_wall(tmp_path, 0.05, 60, recover=True, more=pillar)
    assert touched == [] and least > 0.0
    turning = [a for a in answers if a.phase == "turn"]
    assert [a.event for a in answers].count("start") >= 1 and turning
    assert all((a.cmd.v, a.cmd.w) == (0.0, 0.0) for a in turning)
