"""A new user's first hour, in a fresh folder (setup aside): the README's commands, in its
order, each with its documented exit status, and what each wrote where it says (the user's
folder, ./runs included), while the checkout (its files, the shipped models) stays as it was.
The checkout's own runs/ is not compared: other tests of the suite run `wary up` there at the
same time.

The durations are cut to seconds (lockstep, a few simulated seconds, one epoch) so that the
whole hour runs in about a minute; every command is the README's or docs/'s otherwise."""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import yaml

from tests.conftest import ROOT

SHIPPED = {line.split()[1]: line.split()[0]
           for line in (ROOT / "models" / "SHA256SUMS").read_text().splitlines() if line}


def checkout_state() -> dict:
    """What a user's commands must leave alone: the tracked and untracked files git sees and
    the shipped models' bytes."""
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=all"], cwd=ROOT,
                            capture_output=True, text=True, check=True).stdout
    return {"git": status,
            "models": {name: hashlib.sha256((ROOT / "models" / name).read_bytes()).hexdigest() for name in SHIPPED}}


class User:
    """`wary ...` as typed in `home`, the folder the user works in."""

    def __init__(self, home: Path):
        self.home = home

    def __call__(self, *argv: str, timeout: float = 240) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", *argv] if argv[0] == "worlds.generate" else
                              [sys.executable, "-m", "wary.cli", *argv], cwd=self.home, capture_output=True,
                              text=True, timeout=timeout, env={**os.environ, "PYTHONPATH": str(ROOT)})


def ok(done: subprocess.CompletedProcess) -> subprocess.CompletedProcess:
    assert done.returncode == 0, f"{done.args}: {done.returncode}\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
    return done


def one_run(folder: Path) -> Path:
    [run] = [p for p in folder.iterdir() if p.is_dir()]
    return run


def test_the_readme_s_first_hour_in_a_fresh_folder(tmp_path):
    before = checkout_state()
    assert before["models"] == SHIPPED
    wary = User(tmp_path)
    assert "usage: wary" in ok(wary("--help")).stdout

    # `wary up`: the stack on the shipped model, and its summary.
    done = ok(wary("up", "--lockstep", "--duration", "3"))       # into ./runs, as --help says
    run = one_run(tmp_path / "runs")
    assert (run / "run.mcap").is_file() and (run / "summary.json").is_file()
    assert "models/driver.pt (shipped)" in done.stdout

    # Look at it: rerun, Foxglove, a ROS 2 bag (docs/replay.md, docs/ros2.md).
    ok(wary("replay", str(run / "run.mcap"), "--save", "views/run.rrd"))
    ok(wary("export", str(run / "run.mcap"), "--foxglove", "views/run.foxglove.mcap"))
    ok(wary("export", str(run / "run.mcap"), "--rosbag2", "run_bag"))
    assert (tmp_path / "views" / "run.rrd").stat().st_size > 0
    assert (tmp_path / "views" / "run.foxglove.mcap").stat().st_size > 0
    assert sorted(p.name for p in (tmp_path / "run_bag").iterdir()) == ["metadata.yaml", "run_bag_0.mcap"]

    # Demonstrations, then DAgger in a building of one's own (worlds.generate, docs/training.md).
    ok(wary("collect", "--world", "turtlebot3_world", "--duration", "2", "--spawns", "2", "--seed", "0",
            "--out", "data/phase1"))
    record = json.loads((tmp_path / "data" / "phase1" / "collect.json").read_text())
    assert len(record["runs"]) == 2 and record["samples"] > 0
    ok(wary("worlds.generate", "--seed", "3", "--out", "."))
    (tmp_path / "indoor_3.xml").rename(tmp_path / "my_building.xml")
    ok(wary("dagger", "--world", "my_building.xml", "--data", "data/phase1", "--rounds", "1", "--budget", "20",
            "--spawns", "1", "--duration", "2", "--gate", "uncertainty", "--u-threshold", "0.20",
            "--out", "data/dagger-my-building", "--final", "models/my-building.pt", "--epochs", "1"))
    assert (tmp_path / "models" / "my-building.pt").is_file()
    assert (tmp_path / "data" / "dagger-my-building" / "dagger.json").is_file()
    done = ok(wary("up", "--world", "my_building.xml", "--model", "models/my-building.pt", "--lockstep",
                   "--duration", "2", "--out", "runs-my-building"))
    assert "my-building.pt" in done.stdout and (one_run(tmp_path / "runs-my-building") / "run.mcap").is_file()

    # Training straight from the recordings; a second time into the same file asks for --overwrite.
    ok(wary("train", "data/phase1", "--out", "models/mine.pt", "--epochs", "1"))
    again = wary("train", "data/phase1", "--out", "models/mine.pt", "--epochs", "1")
    assert again.returncode == 2 and "--overwrite" in again.stderr.strip().splitlines()[-1]

    assert checkout_state() == before


def test_a_world_file_named_from_the_user_s_folder_is_the_one_the_sim_loads(tmp_path):
    """The services run in the checkout, not where the user typed `wary up --world
    my_building.xml`: the sim is given the file's whole path (it was given the name, found
    no such file and the run drove nowhere)."""
    wary = User(tmp_path)
    ok(wary("worlds.generate", "--seed", "3", "--out", "."))
    (tmp_path / "indoor_3.xml").rename(tmp_path / "my_building.xml")
    done = ok(wary("up", "--world", "my_building.xml", "--print-config"))
    assert yaml.safe_load(done.stdout)["sim"]["world"] == str(tmp_path / "my_building.xml")
