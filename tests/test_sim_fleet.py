"""The sim's --fleet mode over real Zenoh: several robots in one process, each in a MuJoCo
world of its own, in lockstep; each robot's scans, odometry and episodes are bit for bit
those a sim of its own publishes for the same commands (issue 16: robot i's trajectory
stays that of running it alone with the same seed)."""
from __future__ import annotations

import json
import math
import subprocess
import sys

from tests.conftest import ROOT, take
from tests.test_sim_service import GARBAGE, cmd_vel, status

# Robot a drives 3 s of turtlebot3_world, robot b 2 s of house: b ends first, a goes on.
FLEET = [{"robot": "a", "world": "turtlebot3_world", "spawn": [-1.5, 0.0, 0.3], "seed": 1, "duration": 3.0},
         {"robot": "b", "world": "house", "spawn": None, "seed": 2, "duration": 2.0}]


def command(robot: str, seq: int) -> tuple[float, float]:
    """A commander that depends on the robot and the seq only, so both runs get the same."""
    return 0.15 + 0.02 * (seq % 3), (0.6 if robot == "a" else -0.4) * math.sin(seq)


def drive(bus, robots: dict[str, str], svc) -> dict[str, dict]:
    """Answer every robot's scans with `command` until each sent its episode end: each
    robot's scans, odometry and episodes as they came."""
    listens = {r: {k: bus.listen(f"nav/{name}/{k}") for k in ("scan", "odom", "episode")}
               for r, name in robots.items()}
    seen = {r: {"scan": [], "odom": [], "episode": []} for r in robots}
    ended: set[str] = set()
    while len(ended) < len(robots):
        progress = False
        for r, name in robots.items():
            if r in ended:
                continue
            episode = take(listens[r]["episode"], timeout=0.01)
            if episode is not None:
                seen[r]["episode"].append(episode)
                ended |= {r} if episode["event"] == "end" else set()
                progress = True
            s = take(listens[r]["scan"], timeout=0.05)
            if s is not None:
                seen[r]["scan"].append(s)
                seen[r]["odom"].append(take(listens[r]["odom"], lambda m, q=s["seq"]: m["seq"] == q, timeout=10))
                v, w = command(r, s["seq"])
                bus.put(f"nav/{name}/cmd_vel", cmd_vel(s["seq"], s["stamp"], v, w))
                progress = True
        assert progress or svc.proc.poll() is None, svc.output()
    return seen


def test_each_robot_of_a_fleet_gets_bit_for_bit_what_a_sim_of_its_own_gives(bus, robot, start_service, tmp_path):
    names = {r["robot"]: f"{robot}{r['robot']}" for r in FLEET}
    fleet_file = tmp_path / "fleet.json"
    fleet_file.write_text(json.dumps([{**r, "robot": names[r["robot"]]} for r in FLEET]))
    fleet = start_service("sim", "--fleet", str(fleet_file), "--lockstep", "--deadline", "30")
    together = drive(bus, names, fleet)
    assert fleet.proc.wait(30) == 0, fleet.output()
    alone = {}
    for r in FLEET:
        spawn = [f"--spawn={','.join(map(str, r['spawn']))}"] if r["spawn"] else []
        own = start_service("sim", "--world", r["world"], *spawn, "--seed", str(r["seed"]), "--duration",
                            str(r["duration"]), "--lockstep", "--deadline", "30", robot=names[r["robot"]])
        alone[r["robot"]] = drive(bus, {r["robot"]: names[r["robot"]]}, own)[r["robot"]]
        assert own.proc.wait(30) == 0, own.output()
    for r in FLEET:
        name, mine = r["robot"], together[r["robot"]]
        # 5 Hz: scans 0 .. duration x 5, the last one observed, then the end.
        assert [s["seq"] for s in mine["scan"]] == list(range(round(r["duration"] * 5) + 1)), name
        assert mine["scan"] == alone[name]["scan"] and mine["odom"] == alone[name]["odom"], name
        assert [e["event"] for e in mine["episode"]] == ["start", "end"] and mine["episode"][1]["reason"] == "duration"
        assert (mine["episode"][0]["world"], mine["episode"][0]["seed"]) == (r["world"], r["seed"])
        assert mine["episode"] == alone[name]["episode"], name
    # The robots moved differently: two simulations, not one copied.
    assert together["a"]["odom"][-1]["x"] != together["b"]["odom"][-1]["x"]


def test_a_fleet_answers_garbage_and_a_missing_command_as_a_sim_does(bus, robot, start_service, tmp_path):
    fleet_file = tmp_path / "fleet.json"
    fleet_file.write_text(json.dumps([{**FLEET[0], "robot": f"{robot}a", "duration": 60.0},
                                      {**FLEET[1], "robot": f"{robot}b", "duration": 60.0}]))
    scans = {r: bus.listen(f"nav/{robot}{r}/scan") for r in "ab"}
    fleet = start_service("sim", "--fleet", str(fleet_file), "--lockstep", "--deadline", "1")
    first = {r: take(scans[r], timeout=60) for r in "ab"}
    assert all(first.values()), fleet.output()
    for junk in GARBAGE:
        bus.put(f"nav/{robot}a/cmd_vel", junk)
    bus.put(f"nav/{robot}a/cmd_vel", cmd_vel(0, 0.0, 0.2))           # a's command; b's never comes
    bus.put(f"nav/{robot}zz/cmd_vel", cmd_vel(0, 0.0, 0.2))          # a robot the fleet does not have
    second = {r: take(scans[r], timeout=10) for r in "ab"}
    assert all(s is not None and s["seq"] == 1 for s in second.values()), fleet.output()
    st = status(bus, robot, lambda st: st.get("missed", 0) >= 1)
    assert st["fleet"] is True and st["robots"] == 2 and st["running"] == 2
    # b's miss; a's own next one (no command comes for its second scan) follows b's by the
    # few milliseconds a's command took, so it may be counted by the time the status answers.
    assert st["rejected"] == len(GARBAGE) and st["ignored"] == 1 and st["missed"] >= 1 and st["commands"] == 1, st
    # Each robot's sim is alive on its own key as well as the fleet's.
    assert bus.alive(f"nav/{robot}a/alive/sim", 5) and bus.alive(f"nav/{robot}/alive/sim", 5)
    assert fleet.stop() == 0


def run_sim(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "services.sim", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)


def test_a_bad_fleet_file_is_one_line_naming_what_is_wrong(tmp_path):
    def refused(content, *extra):
        path = tmp_path / "f.json"
        path.write_text(content if isinstance(content, str) else json.dumps(content))
        done = run_sim("--fleet", str(path), "--lockstep", *extra)
        assert done.returncode == 2, done.stdout + done.stderr
        [line] = done.stderr.strip().splitlines()
        return line
    good = FLEET[0]
    assert "not valid JSON" in refused("{nope")
    assert "non-empty JSON list" in refused([])
    assert "entry 0: want exactly the fields duration, robot, seed, spawn, world" in refused([{"robot": "a"}])
    assert "entry 1: robot name 'a/b' is not one key segment" in refused([good, {**good, "robot": "a/b"}])
    assert "entry 0: spawn is [x, y, yaw]" in refused([{**good, "spawn": [1, 2]}])
    assert "entry 0: seed is a whole number, 0 or more" in refused([{**good, "seed": -1}])
    assert "entry 0: duration is a positive number" in refused([{**good, "duration": 0}])
    assert "robot 'a' comes twice" in refused([good, good])
    assert "robot a: unknown world 'nowhere'" in refused([{**good, "world": "nowhere"}])
    assert "robot a: spawn (0.0, 0.0) puts the robot inside pillar" in refused([{**good, "spawn": [0, 0, 0]}])
    assert "cannot read it" in run_sim("--fleet", str(tmp_path / "missing.json"), "--lockstep").stderr
    path = tmp_path / "ok.json"
    path.write_text(json.dumps([good]))
    assert "add --lockstep" in run_sim("--fleet", str(path)).stderr
    assert "leave out --world --seed" in run_sim("--fleet", str(path), "--lockstep", "--world", "house",
                                                "--seed", "3").stderr
