"""End to end: record a real lockstep run, replay its scans into a fresh safety service, and
turn the recording into a rerun file."""
from __future__ import annotations

import os
import subprocess
import sys

from common.recording import read_messages
from tests.conftest import ROOT
from tests.test_replay import rrd_rows


def test_recorded_lockstep_run_replays_into_a_fresh_stack(bus, robot, start_service, tmp_path):
    out = tmp_path / "rec"
    recorder = start_service("recorder", "--out", str(out), "--keys", f"nav/{robot}/**")
    safety = start_service("safety")
    start_service("expert")
    for name in ("recorder", "safety", "expert"):
        assert bus.alive(f"nav/{robot}/alive/{name}"), name
    sim = start_service("sim", "--world", "turtlebot3_world", "--lockstep", "--drive", "expert",
                        "--deadline", "2", "--duration", "3", "--seed", "1")
    assert sim.proc.wait(timeout=60) == 0, sim.log.read_text()
    assert recorder.stop() == 0, recorder.log.read_text()
    assert safety.stop() == 0
    [run] = [out / f for f in os.listdir(out)]

    recorded = {r.decode()["seq"]: r.decode() for r in read_messages(run, keys=f"nav/{robot}/risk")}
    scans = [r.decode()["seq"] for r in read_messages(run, keys=f"nav/{robot}/scan")]
    assert len(scans) >= 15 and set(scans) <= set(recorded)

    risks = bus.listen(f"nav/{robot}/risk")
    fresh = start_service("safety")
    assert bus.alive(f"nav/{robot}/alive/safety")
    proc = subprocess.run([sys.executable, "-m", "wary.cli", "replay", str(run), "--into-stack",
                           "--keys", f"nav/{robot}/scan", "--speed", "0", "--answer", "risk",
                           "--connect", bus.endpoint], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "not answered" not in proc.stderr, proc.stderr
    replayed = {}
    while not risks.empty():
        _, msg, _ = risks.get_nowait()
        replayed[msg["seq"]] = msg
    assert replayed == {seq: recorded[seq] for seq in scans}
    assert fresh.stop() == 0

    proc = subprocess.run([sys.executable, "-m", "wary.cli", "replay", str(run)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    rows = rrd_rows(run.with_suffix(".rrd"))
    assert rows["/world/obstacles"] == 1
    assert rows[f"/world/{robot}/scan"] == len(scans)
    assert rows[f"/plots/risk/{robot}/R"] == len(recorded)
    assert rows[f"/plots/v/{robot}/expert"] == len(list(read_messages(run, keys=f"nav/{robot}/expert")))
