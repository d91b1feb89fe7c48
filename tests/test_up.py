"""`wary up` end to end: the whole stack from compose.yaml as real processes over real Zenoh."""
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from common.recording import read_messages

ROOT = Path(__file__).resolve().parents[1]


def wary_up(tmp_path, *args, timeout=240):
    return subprocess.run([sys.executable, "-m", "wary.cli", "up", "--out", str(tmp_path), *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=timeout)


def only_run(tmp_path) -> Path:
    runs = [p for p in tmp_path.iterdir() if p.is_dir()]
    assert len(runs) == 1, runs
    return runs[0]


def test_full_loop_lockstep_30_s_in_turtlebot3_world_without_collision(tmp_path):
    done = wary_up(tmp_path, "--lockstep", "--duration", "30", "--robot", "upfull")
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    run = only_run(tmp_path)
    summary = json.loads((run / "summary.json").read_text())
    f = summary["figures"]
    assert all(code == 0 for code in summary["exit_codes"].values()), summary["exit_codes"]
    assert f["collisions"] == 0
    assert f["ticks"] in (150, 151)
    # Lockstep: every scan got its command from the arbiter in time, from the real policy.
    assert f["on_time_pct"] == 100.0 and f["stops"] == {"stale": 0, "invalid": 0}
    assert f["distance_m"] > 0.5 and 0 <= f["u_min"] <= f["u_mean"] <= f["u_max"]
    assert "run summary" in done.stdout and "collisions" in done.stdout
    # The recorder's file is the run's black box: one scan and one command per tick.
    keys = [r.key for r in read_messages(run / "run.mcap")]
    assert keys.count("nav/upfull/scan") == f["ticks"]
    assert keys.count("nav/upfull/cmd_vel") == f["ticks"]
    assert keys.count("nav/upfull/expert") == f["ticks"]


def test_expert_drives_when_it_replaces_the_loop(tmp_path):
    done = wary_up(tmp_path, "--lockstep", "--duration", "10", "--only", "expert,sim", "--robot", "upexp",
                   "--replace", f"sim={sys.executable} -m services.sim --world house --drive expert")
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    f = json.loads((only_run(tmp_path) / "summary.json").read_text())["figures"]
    assert f["collisions"] == 0 and f["ticks"] in (50, 51)
    assert f["mean_speed"] > 0.1 and "mean_final_speed" not in f   # no arbiter ran


def two_services_up(tmp_path, robot: str) -> tuple[subprocess.Popen, str]:
    """`wary up` of safety and expert until both are ready: the process and what it printed."""
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--out", str(tmp_path), "--duration", "0",
                             "--only", "safety,expert", "--robot", robot],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 60
    seen = ""
    while time.time() < deadline and seen.count(f"ready (robot {robot})") < 2:
        seen += proc.stdout.readline()
    assert seen.count(f"ready (robot {robot})") == 2, seen
    return proc, seen


def test_ctrl_c_stops_every_service_cleanly(tmp_path):
    proc, seen = two_services_up(tmp_path, "upint")
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 130, seen + out       # as every POSIX tool after Ctrl-C (issue 29)
    summary = json.loads((only_run(tmp_path) / "summary.json").read_text())
    assert summary["exit_codes"] == {"expert": 0, "safety": 0} and summary["interrupted"] is True


def test_bad_options_fail_before_anything_starts(tmp_path):
    done = wary_up(tmp_path, "--only", "nosuch")
    assert done.returncode == 2 and "unknown service 'nosuch'" in done.stderr
    assert not any(tmp_path.iterdir())


# -- checked before anything starts (issue 13, item 5) ---------------------------------------

@pytest.mark.parametrize("args, says", [
    (["--world", "/nowhere/world.xml"], "does not exist"),
    (["--spawn=0,0,0"], "inside pillar"),                 # turtlebot3_world's centre pillar
    (["--spawn=5,5,0"], "outside the walls"),             # beyond its hexagonal wall
    (["--duration", "-5"], "--duration"),
    (["--model", "GARBAGE"], "--model"),
    (["--physics-dt", "0.003"], "--physics-dt: the physics step 0.003 s does not divide the control period 0.2 s"),
    # The secure router takes the run's own identities only; a ROS 2 graph's router is none.
    (["--secure", "--ros2", "--connect", "tcp/127.0.0.1:9"], "--secure and --ros2 together"),
])
def test_bad_run_options_are_refused_before_any_process_starts(tmp_path, args, says):
    garbage = tmp_path / "garbage.pt"
    garbage.write_bytes(b"this is not a model" * 50)
    runs = tmp_path / "runs"
    done = wary_up(runs, "--lockstep", *[str(garbage) if a == "GARBAGE" else a for a in args], timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and lines[0].startswith("wary up: error:"), done.stderr
    assert says in lines[0], lines[0]
    assert "$ " not in done.stdout, "no service was started"
    assert not runs.exists() or not any(runs.iterdir()), "a run that never started leaves no folder"


def test_a_run_whose_ticks_were_mostly_stops_fails_saying_why(tmp_path):
    # No policy: the arbiter's every tick is a stale stop.
    done = wary_up(tmp_path, "--lockstep", "--duration", "2", "--robot", "upstops",
                   "--only", "sim,safety,arbiter,recorder")
    assert done.returncode == 1, done.stdout[-3000:] + done.stderr[-2000:]
    stops = re.search(r"(\d+) of 11 ticks were stops \(stale (\d+), invalid 0\)", done.stderr)
    assert stops and int(stops[1]) == int(stops[2]) >= 10, done.stderr
    assert "run summary" in done.stdout


# -- reproducible from its own command (issue 13, item 6) ------------------------------------

# Fields that carry wall-clock time, not the run's: the policy's inference time.
WALL_CLOCK_FIELDS = {"policy": {"infer_ms"}}


def _messages(path: Path) -> dict[str, list]:
    import msgpack

    out: dict[str, list] = {}
    for r in read_messages(path):
        topic = r.key.rsplit("/", 1)[-1]
        if topic in WALL_CLOCK_FIELDS:
            msg = msgpack.unpackb(r.data)
            out.setdefault(r.key, []).append({k: v for k, v in msg.items() if k not in WALL_CLOCK_FIELDS[topic]})
        else:
            out.setdefault(r.key, []).append(r.data)
    return out


def test_the_same_lockstep_command_and_seed_give_the_same_recording(tmp_path):
    argv = ["--lockstep", "--duration", "4", "--seed", "3", "--robot", "uprepro", "--skip", "trainer"]
    runs = []
    for k in range(2):
        done = wary_up(tmp_path / f"r{k}", *argv)
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
        runs.append(only_run(tmp_path / f"r{k}"))
    a, b = (_messages(r / "run.mcap") for r in runs)
    assert len(a["nav/uprepro/policy"]) == 21 and a.keys() == b.keys()
    for key in a:
        assert a[key] == b[key], key
    for run in runs:
        assert json.loads((run / "config.json").read_text())["seeds"] == {"sim": 3, "policy": 3}


# -- a killed launcher takes its services with it (issue 13, item 7) -------------------------

def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")     # a zombie has ended; only its parent's wait is missing


def test_services_end_when_the_launcher_is_killed(tmp_path):
    proc, seen = two_services_up(tmp_path, "upkill")
    assert "NAV_CONNECT=unixsock-stream/" in seen     # what another terminal joins the stack with
    children = [int(p) for p in Path(f"/proc/{proc.pid}/task/{proc.pid}/children").read_text().split()]
    assert len(children) == 2 and all(_alive(pid) for pid in children)
    proc.send_signal(signal.SIGKILL)
    proc.wait(10)
    end = time.time() + 5
    while time.time() < end and any(_alive(pid) for pid in children):
        time.sleep(0.1)
    left = [pid for pid in children if _alive(pid)]
    for pid in left:
        os.kill(pid, signal.SIGKILL)
    assert not left, f"services still running 5 s after their launcher was killed: {left}"


def test_run_from_another_folder_it_writes_to_that_folders_runs_and_reads_its_world_file(tmp_path):
    # `wary up --help`: "where the <time>/ run folder goes (default ./runs)"; a world file is
    # the path the user gave, from where the user is.
    (tmp_path / "my_building.xml").write_text((ROOT / "worlds" / "house.xml").read_text())
    before = set((ROOT / "runs").iterdir()) if (ROOT / "runs").exists() else set()
    done = subprocess.run([sys.executable, "-m", "wary.cli", "up", "--only", "sim,recorder", "--duration", "1",
                           "--world", "my_building.xml"], cwd=tmp_path, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    run = only_run(tmp_path / "runs")
    assert (run / "run.mcap").is_file() and (run / "summary.json").is_file()
    episode = next(r.decode() for r in read_messages(run / "run.mcap", keys="nav/tb3/episode"))
    assert episode["world"] == str(tmp_path / "my_building.xml"), episode
    after = set((ROOT / "runs").iterdir()) if (ROOT / "runs").exists() else set()
    assert after == before, "nothing in the checkout's runs/"


def test_a_mostly_unfamiliar_run_ends_with_the_commands_that_adapt_the_model_to_that_building():
    # README: the summary says how much of a run was unfamiliar, and past half wary up prints
    # how to teach the model this building (collect there, then DAgger from --model).
    from wary.stack import StackConfig
    from wary.up import MOSTLY_UNFAMILIAR_PCT, adapt_hint
    assert MOSTLY_UNFAMILIAR_PCT == 50.0
    hint = adapt_hint(StackConfig(world="sites/hall_2.xml", model="models/mine.pt"))
    assert "wary collect --world sites/hall_2.xml --duration 105 --spawns 4 --out data/hall_2-demos" in hint
    assert ("wary dagger --world sites/hall_2.xml --data data/hall_2-demos --model models/mine.pt --rounds 2"
            in hint) and "--final models/hall_2.pt" in hint
    assert "--model" not in adapt_hint(StackConfig(world="house")).split("wary dagger")[1]
