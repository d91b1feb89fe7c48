"""Keyboard teleop: TurtleBot3 teleop_key's bindings, as a pure key -> command function."""
from __future__ import annotations

import subprocess
import sys

import pytest
from conftest import ROOT

from common.robot import MAX_V, MAX_W
from services.expert.teleop import BANNER, TeleopCommand, apply_key


def press(keys: str, cmd: TeleopCommand = TeleopCommand()) -> TeleopCommand:
    for key in keys:
        cmd = apply_key(cmd, key) or cmd
    return cmd


def test_w_x_step_linear_velocity_by_a_centimetre_per_second():
    assert press("www") == TeleopCommand(0.03, 0.0)
    assert press("wwwx") == TeleopCommand(0.02, 0.0)
    assert press("xx") == TeleopCommand(-0.02, 0.0)


def test_a_d_step_angular_velocity_by_a_tenth():
    assert press("aaa") == TeleopCommand(0.0, 0.3)
    assert press("aaad") == TeleopCommand(0.0, 0.2)
    assert press("dd") == TeleopCommand(0.0, -0.2)


@pytest.mark.parametrize("stop", [" ", "s"])
def test_space_and_s_force_a_stop(stop):
    assert press("wwwaa" + stop) == TeleopCommand(0.0, 0.0)


def test_limits_are_the_burgers():
    assert press("w" * 40) == TeleopCommand(MAX_V, 0.0)
    assert press("x" * 40) == TeleopCommand(-MAX_V, 0.0)
    assert press("a" * 40) == TeleopCommand(0.0, MAX_W)
    assert press("d" * 40) == TeleopCommand(0.0, -MAX_W)


def test_many_presses_stay_on_the_step_grid():
    assert press("a" * 7 + "d" * 4).w == 0.3
    assert press("w" * 17 + "x" * 9).v == 0.08


def test_other_keys_mean_nothing():
    assert apply_key(TeleopCommand(0.1, 0.2), "q") is None


def test_banner_and_status_line_read_like_teleop_key():
    assert "w/x : increase/decrease linear velocity" in BANNER and "space key, s : force stop" in BANNER
    assert TeleopCommand(0.05, -0.3).describe() == "currently:\tlinear velocity 0.05\t angular velocity -0.3"


def test_teleop_without_a_terminal_fails_clearly():
    proc = subprocess.run([sys.executable, "-m", "services.expert", "--teleop"], cwd=ROOT,
                          stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60)
    assert proc.returncode != 0
    assert "not a TTY" in proc.stderr
