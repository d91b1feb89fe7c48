"""Several runs in one fleet stack (wary/stack/fleet.py): the real services as processes (one
--fleet sim, policy, safety and arbiter, a recorder per run) over real Zenoh, each run's
run.mcap read back with mcap's own reader. A run's trajectory, commands, u and figures are
bit for bit those of the same run in a stack of its own (issue 16's rule for several robots
per process)."""
from __future__ import annotations

import json

import msgpack
import pytest
from mcap.reader import make_reader

from wary.campaign.matrix import SERVICES
from wary.stack import LaunchError, StackConfig, one_run
from wary.stack.fleet import fleet_run

# Two worlds, two seeds, two lengths: the fleet's robots have nothing in common but the model.
CONFIGS = [StackConfig(world="turtlebot3_world", spawn="-1.5,0.5,0.3", seed=1, duration=4.0, lockstep=True,
                       only=SERVICES),
           StackConfig(world="house", seed=2, duration=3.0, lockstep=True, only=SERVICES)]
# Per topic, what a message says about the run (its seq, the robot's pose, the command, u).
FIELDS = {"odom": ("seq", "x", "y", "yaw", "v", "w", "clearance"),
          "cmd_vel": ("seq", "v", "w", "alpha", "unc_level", "risk_level", "reason"),
          "policy": ("seq", "v", "w", "sigma_v", "sigma_w", "u"),
          "risk": ("seq", "risk", "level")}


def recorded(mcap_path) -> dict[str, list[tuple]]:
    """Each FIELDS topic's messages in the recording, by topic name (whatever the robot)."""
    out = {topic: [] for topic in FIELDS}
    with open(mcap_path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            topic = channel.topic.rsplit("/", 1)[-1]
            if topic in out:
                msg = msgpack.unpackb(message.data)
                out[topic].append(tuple(msg[k] for k in FIELDS[topic]))
    return out


def test_each_run_of_a_fleet_is_the_run_of_a_stack_of_its_own(tmp_path):
    fleet = fleet_run(CONFIGS, [tmp_path / "f0", tmp_path / "f1"], tmp_path / "fleet")
    assert all(r.ok for r in fleet), [(r.failure, r.exit_codes) for r in fleet]
    # One sim, one policy, safety and arbiter for both; a recorder each.
    assert set(fleet[0].exit_codes) == {"sim", "policy", "safety", "arbiter", "recorder.tb3_0", "recorder.tb3_1"}
    for config, mine in zip(CONFIGS, fleet):
        alone = one_run(config, tmp_path / f"alone-{config.seed}")
        ticks = round(config.duration * 5)                   # 5 Hz: scans 0 .. ticks
        # The last scan's answers are not waited for (the sim has ended): they may or may
        # not be in a recording, fleet or not; every other tick's must be, and the same.
        a, b = ({topic: [m for m in msgs if m[0] < ticks or topic == "odom"] for topic, msgs in recorded(r).items()}
                for r in (mine.recording, alone.recording))
        assert [m[0] for m in a["odom"]] == list(range(ticks + 1))
        assert [m[0] for m in a["cmd_vel"]] == list(range(ticks)) == [m[0] for m in a["policy"]]
        assert a == b, config.world
        figures = {k: v for k, v in mine.figures.items() if k != "real_time_factor"}
        assert figures == {k: v for k, v in alone.figures.items() if k != "real_time_factor"}
        assert figures["collisions"] == 0 and figures["distance_m"] > 0.1
    assert recorded(fleet[0].recording)["odom"] != recorded(fleet[1].recording)["odom"]
    # Where the fleet's CPU went (cpu.json, for `wary bench`): every process of the fleet, the
    # robot-ticks of both runs (5 Hz: 21 and 16 odometry messages), and the sim, started
    # once the others were ready, with no start-up before the mark.
    cpu = json.loads((tmp_path / "fleet" / "cpu.json").read_text())
    assert cpu["robot_ticks"] == 21 + 16 and cpu["launcher_s"] > 0
    assert set(cpu["start_up_s"]) == set(cpu["ticking_s"]) == set(cpu["teardown_s"]) == set(fleet[0].exit_codes)
    assert cpu["start_up_s"]["sim"] == 0 and cpu["start_up_s"]["policy"] > 0
    assert all(cpu["ticking_s"][s] > 0 for s in ("sim", "policy"))
    assert all(v >= 0 for part in ("start_up_s", "ticking_s", "teardown_s") for v in cpu[part].values())


def test_a_fleet_refuses_what_it_cannot_share_before_starting_anything(tmp_path):
    with pytest.raises(LaunchError, match="only world, spawn, seed and duration may differ"):
        fleet_run([CONFIGS[0], StackConfig(**{**vars(CONFIGS[1]), "mode": "passthrough"})],
                  [tmp_path / "a", tmp_path / "b"], tmp_path / "fleet")
    with pytest.raises(LaunchError, match="lockstep only"):
        fleet_run([StackConfig(duration=3.0, only=SERVICES)], [tmp_path / "a"], tmp_path / "fleet")
    with pytest.raises(LaunchError, match="cannot share a stack with replace"):
        fleet_run([StackConfig(duration=3.0, lockstep=True, only=SERVICES,
                               replace={"policy": "python -m wary.adversary --policy straight"})],
                  [tmp_path / "a"], tmp_path / "fleet")
    with pytest.raises(LaunchError, match="expert has no fleet mode"):
        fleet_run([StackConfig(duration=3.0, lockstep=True, only=SERVICES + ("expert",))], [tmp_path / "a"],
                  tmp_path / "fleet")
    assert not (tmp_path / "fleet").exists() and not (tmp_path / "a").exists()
