"""Joining a running stack from another process (issue 13): `wary up` prints its endpoint as
NAV_CONNECT=..., and `wary echo`, `wary topics`, `wary status` and `python -m common.health`
find the stack through that variable alone. Everything is real: the stack of compose.yaml
as processes, and the tools as a person would run them in a second terminal."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys

from tests.conftest import ROOT, start_up

# The contract's cmd_vel fields (CONTRACT.md, Messages) and the stack's services (compose.yaml).
CMD_VEL_FIELDS = {"seq", "stamp", "v", "w", "alpha", "unc_level", "risk_level", "reason"}
SERVICES = {"sim", "policy", "safety", "arbiter", "expert", "recorder", "trainer"}


def tool(*argv: str, env: dict | None = None, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout, env={**os.environ, **(env or {})})


def test_a_second_terminal_joins_the_running_stack_through_nav_connect(tmp_path):
    up, seen, endpoint = start_up(["--out", str(tmp_path), "--duration", "15"])
    assert endpoint and endpoint.startswith("unixsock-stream/"), seen
    try:
        join = {"NAV_CONNECT": endpoint}
        echo = tool("wary.cli", "echo", "nav/tb3/cmd_vel", "--count", "3", env=join)
        assert echo.returncode == 0, echo.stderr
        commands = [json.loads(line) for line in echo.stdout.splitlines()]
        assert len(commands) == 3 and all(CMD_VEL_FIELDS <= c.keys() for c in commands), echo.stdout
        assert [c["seq"] for c in commands] == sorted(c["seq"] for c in commands)

        topics = tool("wary.cli", "topics", "--seconds", "2", env=join)
        assert topics.returncode == 0, topics.stderr
        rows = {line.split()[0]: line.split() for line in topics.stdout.splitlines()[1:]}
        # The README's service table says who publishes what; the sim ticks at 5 Hz.
        assert rows["nav/tb3/scan"][-1] == "sim" and rows["nav/tb3/cmd_vel"][-1] == "arbiter"
        assert rows["nav/tb3/policy"][-1] == "policy" and rows["nav/tb3/risk"][-1] == "safety"
        assert 2.0 <= float(rows["nav/tb3/scan"][2]) <= 6.0, topics.stdout

        status = tool("wary.cli", "status", env=join)
        assert status.returncode == 0, status.stdout + status.stderr
        services = {line.split()[0]: line for line in status.stdout.splitlines()}
        assert set(services) == {f"tb3/{s}" for s in SERVICES}, status.stdout
        # The policy says how familiar the robot's surroundings were at its last scan (1 taught, 0 not).
        familiarity = re.search(r" familiarity=([0-9.]+)", services["tb3/policy"])
        assert familiarity and 0.0 <= float(familiarity.group(1)) <= 1.0, services["tb3/policy"]
        assert all(" ready " in line and "received=" in line and "rejected=0" in line
                   for line in services.values()), status.stdout

        health = tool("common.health", "arbiter", env=join)
        assert health.returncode == 0 and health.stdout.startswith("arbiter: "), health.stdout + health.stderr
    finally:
        out, _ = up.communicate(timeout=180)
    assert up.returncode == 0, (seen + out)[-4000:]
    seen += out
    # The status line while it ran: plain lines on a pipe, never rewritten in place.
    status_lines = re.findall(r"^wary +\| sim (\d+\.\d)/15 s  distance \d+\.\d\d m  collisions \d+  stops \d+  u ",
                              seen, re.M)
    assert len(status_lines) >= 2 and float(status_lines[-1]) > float(status_lines[0]), seen[-3000:]
    assert "\r" not in seen
    # The summary names what ran, how long it took and where its files are.
    run = next(p for p in tmp_path.iterdir() if p.is_dir())
    summary = seen.split("run summary")[-1]
    for row in ("world  +turtlebot3_world", r"mode  +full", r"seeds  +sim 0, policy 0", r"wall time.* \d+\.\d s",
                r"real-time factor.* \d\.\d\dx", rf"recording  +{re.escape(str(run / 'run.mcap'))}",
                r"model  +\S+driver\.pt"):
        assert re.search(row, summary), (row, summary)
    # The recorder said the run's file by its final name, and the echoed commands say each option once.
    assert f"into {run / 'run.mcap'}" in seen
    recorder = next(line for line in seen.splitlines() if line.startswith("recorder| $ "))
    assert recorder.count("--out") == 1 and f"--out={run}" in recorder
    sim = next(line for line in seen.splitlines() if line.startswith("sim     | $ "))
    assert sim.count("--world") == 1 and sim.count("--seed") == 1


def test_the_tools_without_a_stack_to_join_say_so_in_one_line():
    env = {k: v for k, v in os.environ.items() if k != "NAV_CONNECT"}
    for argv in (["echo", "nav/tb3/cmd_vel"], ["topics"], ["status"]):
        done = subprocess.run([sys.executable, "-m", "wary.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                              timeout=60, env=env)
        lines = done.stderr.strip().splitlines()
        assert done.returncode != 0 and len(lines) == 1 and "NAV_CONNECT" in lines[0], (argv, done.stderr)
