"""End to end: record a real lockstep run, replay its scans into fresh services, and turn the
recording into a rerun file."""
from __future__ import annotations

import os
import subprocess
import sys

from common.recording import read_messages
from tests.conftest import ROOT
from tests.test_replay import rrd_rows
from tests.test_up import only_run, wary_up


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


def test_replayed_scans_reproduce_the_recorded_commands_exactly(bus, robot, start_service, tmp_path):
    """The regression test of the stack on a real recording: a lockstep run of the whole stack,
    its scans replayed into a fresh policy (same dropout seed) + safety + arbiter, gives the
    same cmd_vel stream, message for message, field for field."""
    # A generous arbiter deadline both times: a stale stop on a busy machine is a timing fact,
    # not a property of the recording, and would make the two streams differ.
    policy, arbiter = "-m services.policy --seed 7", "-m services.arbiter --mode full --deadline 2"
    done = wary_up(tmp_path / "runs", "--lockstep", "--duration", "10", "--robot", robot,
                   "--replace", f"policy={sys.executable} {policy}",
                   "--replace", f"arbiter={sys.executable} {arbiter}")
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    run = only_run(tmp_path / "runs") / "run.mcap"
    recorded = [r.decode() for r in read_messages(run, keys=f"nav/{robot}/cmd_vel")]
    scans = [r.decode()["seq"] for r in read_messages(run, keys=f"nav/{robot}/scan")]
    assert len(scans) >= 50 and [c["seq"] for c in recorded] == scans
    assert len({(c["v"], c["w"]) for c in recorded}) > 10, "the policy drove, it did not just stop"

    commands = bus.listen(f"nav/{robot}/cmd_vel")
    start_service("policy", *policy.split()[2:])
    start_service("safety")
    start_service("arbiter", *arbiter.split()[2:])
    for name in ("policy", "safety", "arbiter"):
        assert bus.alive(f"nav/{robot}/alive/{name}"), name
    proc = subprocess.run([sys.executable, "-m", "wary.cli", "replay", str(run), "--into-stack",
                           "--keys", f"nav/{robot}/scan", "--speed", "0", "--connect", bus.endpoint],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0 and "not answered" not in proc.stderr, proc.stderr
    replayed = []
    while not commands.empty():
        replayed.append(commands.get_nowait()[1])
    assert replayed == recorded
