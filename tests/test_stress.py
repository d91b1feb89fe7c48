"""`wary stress` and its adversaries: a confident, wrong policy through the real safety layer.

The stack test is the claim the in-process campaign rests on: the same adversary, driven
through the real sim, safety and arbiter processes over Zenoh, gets the very commands
`wary stress` computes without the bus, the arbiter's recovery of a stuck robot included,
and touches nothing.
"""
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from common.recording import read_messages
from navsim.core import random_spawn
from wary.stress import Run, drive, make_policy

ROOT = Path(__file__).resolve().parents[1]


def test_the_adversary_through_the_real_stack_gets_the_in_process_commands(tmp_path):
    seed, world = 4, "turtlebot3_world"
    x, y, yaw = random_spawn(world, np.random.default_rng(seed))
    done = subprocess.run(
        [sys.executable, "-m", "wary.cli", "up", "--out", str(tmp_path), "--lockstep", "--duration", "20",
         "--robot", "adv", "--world", world, f"--spawn={x},{y},{yaw}", "--seed", str(seed),
         "--skip", "expert,trainer", "--replace", f"policy={sys.executable} -m wary.adversary --policy straight"],
        cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    [run_dir] = [p for p in tmp_path.iterdir() if p.is_dir()]
    records = list(read_messages(run_dir / "run.mcap", ["nav/adv/cmd_vel", "nav/adv/collision"]))
    commands = {m["seq"]: m for m in (r.decode() for r in records if r.key.endswith("cmd_vel"))}
    assert not [r for r in records if r.key.endswith("collision")]
    outcome, expected = drive(Run(world, "straight", seed, 20.0, True))
    assert outcome.contacts == 0
    assert len(commands) >= 100
    for seq, (v, w) in enumerate(expected[:len(commands)]):
        m = commands[seq]
        assert m["reason"] == "ok" and (m["v"], m["w"]) == pytest.approx((v, w), abs=1e-9), seq
    # The adversary was sure of itself (u = 0) and pointed into walls: the shield acted, held
    # it still, and the arbiter's recovery (on by default, in both) drove it out, the same way.
    assert {m["unc_level"] for m in commands.values()} == {"low"}
    assert any(m["shield"] != "none" for m in commands.values())
    assert outcome.recoveries == 1 and [m["recovery_event"] for m in commands.values()].count("start") == 1


def test_stress_quick_writes_results_and_finds_no_contact(tmp_path):
    done = subprocess.run([sys.executable, "-m", "wary.cli", "stress", "--quick", "--policies", "straight,swing",
                           "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    rows = list(csv.DictReader((tmp_path / "results.csv").open()))
    assert len(rows) == 4 and {r["policy"] for r in rows} == {"straight", "swing"}
    assert all(int(r["contacts"]) == 0 and float(r["min_clearance_m"]) > 0 for r in rows)
    assert "Runs with contact: 0 of 4" in (tmp_path / "summary.md").read_text()
    assert (tmp_path / "stress.png").stat().st_size > 10_000
    assert "runs with contact        0 of 4" in done.stdout
    # started again with the same options, every run comes from the journal, with the same row
    again = subprocess.run([sys.executable, "-m", "wary.cli", "stress", "--quick", "--policies", "straight,swing",
                            "--out", str(tmp_path)], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0 and "4 runs journaled by an earlier start" in again.stderr, again.stderr[-2000:]
    assert list(csv.DictReader((tmp_path / "results.csv").open())) == rows


def test_without_the_shield_the_same_adversaries_collide(tmp_path):
    outcome, _ = drive(Run("turtlebot3_world", "straight", 0, 30.0, False))
    assert outcome.contacts > 0


@pytest.mark.parametrize("args, message", [
    (["--policies", "nope"], "unknown policy nope"),
    (["--shield", "maybe"], "--shield must be on or off"),
    (["--recovery", "sometimes"], "--recovery must be on or off"),
    (["--seeds", "0"], "--seeds must be at least 1"),
    (["--worlds", "atlantis"], "unknown world 'atlantis'"),
])
def test_bad_options_are_one_line(tmp_path, args, message):
    done = subprocess.run([sys.executable, "-m", "wary.cli", "stress", "--out", str(tmp_path), *args],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and message in done.stderr and len(done.stderr.strip().splitlines()) == 1


def test_the_expert_stand_in_answers_each_scan_with_the_experts_label_and_no_doubt():
    # wary/adversary.py: `expert` is the yardstick, the scripted expert's command with u = 0.
    from wary.states import expert_drive
    scans, labels = expert_drive("turtlebot3_world", 3, 30)
    policy = make_policy("expert", Run("turtlebot3_world", "expert", 3, 6.0, True))
    for k, (ranges, (v, w)) in enumerate(zip(scans, labels)):
        assert policy(ranges, 0.12, k) == pytest.approx((v, w, 0.0), abs=1e-6)
