"""The scripted expert driving the real simulation core in-process (services.expert.evaluate)."""
import json
import subprocess
import sys

from conftest import ROOT

from services.expert.controller import ExpertParams
from services.expert.evaluate import run_one


def test_a_minute_in_turtlebot3_world_without_touching_anything():
    r = run_one("turtlebot3_world", seed=0, seconds=60.0, params=ExpertParams())
    assert r.collisions == 0, r.hit
    assert r.mean_speed > 0.12
    assert r.min_clearance > 0.05
    assert r.fast_turn_pct < 5.0


def test_evaluate_command_prints_the_table_and_writes_json(tmp_path):
    out = tmp_path / "eval.json"
    proc = subprocess.run([sys.executable, "-m", "services.expert.evaluate", "--worlds", "empty",
                           "--spawns", "1", "--minutes", "0.25", "--json", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "collisions" in proc.stdout and "empty" in proc.stdout
    assert "[1/1] empty seed 0" in proc.stderr
    runs = json.loads(out.read_text())["runs"]
    assert len(runs) == 1 and runs[0]["collisions"] == 0 and runs[0]["distance"] > 2.0


def test_evaluate_home_drives_from_the_worlds_own_spawn_first(tmp_path):
    out = tmp_path / "eval.json"
    proc = subprocess.run([sys.executable, "-m", "services.expert.evaluate", "--worlds", "turtlebot3_world",
                           "--spawns", "1", "--minutes", "0.1", "--home", "--json", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "[1/2] turtlebot3_world home" in proc.stderr and "[2/2] turtlebot3_world seed 0" in proc.stderr
    runs = json.loads(out.read_text())["runs"]
    # turtlebot3_world's own spawn (services/sim/README.md): (-2.0, -0.5, 0).
    assert [r["home"] for r in runs] == [True, False]
    assert runs[0]["spawn"] == [-2.0, -0.5, 0.0] and runs[1]["spawn"] != runs[0]["spawn"]
    assert proc.stdout.splitlines()[2].split()[:2] == ["turtlebot3_world", "home"]
