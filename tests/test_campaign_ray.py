"""`wary campaign --ray ADDRESS` against a local Ray head that the test starts and stops:
the same rows as the local pool's, journaled and resumable the same way."""
from __future__ import annotations

import csv
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest
from conftest import ROOT

MATRIX = ["--worlds", "turtlebot3_world", "--policy", "straight", "--seeds", "0-1", "--duration", "3"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def ray_head(monkeypatch):
    """`ray start --head --block` in a session of its own, with a token of its own (Ray 2.61
    refuses to start a head without one); stopped by its process group."""
    monkeypatch.setenv("RAY_AUTH_MODE", "token")
    monkeypatch.setenv("RAY_AUTH_TOKEN", secrets.token_hex(32))
    temp = tempfile.mkdtemp(prefix="ray", dir="/tmp")   # Ray's socket paths must stay short
    port = _free_port()      # an ephemeral port: outside the range Ray keeps for its workers
    ray = Path(sys.executable).with_name("ray")
    head = subprocess.Popen([str(ray), "start", "--head", "--block", f"--port={port}", "--num-cpus=2",
                             "--include-dashboard=false", "--disable-usage-stats", f"--temp-dir={temp}"],
                            cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    address = f"127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 120
        while True:
            up = subprocess.run([str(ray), "status", f"--address={address}"], capture_output=True, text=True)
            if up.returncode == 0:
                break
            assert head.poll() is None and time.monotonic() < deadline, "the Ray head did not come up"
            time.sleep(1)
        yield address
    finally:
        # SIGTERM leaves `ray start --block` and its GCS up for good: they are killed whole.
        os.killpg(head.pid, signal.SIGKILL)
        head.wait()
        shutil.rmtree(temp, ignore_errors=True)


def rows(out: Path) -> list[dict]:
    with open(out / "results.csv", newline="") as f:
        return [{k: v for k, v in r.items() if k != "wall_s"} for r in csv.DictReader(f)]


def campaign(out: Path, *extra) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wary.cli", "campaign", *MATRIX, "--out", str(out), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=400)


def test_a_campaign_on_a_local_ray_head_gives_the_local_pools_rows(tmp_path, ray_head):
    on_ray = campaign(tmp_path / "ray", "--ray", ray_head)
    assert on_ray.returncode == 0, on_ray.stderr[-3000:]
    assert "2 runs, 6 simulated s in" in on_ray.stdout
    local = campaign(tmp_path / "local", "--workers", "2")
    assert local.returncode == 0, local.stderr[-3000:]
    assert rows(tmp_path / "ray") == rows(tmp_path / "local") and len(rows(tmp_path / "local")) == 2
    for r in rows(tmp_path / "ray"):
        assert (tmp_path / "ray" / r["recording"]).stat().st_size > 0
    again = campaign(tmp_path / "ray", "--ray", ray_head)     # all journaled: nothing runs
    assert again.returncode == 0 and "0 runs, 0 simulated s" in again.stdout


def test_no_cluster_at_the_address_is_one_line(tmp_path):
    run = campaign(tmp_path / "c", "--ray", f"127.0.0.1:{_free_port()}")
    assert run.returncode == 2 and "no Ray cluster at 127.0.0.1:" in run.stderr, run.stderr[-2000:]
