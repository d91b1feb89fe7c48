"""`wary campaign` end to end: a matrix of real lockstep stacks, results.csv, each run's
MCAP read back, and a campaign SIGKILLed mid-way and started again finishing every run
exactly once with the rows of an uninterrupted campaign."""
from __future__ import annotations

import csv
import re
import signal
import subprocess
import sys
import time

from conftest import ROOT

from common.recording import read_messages
from wary import cli

# Three short runs of an adversary (no torch in its start-up), two stacks at once.
MATRIX = ["--worlds", "turtlebot3_world", "--policy", "straight", "--seeds", "0-2", "--duration", "4",
          "--spawns", "1", "--workers", "2"]
NAMES = [f"turtlebot3_world-s0-straight-full-seed{k}-4s" for k in range(3)]


def campaign(out, *extra, **kw):
    return subprocess.run([sys.executable, "-m", "wary.cli", "campaign", *MATRIX, "--out", str(out), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=300, **kw)


def rows(out) -> list[dict]:
    with open(out / "results.csv", newline="") as f:
        return list(csv.DictReader(f))


def journal_lines(out) -> list[str]:
    path = out / "journal.jsonl"
    return path.read_text().splitlines() if path.exists() else []


def test_killed_mid_way_and_started_again_it_gives_the_uninterrupted_campaigns_rows(tmp_path):
    whole = tmp_path / "whole"
    done = campaign(whole)
    assert done.returncode == 0, done.stderr[-3000:]
    line = re.search(r"(\d+) runs, (\d+) simulated s in (\d+) wall s, ([\d.]+)x real time \((\d+) CPU s\)", done.stdout)
    assert line and line[1] == "3" and line[2] == "12", done.stdout
    expected = rows(whole)
    assert [r["name"] for r in expected] == NAMES
    for r in expected:
        assert r["world"] == "turtlebot3_world" and r["driver"] == "policy:straight" and r["mode"] == "full"
        assert float(r["sim_s"]) == 4.0 and int(r["ticks"]) == 21 and int(r["collisions"]) == 0
        assert float(r["distance_m"]) > 0.5 and float(r["min_clearance_m"]) > 0
        assert int(r["stale_stops"]) == 0 and float(r["wall_s"]) > 0
        # The arbiter's recovery ran (its default): a count and a time, none in 4 s of driving.
        assert (int(r["recoveries"]), float(r["recovery_s"])) == (0, 0.0)
        odom = list(read_messages(whole / r["recording"], keys="nav/tb3/odom"))
        assert len(odom) == 21
    assert "ETA" in done.stderr

    resumed = tmp_path / "resumed"
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "campaign", *MATRIX, "--out", str(resumed)],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 200
    while time.monotonic() < deadline and not journal_lines(resumed) and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    killed_with = len(journal_lines(resumed))
    assert 1 <= killed_with < 3, "the kill was meant to land mid-way"
    again = campaign(resumed)
    assert again.returncode == 0, again.stderr[-3000:]
    assert f"(+{killed_with} runs journaled by an earlier start)" in again.stdout
    lines = journal_lines(resumed)
    assert len(lines) == 3 and sorted(re.search(r'"name": "([^"]+)"', line)[1] for line in lines) == NAMES
    got = rows(resumed)
    assert [{k: v for k, v in r.items() if k != "wall_s"} for r in got] == \
           [{k: v for k, v in r.items() if k != "wall_s"} for r in expected]
    assert not list((resumed / "runs").glob("*.partial"))
    assert sorted(p.name for p in (resumed / "runs").iterdir()) == NAMES
    # started once more, nothing is left to run
    third = campaign(resumed)
    assert third.returncode == 0 and "0 runs, 0 simulated s" in third.stdout
    assert len(journal_lines(resumed)) == 3


def test_bad_matrices_are_refused_with_the_entry_named(tmp_path, capsys):
    cases = [(["--seeds", "3-1"], "the range '3-1' runs backwards"),
             (["--policy", "kamikaze"], "unknown policy 'kamikaze'"),
             (["--model", str(tmp_path / "none.pt")], "no such file"),
             (["--mode", "reckless"], "unknown mode 'reckless'"),
             (["--workers", "0"], "--workers must be auto or a whole number of at least 1"),
             (["--fleet", "0"], "--fleet must be auto or a whole number of at least 1"),
             (["--fleet", "many"], "--fleet must be auto or a whole number of at least 1"),
             (["--duration", "-1"], "duration must be a positive number"),
             (["--worlds", "atlantis"], "world 'atlantis'")]
    # In process: each is refused before any stack or pool starts.
    for argv, message in cases:
        code = cli.main(["campaign", "--out", str(tmp_path / "c"), *argv])
        err = capsys.readouterr().err
        assert code == 2 and message in err, (argv, err)
    spec = tmp_path / "c.yaml"
    spec.write_text("worlds: [turtlebot3_world]\nrobots: 3\n")
    code = cli.main(["campaign", "--config", str(spec), "--out", str(tmp_path / "c")])
    assert code == 2 and "unknown key 'robots'" in capsys.readouterr().err


def test_a_yaml_matrix_gives_the_same_runs_as_the_same_options(tmp_path):
    from wary.campaign.matrix import from_yaml, parse_seeds
    from wary.campaign.matrix import rows as matrix_rows

    assert parse_seeds("0-3") == [0, 1, 2, 3] and parse_seeds("0,5,7") == [0, 5, 7] and parse_seeds(4) == [4]
    options = {"worlds": "turtlebot3_world,house", "spawns": 2, "policies": "straight,swing",
               "modes": "full,passthrough", "seeds": "0-1", "duration": 30.0}
    spec = tmp_path / "c.yaml"
    spec.write_text("worlds: [turtlebot3_world, house]\nspawns: 2\npolicies: [straight, swing]\n"
                    "modes: [full, passthrough]\nseeds: 0-1\nduration: 30\n")
    runs = matrix_rows(options)
    assert matrix_rows(from_yaml(spec)) == runs
    assert len(runs) == 2 * 2 * 2 * 2 * 2 and len({r.name for r in runs}) == 32
    assert all(r.spawn_pose is None for r in runs if r.spawn == 0)
    assert all(r.spawn_pose is not None for r in runs if r.spawn == 1)
    assert {(r.mode, r.seed) for r in runs} == {("full", 0), ("full", 1), ("passthrough", 0), ("passthrough", 1)}


def test_runs_sharing_fleet_stacks_give_the_rows_of_a_stack_each_even_killed_and_resumed(tmp_path):
    """--fleet K puts K model-driven rows in one stack (wary/stack/fleet.py), journaled as one
    task; a row stays a pure function of its parameters: the rows of --fleet 2 (two fleets
    of two, one after the other), SIGKILLed after the first fleet and started again, are
    those of an uninterrupted --fleet 1 campaign, and each recording is where results.csv says."""
    matrix = ["--worlds", "turtlebot3_world,house", "--seeds", "0-1", "--duration", "3"]

    def command(out, fleet, workers):
        return [sys.executable, "-m", "wary.cli", "campaign", *matrix, "--fleet", fleet, "--workers", workers,
                "--out", str(out)]
    alone = tmp_path / "alone"
    done = subprocess.run(command(alone, "1", "2"), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0 and "4 runs, 12 simulated s" in done.stdout, done.stderr[-3000:]

    fleets = tmp_path / "fleets"
    proc = subprocess.Popen(command(fleets, "2", "1"), cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 200
    while time.monotonic() < deadline and not journal_lines(fleets) and proc.poll() is None:
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert len(journal_lines(fleets)) == 1, "the kill was meant to land in the second fleet"
    again = subprocess.run(command(fleets, "2", "1"), cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr[-3000:]
    assert "2 runs, 6 simulated s" in again.stdout and "(+2 runs journaled by an earlier start)" in again.stdout
    assert len(journal_lines(fleets)) == 2 and not list((fleets / "runs").glob("*.partial"))

    runs = {"fleets": rows(fleets), "alone": rows(alone)}
    for name, got in runs.items():
        for r in got:
            odom = list(read_messages(tmp_path / name / r["recording"], keys="nav/*/odom"))
            assert len(odom) == 16 and int(r["ticks"]) == 16 and int(r["collisions"]) == 0, r
    assert [r["recording"] for r in runs["fleets"]] == [f"runs/fleet-{k // 2:03d}/{r['name']}/run.mcap"
                                                        for k, r in enumerate(runs["fleets"])]
    assert all(r["recording"] == f"runs/{r['name']}/run.mcap" for r in runs["alone"])
    same = [{k: v for k, v in r.items() if k not in ("wall_s", "recording")} for r in runs["fleets"]]
    assert same == [{k: v for k, v in r.items() if k not in ("wall_s", "recording")} for r in runs["alone"]]
    assert len({r["distance_m"] for r in runs["fleets"]}) == 4       # four runs, not one copied


def test_a_fleet_that_cannot_start_names_each_of_its_runs_and_writes_no_row(tmp_path):
    broken = tmp_path / "broken.pt"
    broken.write_bytes(b"not a model")
    out = tmp_path / "c"
    done = subprocess.run([sys.executable, "-m", "wary.cli", "campaign", "--model", str(broken), "--seeds", "0-2",
                           "--duration", "2", "--fleet", "2", "--workers", "1", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 1, done.stdout + done.stderr
    failed = re.findall(r"^wary campaign: (\S+) failed twice: (.*)$", done.stderr, re.M)
    assert [name for name, _ in failed] == [f"turtlebot3_world-s0-broken-full-seed{k}-2s" for k in range(3)]
    assert all("--model" in why and "broken.pt" in why and "FleetRun fleet-00" in why for _, why in failed), failed
    assert rows(out) == [] and journal_lines(out) == []
