"""The sim service over real Zenoh, as another service sees it."""
from __future__ import annotations

import json
import math
import subprocess
import sys
import time

import msgpack
import pytest

from common.messages import EPISODE, ODOM, SCAN, scan_ranges
from tests.conftest import ROOT, take

GARBAGE = [b"\xc1", b"not msgpack", msgpack.packb([1, 2]), msgpack.packb({"seq": "x"}),
           msgpack.packb({"seq": 0, "stamp": 0.0, "v": math.inf, "w": 0.0})]


def cmd_vel(seq, stamp, v, w=0.0):
    return {"seq": seq, "stamp": stamp, "v": v, "w": w, "alpha": 1.0, "unc_level": "low",
            "risk_level": "low", "reason": "ok", "v_policy": v, "w_policy": w}


def status(bus, robot, want=lambda st: True, timeout=10.0):
    """The sim's status once `want` holds of it (or the last one seen)."""
    end, st = time.time() + timeout, None
    while time.time() < end:
        st = bus.query(f"nav/{robot}/sim/status")
        if st is not None and want(st):
            return st
        time.sleep(0.1)
    return st


def test_lockstep_handshake_rejects_garbage_and_exits_0_on_sigterm(bus, robot, start_service):
    scans, odom = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/odom")
    episodes = bus.listen(f"nav/{robot}/episode")
    svc = start_service("sim", "--world", "turtlebot3_world", "--lockstep", "--deadline", "30",
                        "--spawn=-1.5,0,0", "--seed", "4")
    s0 = take(scans, timeout=60)
    assert s0 is not None, svc.output()
    SCAN.validate(s0)
    assert math.isclose(scan_ranges(s0)[0], 0.28, abs_tol=0.04)
    o0 = take(odom, lambda m: m["seq"] == s0["seq"])
    ODOM.validate(o0)
    assert (round(o0["x"], 3), round(o0["y"], 3)) == (-1.5, 0.0)
    start = take(episodes, lambda m: m["event"] == "start")
    EPISODE.validate(start)
    assert (start["world"], start["seed"]) == ("turtlebot3_world", 4)

    for junk in GARBAGE:
        bus.put(f"nav/{robot}/cmd_vel", junk)
    # A valid command for another seq is ignored, not applied; then the real one steps.
    bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s0["seq"] + 7, 9.9, 0.2))
    st = status(bus, robot, lambda st: st["rejected"] >= len(GARBAGE) and st["ignored"] >= 1)
    assert st["rejected"] == len(GARBAGE) and st["ignored"] == 1 and st["last_seq"] == s0["seq"], st
    assert take(scans, timeout=0.3) is None, "no step without the command for this seq"
    bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s0["seq"], s0["stamp"], -0.1))
    s1 = take(scans, timeout=10)
    assert s1["seq"] == s0["seq"] + 1 and math.isclose(s1["stamp"], s0["stamp"] + 0.2)
    o1 = take(odom, lambda m: m["seq"] == s1["seq"])
    assert o1["x"] < -1.5, "the -0.1 m/s command moved it back"

    assert svc.stop() == 0
    end = take(episodes, lambda m: m["event"] == "end")
    assert end is not None and end["reason"] == "shutdown"


def test_duration_ends_the_episode_and_exits_0(bus, robot, start_service):
    scans, episodes = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/episode")
    svc = start_service("sim", "--world", "empty", "--lockstep", "--deadline", "0.01",
                        "--duration", "1", "--seed", "2")
    end = take(episodes, lambda m: m["event"] == "end", timeout=60)
    assert end is not None, svc.output()
    assert (end["reason"], end["world"], end["seed"]) == ("duration", "empty", 2)
    assert math.isclose(end["stamp"], 1.0)
    assert svc.proc.wait(timeout=10) == 0
    seqs = []
    while (m := take(scans, timeout=0.2)) is not None:
        seqs.append(m["seq"])
    assert seqs == list(range(6)), "scans at 0.0, 0.2, ... 1.0 s"


@pytest.mark.parametrize("fleet", [False, True], ids=["alone", "fleet"])
def test_lockstep_waits_for_its_last_scans_command_before_the_episode_ends(bus, robot, start_service, tmp_path,
                                                                            fleet):
    """A stack stops its services once the sim has exited, so a sim that exited on its last
    scan left that scan's command to a race: a busy machine's `wary collect` recorded 15
    labelled samples of 16. The contract's lockstep (publish scan N, wait for command N) holds
    for the last scan too; then the end event, then exit 0."""
    scans, episodes = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/episode")
    if fleet:
        fleet_file = tmp_path / "fleet.json"
        fleet_file.write_text(json.dumps([{"robot": robot, "world": "empty", "spawn": None, "seed": 0,
                                           "duration": 0.4}]))
        svc = start_service("sim", "--fleet", str(fleet_file), "--lockstep", "--deadline", "30",
                            robot=f"{robot}fleet")
    else:
        svc = start_service("sim", "--world", "empty", "--lockstep", "--deadline", "30", "--duration", "0.4")
    for seq in range(3):                        # scans at 0.0, 0.2 and 0.4 s: the last is seq 2
        s = take(scans, timeout=60)
        assert s is not None and s["seq"] == seq, svc.output()
        if seq < 2:
            bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s["seq"], s["stamp"], 0.1))
    assert take(episodes, lambda m: m["event"] == "end", timeout=1.0) is None, "ended without the last command"
    assert svc.proc.poll() is None
    bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s["seq"], s["stamp"], 0.1))
    end = take(episodes, lambda m: m["event"] == "end", timeout=10)
    assert end is not None and end["reason"] == "duration" and math.isclose(end["stamp"], 0.4), svc.output()
    assert svc.proc.wait(timeout=10) == 0
    assert take(scans, timeout=0.2) is None, "no step after the last scan"


def test_wall_clock_mode_applies_expert_commands_then_times_out(bus, robot, start_service):
    scans, odom = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/odom")
    svc = start_service("sim", "--world", "empty", "--drive", "expert", "--cmd-timeout", "0.5")
    first = take(scans, timeout=60)
    assert first is not None, svc.output()
    moving = None
    for _ in range(50):
        s = take(scans, timeout=5)
        bus.put(f"nav/{robot}/expert", {"seq": s["seq"], "stamp": s["stamp"], "v": 0.2, "w": 0.0})
        o = take(odom, lambda m, q=s["seq"]: m["seq"] == q)
        if o["v"] > 0.15:
            moving = o
            break
    assert moving is not None, "wall-clock mode should apply the newest command"
    stopped = take(odom, lambda m: m["seq"] > moving["seq"] and abs(m["v"]) < 0.01, timeout=10)
    assert stopped is not None, "no command for --cmd-timeout should stop the robot"


def test_bad_configuration_fails_before_zenoh(tmp_path):
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><geom")
    for args, says in [(["--world", str(broken)], "broken.xml"),
                       (["--world", "castle"], "unknown world"),
                       (["--spawn=1,2"], "X,Y,YAW"),
                       (["--spawn=0,0,0"], "inside pillar_2_2"),
                       (["--rate", "0"], "--rate")]:
        # An unreachable endpoint: if the sim opened Zenoh it would hang retrying, not exit.
        done = subprocess.run([sys.executable, "-m", "services.sim", "--connect", "tcp/127.0.0.1:9", *args],
                              cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert done.returncode == 2, (args, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error:") and says in lines[0], (args, done.stderr)


def test_lockstep_holds_zero_velocity_when_a_command_misses_its_deadline(bus, robot, start_service):
    """CONTRACT.md, Timing: with no command for scan N within --deadline the sim "holds zero
    velocity", it does not go on with the last command it had."""
    scans, odom = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/odom")
    # The deadline is the test's round trip (scan to it, command back) with room for a
    # loaded machine: beating it is not what is tested, missing it on purpose is.
    svc = start_service("sim", "--world", "empty", "--lockstep", "--deadline", "2")
    s = take(scans, timeout=60)
    assert s is not None, svc.output()
    for _ in range(8):                       # up to 0.2 m/s (0.2 s at 1 m/s^2, then held)
        bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s["seq"], s["stamp"], 0.2))
        s = take(scans, lambda m, q=s["seq"]: m["seq"] == q + 1, timeout=10)
    moving = take(odom, lambda m: m["seq"] == s["seq"])
    assert moving["v"] > 0.18, moving
    # No command for this scan: after 2 s the sim steps with zero, braking at 1 m/s^2:
    # 0.2 m/s is gone within the 0.2 s period.
    after = take(scans, lambda m, q=s["seq"]: m["seq"] == q + 1, timeout=10)
    braked = take(odom, lambda m: m["seq"] == after["seq"])
    assert abs(braked["v"]) < 0.05, (moving, braked)
    st = status(bus, robot, lambda st: st["missed"] >= 1)
    assert st["missed"] >= 1 and st["commands"] == 8, st
    assert svc.stop() == 0
