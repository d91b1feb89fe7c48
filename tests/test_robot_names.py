"""Contract v2: a robot name is one key segment (letters, digits, '_', '-'). Anything else is
refused at start, by every service and every wary command that takes --robot, with one line
and a non-zero exit, before a session opens or a run folder is made."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from common.keys import check_robot
from tests.conftest import ROOT

# The contract's list of what is refused: empty, '/', '*', '$', '?', '#'.
BAD = ["", "a/b", "a/*", "*", "$*", "x?y", "r#1", "tb 3"]


def run(argv: list[str], env: dict | None = None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={**os.environ, **(env or {})})


def refused_in_one_line(done: subprocess.CompletedProcess, name: str) -> None:
    lines = done.stderr.strip().splitlines()
    # The CLI's convention (docs/cli.md): `<program>: error: ...`, one line, exit 2.
    assert done.returncode == 2 and len(lines) == 1, (done.returncode, done.stderr)
    assert ": error: argument --robot: " in lines[0] and repr(name) in lines[0], done.stderr


@pytest.mark.parametrize("name", ["tb3", "tb3_0", "robot-7", "A"])
def test_plain_segments_are_robot_names(name):
    assert check_robot(name) == name


@pytest.mark.parametrize("name", BAD)
def test_anything_else_is_refused_naming_the_name(name):
    with pytest.raises(ValueError, match="one key segment"):
        check_robot(name)


@pytest.mark.parametrize("service", ["sim", "policy", "safety", "arbiter", "expert", "recorder", "trainer"])
def test_every_service_refuses_a_wildcard_robot(service, tmp_path):
    for name in ("a/*", ""):
        refused_in_one_line(run(["-m", f"services.{service}", "--robot", name]), name)
    # The environment's NAV_ROBOT is held to the same rule.
    refused_in_one_line(run(["-m", f"services.{service}"], env={"NAV_ROBOT": "$*"}), "$*")


@pytest.mark.parametrize("command", [
    ["up", "--lockstep", "--duration", "5"], ["collect", "--out", "OUT"], ["dagger", "--data", "x", "--out", "OUT"],
    ["soak", "--minutes", "1"], ["reproduce", "--quick", "--out", "OUT"]])
def test_every_wary_command_refuses_a_wildcard_robot_before_it_starts(command, tmp_path):
    argv = [a.replace("OUT", str(tmp_path / "out")) for a in command]
    if command[0] in ("up", "soak"):
        argv += ["--out", str(tmp_path / "runs")]
    refused_in_one_line(run(["-m", "wary.cli", *argv, "--robot", "a/*"]), "a/*")
    assert not any(tmp_path.iterdir()), "nothing is written for a refused robot name"


def test_health_and_replay_refuse_a_wildcard_robot(tmp_path):
    refused_in_one_line(run(["-m", "common.health", "sim", "--robot", "x?y"]), "x?y")
    refused_in_one_line(run(["-m", "wary.cli", "replay", str(tmp_path / "none.mcap"), "--robot", "r#1"]), "r#1")
