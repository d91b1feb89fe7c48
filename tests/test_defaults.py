"""The defaults the stack runs with: each service started with compose.yaml's own command
(what `docker compose up` and `wary up` run, no test options added), over real Zenoh.

Expected values are the documented ones, written here as literals (README.md, CONTRACT.md,
the services' READMEs): the arbiter's 0.1 s deadline, the sim's 0.5 s command timeout and
1.0 s lockstep deadline, the recorder's 0.5 s flush, the Burger's 0.22 m/s and 2.84 rad/s.
Timings are asserted only as bounds with the margins of a loaded 2-core machine.
"""
from __future__ import annotations

import math
import os
import statistics
import struct
import time

import yaml

from tests.conftest import ROOT, take

COMPOSE = yaml.safe_load((ROOT / "compose.yaml").read_text())["services"]
ARBITER_DEADLINE_S = 0.1
SIM_CMD_TIMEOUT_S = 0.5
SIM_LOCKSTEP_DEADLINE_S = 1.0
RECORDER_FLUSH_S = 0.5
MAX_V, MAX_W = 0.22, 2.84


def compose_args(name: str) -> list[str]:
    """The service's options in compose.yaml, after `python -m services.<name>`."""
    command = COMPOSE[name]["command"]
    assert command[:3] == ["python", "-m", f"services.{name}"], command
    return command[3:]


def scan(seq, beams=360):
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / beams,
            "range_min": 0.12, "range_max": 3.5, "ranges": struct.pack(f"<{beams}f", *([math.inf] * beams))}


def policy(seq, v=0.2, w=0.0, u=0.05):
    return {"seq": seq, "stamp": seq * 0.2, "v": v, "w": w, "sigma_v": u, "sigma_w": 0.0, "u": u,
            "samples": 20, "model": "t", "infer_ms": 1.0}


def risk(seq, r=0.0):
    return {"seq": seq, "stamp": seq * 0.2, "risk": r, "level": "low", "min_range": 3.5, "bearing": 0.0,
            "profile": "footprint"}


def cmd_vel(seq, v, w=0.0):
    return {"seq": seq, "stamp": seq * 0.2, "v": v, "w": w, "alpha": 1.0, "unc_level": "low",
            "risk_level": "low", "reason": "ok", "v_policy": v, "w_policy": w}


def test_the_arbiter_runs_with_a_tenth_of_a_second_deadline_and_the_burger_limits(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/cmd_vel")
    svc = start_service("arbiter", *compose_args("arbiter"))
    assert bus.alive(f"nav/{robot}/alive/arbiter"), svc.output()
    st = bus.query(f"nav/{robot}/arbiter/status")
    assert (st["deadline"], st["mode"], st["shield"], st["matrix"]) == (ARBITER_DEADLINE_S, "full", "on", "seed")

    # A policy 0.3 s after its scan is three deadlines late: the command is a stale stop,
    # sent no sooner than the deadline after the scan (bound below: exact; above: loaded).
    sent = time.monotonic()
    bus.put(f"nav/{robot}/scan", scan(1))
    bus.put(f"nav/{robot}/risk", risk(1))
    m = take(out, lambda m: m["seq"] == 1, timeout=2.0)
    waited = time.monotonic() - sent
    time.sleep(max(0.0, 0.3 - waited))
    bus.put(f"nav/{robot}/policy", policy(1))
    assert m is not None and (m["reason"], m["v"], m["w"], m["alpha"]) == ("stale", 0.0, 0.0, 0.0), m
    assert ARBITER_DEADLINE_S <= waited < ARBITER_DEADLINE_S + 0.5, waited

    # The robot's limits: a policy beyond them, at u and risk low, is clamped to them.
    bus.put(f"nav/{robot}/policy", policy(2, v=1.0, w=-9.0))
    bus.put(f"nav/{robot}/risk", risk(2))
    bus.put(f"nav/{robot}/scan", scan(2))
    m = take(out, lambda m: m["seq"] == 2)
    assert (m["reason"], m["alpha"], m["v"], m["w"]) == ("ok", 1.0, MAX_V, -MAX_W), m
    assert svc.stop() == 0


def test_the_sim_stops_half_a_second_after_its_last_command_and_keeps_to_the_limits(bus, robot, start_service):
    scans, odom = bus.listen(f"nav/{robot}/scan"), bus.listen(f"nav/{robot}/odom")
    svc = start_service("sim", *compose_args("sim"))      # wall clock at 5 Hz, cmd_vel
    assert take(scans, timeout=60) is not None, svc.output()
    # Ask for more than the Burger can: 1 m/s straight on. The sim holds it to 0.22 m/s.
    speeds = []
    for _ in range(15):
        s = take(scans, timeout=5)
        bus.put(f"nav/{robot}/cmd_vel", cmd_vel(s["seq"], 1.0))
        o = take(odom, lambda m, q=s["seq"]: m["seq"] == q)
        speeds.append(o["v"])
    last_command = time.monotonic()
    assert max(speeds) <= MAX_V + 0.005 and speeds[-1] >= MAX_V - 0.01, speeds
    # No command from now on: within the timeout plus braking (0.22 s at 1 m/s^2) plus a
    # period or two of a loaded machine, the robot stands.
    stopped = take(odom, lambda m: abs(m["v"]) < 0.01, timeout=10)
    stood_after = time.monotonic() - last_command
    assert stopped is not None and stood_after < SIM_CMD_TIMEOUT_S + 0.25 + 1.0, stood_after
    assert svc.stop() == 0


def test_the_lockstep_sim_waits_a_second_for_each_command(bus, robot, start_service):
    scans = bus.listen(f"nav/{robot}/scan")
    # `wary up --lockstep` adds --lockstep and nothing else to the sim's compose command.
    svc = start_service("sim", *compose_args("sim"), "--lockstep")
    first = take(scans, timeout=60)
    assert first is not None, svc.output()
    arrivals = [time.monotonic()]
    for _ in range(2):
        assert take(scans, timeout=10) is not None
        arrivals.append(time.monotonic())
    gaps = [b - a for a, b in zip(arrivals, arrivals[1:])]
    # No command ever comes, so each scan waits out the deadline (delivery jitter aside).
    assert all(SIM_LOCKSTEP_DEADLINE_S - 0.1 <= g < SIM_LOCKSTEP_DEADLINE_S + 2.0 for g in gaps), gaps
    st = bus.query(f"nav/{robot}/sim/status")
    assert st["missed"] >= 2 and st["commands"] == 0, st
    assert svc.stop() == 0


def test_the_recorder_writes_its_chunk_every_half_second(bus, robot, start_service, tmp_path):
    args = compose_args("recorder")
    out = tmp_path / "runs"
    args[args.index("--out") + 1] = str(out)
    rec = start_service("recorder", *args)
    assert bus.alive(f"nav/{robot}/alive/recorder"), rec.output()
    [name] = os.listdir(out)
    path = out / name
    # Scans at about 50 Hz for 3 s; the file grows only when a chunk is written.
    grew, size = [], path.stat().st_size
    end, seq, next_put = time.monotonic() + 3.0, 0, time.monotonic()
    while time.monotonic() < end:
        now = time.monotonic()
        if now >= next_put:
            bus.put(f"nav/{robot}/scan", scan(seq))
            seq, next_put = seq + 1, next_put + 0.02
        new = path.stat().st_size
        if new != size:
            grew.append(now)
            size = new
        time.sleep(0.005)
    intervals = [b - a for a, b in zip(grew, grew[1:])]
    assert len(intervals) >= 3, grew
    assert RECORDER_FLUSH_S - 0.1 <= statistics.median(intervals) <= RECORDER_FLUSH_S + 0.2, intervals
    assert rec.stop() == 0
