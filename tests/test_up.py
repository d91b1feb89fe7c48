"""`wary up` end to end: the whole stack from compose.yaml as real processes over real Zenoh."""
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

from common.recording import read_messages

ROOT = Path(__file__).resolve().parents[1]


def wary_up(tmp_path, *args, timeout=240):
    return subprocess.run([sys.executable, "-m", "wary.cli", "up", "--runs", str(tmp_path), *args],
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


def test_ctrl_c_stops_every_service_cleanly(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--runs", str(tmp_path), "--duration", "0",
                             "--only", "safety,expert", "--robot", "upint"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    deadline = time.time() + 60
    seen = ""
    while time.time() < deadline and seen.count("ready (robot upint)") < 2:
        seen += proc.stdout.readline()
    assert seen.count("ready (robot upint)") == 2, seen
    proc.send_signal(signal.SIGINT)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0, seen + out
    summary = json.loads((only_run(tmp_path) / "summary.json").read_text())
    assert summary["exit_codes"] == {"expert": 0, "safety": 0}


def test_bad_options_fail_before_anything_starts(tmp_path):
    done = wary_up(tmp_path, "--only", "nosuch")
    assert done.returncode == 2 and "unknown service 'nosuch'" in done.stderr
    assert not any(tmp_path.iterdir())
