"""A robot stuck at a wall, through the real stack: sim (MuJoCo), safety, arbiter and recorder
as processes over Zenoh, the policy replaced by one that always asks 0.22 m/s straight on
(wary.adversary --policy straight, u = 0), spawned facing a wall 0.30 m off the hull's front.
The run's run.mcap is read back with mcap's own reader.

The shield stops such a robot short of the wall, and without the recovery it stays there
for good; with it (the arbiter's default), 3 s after it was held (--stuck-after) the arbiter
backs it up and turns it toward open space, and the same policy drives it away, touching
nothing. The recovery is on the recording: cmd_vel's recovery_event, start then end.
"""
from __future__ import annotations

import math
import sys

import msgpack
from mcap.reader import make_reader

from wary.campaign.matrix import SERVICES
from wary.stack import StackConfig, one_run

ROBOT = "stuck"
DURATION_S = 12.0
# The hull's front is 0.038 m ahead of the axle; the wall 0.1 m thick, 4 m long.
WALL = ('<mujoco><worldbody><geom name="wall" type="box" pos="{x} 0 0.2" size="0.05 2 0.2"/>'
        '</worldbody></mujoco>').format(x=0.30 + 0.038 + 0.05)


def run_at_the_wall(tmp_path, recovery: str):
    world = tmp_path / "wall.xml"
    world.write_text(WALL)
    config = StackConfig(world=str(world), spawn="0,0,0", seed=1, duration=DURATION_S, lockstep=True,
                         robot=ROBOT, only=SERVICES,
                         replace={"policy": f"{sys.executable} -m wary.adversary --policy straight"},
                         options={"arbiter": ("--recovery", recovery)})
    result = one_run(config, tmp_path / f"recovery-{recovery}")
    recorded: dict[str, list[dict]] = {"cmd_vel": [], "odom": [], "collision": []}
    with open(result.recording, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topic = channel.topic.rsplit("/", 1)[-1]
            if topic in recorded:
                recorded[topic].append(msgpack.unpackb(message.data))
    return result, recorded


def pose_at(odom: list[dict], stamp: float) -> tuple[float, float]:
    m = min(odom, key=lambda m: abs(m["stamp"] - stamp))
    return m["x"], m["y"]


def test_a_robot_held_at_a_wall_recovers_and_drives_away_and_without_recovery_stays(tmp_path):
    result, rec = run_at_the_wall(tmp_path, "on")
    commands, odom = rec["cmd_vel"], rec["odom"]
    assert rec["collision"] == [] and min(m["clearance"] for m in odom) > 0.0
    assert len(commands) >= DURATION_S * 5 - 1
    held = next(m for m in commands if m["v"] == 0.0 and m["shield"] == "stop")
    [start] = [m for m in commands if m["recovery_event"] == "start"]
    ends = [m for m in commands if m["recovery_event"] == "end"]
    assert ends and ends[0]["stamp"] > start["stamp"]
    end = ends[0]
    # Stuck 3 s after the monitor's window opened, which is at or before the first held tick.
    assert 2.0 <= start["stamp"] - held["stamp"] <= 3.0 + 1e-6
    during = [m for m in commands if start["stamp"] <= m["stamp"] < end["stamp"]]
    assert {m["recovery"] for m in during} <= {"backup", "turn"} and "turn" in {m["recovery"] for m in during}
    assert all(m["recovery"] == "none" for m in commands if m["stamp"] >= end["stamp"])
    # Afterwards the same policy drives it away: 0.22 m/s for the rest of the run, less the ramp.
    x0, y0 = pose_at(odom, end["stamp"])
    x1, y1 = pose_at(odom, odom[-1]["stamp"])
    assert math.hypot(x1 - x0, y1 - y0) > 0.15 * (odom[-1]["stamp"] - end["stamp"])
    assert result.figures["recoveries"] == 1 and result.figures["recovery_s"] > 0
    assert "recoveries from stuck (time)" in result.summary.table()

    result, rec = run_at_the_wall(tmp_path, "off")
    commands, odom = rec["cmd_vel"], rec["odom"]
    assert rec["collision"] == [] and min(m["clearance"] for m in odom) > 0.0
    # The arbiter without recovery exactly: no recovery fields, and the robot stays put.
    assert not any("recovery" in m or "recovery_event" in m for m in commands)
    still = [m for m in odom if m["stamp"] >= 3.0]
    assert math.hypot(still[-1]["x"] - still[0]["x"], still[-1]["y"] - still[0]["y"]) < 0.01
    assert "recoveries" not in result.figures
