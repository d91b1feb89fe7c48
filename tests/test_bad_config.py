"""Bad configuration: a clear one-line error and a non-zero exit before anything starts.

Already shown elsewhere, not repeated here (see docs/reliability.md): a malformed world
file, an unknown world, a bad spawn or rate (test_sim_service), a model file whose card
does not match its weights or that is missing (test_policy_service), a decision matrix of
the wrong shape and a bad --deadline (test_arbiter_service), an unknown --risk-profile
(test_safety_service), an unknown service for `wary up` (test_up).
"""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

# An endpoint nothing listens on, given to the cases that must fail before Zenoh: a service
# that got as far as opening a session would fail differently (the --connect error).
NOBODY = "tcp/127.0.0.1:9"


def run(service: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", f"services.{service}", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=120, env={**os.environ, "NAV_LOG": "ERROR"})


def one_line_error(done: subprocess.CompletedProcess) -> str:
    lines = done.stderr.strip().splitlines()
    assert done.returncode != 0 and len(lines) == 1 and lines[0].startswith("error:"), \
        (done.returncode, done.stderr)
    return lines[0]


def test_missing_world_file(tmp_path):
    missing = tmp_path / "nowhere.xml"
    line = one_line_error(run("sim", "--world", str(missing), "--connect", NOBODY))
    assert str(missing) in line and "does not exist" in line


def test_world_file_that_is_not_a_world(tmp_path):
    # Well-formed MJCF that MuJoCo rejects, and a file that is not XML at all.
    for name, text in [("bad_attr.xml", '<mujoco><worldbody><geom type="box" size="a b c"/></worldbody></mujoco>'),
                       ("binary.xml", "\x00\x01\x02")]:
        path = tmp_path / name
        path.write_text(text)
        assert str(path) in one_line_error(run("sim", "--world", str(path), "--connect", NOBODY))


@pytest.mark.parametrize("factors,says", [
    ([[1.2, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, 0.0]], "factors[0][0] = 1.2 is outside [0, 1]"),
    ([[1.0, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, -0.1]], "factors[2][2] = -0.1 is outside [0, 1]"),
    ([[1.0, 0.8, 0.5, 0.1], [0.6, 0.4, 0.2, 0.1], [0.3, 0.2, 0.0, 0.0]], "factors must be 3 rows of 3 numbers"),
])
def test_decision_matrix_out_of_range_or_wrong_shape(tmp_path, factors, says):
    path = tmp_path / "matrix.yaml"
    path.write_text(f"factors: {factors}\n")
    line = one_line_error(run("arbiter", "--matrix", str(path), "--connect", NOBODY))
    assert str(path) in line and says in line


def test_unknown_mode():
    line = one_line_error(run("arbiter", "--mode", "yolo", "--connect", NOBODY))
    assert "'yolo'" in line and "full" in line


def test_unreachable_connect_endpoints_are_named(tmp_path):
    """Every service, started against endpoints nothing listens on, exits naming them."""
    dead_sock = f"unixsock-stream/{tmp_path}/nobody.sock"
    cases = {"sim": ["--world", "empty"], "policy": [], "safety": [], "arbiter": [], "expert": [],
             "recorder": ["--out", str(tmp_path / "rec")]}
    procs = {name: subprocess.Popen([sys.executable, "-m", f"services.{name}", *args, "--connect", NOBODY,
                                     "--connect", dead_sock], cwd=ROOT, stdout=subprocess.PIPE,
                                    stderr=subprocess.PIPE, text=True, env={**os.environ, "NAV_LOG": "ERROR"})
             for name, args in cases.items()}
    for name, proc in procs.items():
        _, err = proc.communicate(timeout=120)
        lines = err.strip().splitlines()
        assert proc.returncode != 0 and len(lines) == 1, (name, proc.returncode, err)
        assert lines[0].startswith("error: --connect: cannot reach") and NOBODY in lines[0] \
            and dead_sock in lines[0], (name, err)
    assert not (tmp_path / "rec").exists() or not any((tmp_path / "rec").iterdir()), "no file started"
