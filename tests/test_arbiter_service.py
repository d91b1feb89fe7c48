"""The arbiter service over real Zenoh: pairing by seq, stale and invalid stops, bounds, modes."""
import math
import subprocess
import sys
import time

import msgpack
from conftest import ROOT, take


def scan(seq):
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 4,
            "range_min": 0.12, "range_max": 3.5, "ranges": b"\x00\x00\x80\x7f" * 4}


def policy(seq, v=0.2, w=1.0, u=0.05):
    return {"seq": seq, "stamp": seq * 0.2, "v": v, "w": w, "sigma_v": u or 0.0, "sigma_w": 0.0,
            "u": u, "samples": 20, "model": "t", "infer_ms": 1.0}


def risk(seq, r=0.0):
    return {"seq": seq, "stamp": seq * 0.2, "risk": r, "level": "low", "min_range": 1.0,
            "bearing": 0.0, "profile": "paper"}


def send(bus, robot, **msgs):
    for name, msg in msgs.items():
        bus.put(f"nav/{robot}/{name}", msg)


MALFORMED = [b"\xc1", msgpack.packb("x"), msgpack.packb({"seq": -1, "stamp": 0.0}),
             msgpack.packb({**policy(1), "v": math.inf}), msgpack.packb({**risk(1), "level": "huge"})]


def test_full_mode_end_to_end(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/cmd_vel")
    svc = start_service("arbiter", "--deadline", "0.3")
    assert bus.alive(f"nav/{robot}/alive/arbiter")

    send(bus, robot, scan=scan(1), policy=policy(1, u=0.12), risk=risk(1, r=0.9))
    m = take(out, lambda m: m["seq"] == 1)
    assert (m["reason"], m["alpha"], m["unc_level"], m["risk_level"]) == ("ok", 0.2, "medium", "high")
    assert abs(m["v"] - 0.04) < 1e-12 and abs(m["w"] - 0.2) < 1e-12 and m["stamp"] == 0.2
    assert (m["v_policy"], m["w_policy"]) == (0.2, 1.0)

    send(bus, robot, policy=policy(2), risk=risk(2))       # before their scan
    time.sleep(0.05)
    send(bus, robot, scan=scan(2))
    assert take(out, lambda m: m["seq"] == 2)["reason"] == "ok"

    send(bus, robot, scan=scan(3), risk=risk(3))             # the policy never comes
    m = take(out, lambda m: m["seq"] == 3)
    assert (m["reason"], m["v"], m["w"], m["alpha"]) == ("stale", 0.0, 0.0, 0.0)

    send(bus, robot, scan=scan(4), policy=policy(4, u=None), risk=risk(4))
    m = take(out, lambda m: m["seq"] == 4)
    assert (m["reason"], m["v"], m["alpha"]) == ("invalid", 0.0, 0.0)

    # A flood of inputs with no scan: no command, and the buffer stays bounded.
    for seq in range(100, 200):
        send(bus, robot, policy=policy(seq))
    for payload in MALFORMED:
        for name in ("scan", "policy", "risk"):
            bus.put(f"nav/{robot}/{name}", payload)
    send(bus, robot, scan=scan(5), policy=policy(5), risk=risk(5))
    assert take(out, lambda m: m["seq"] == 5)["reason"] == "ok", "still answering"
    assert take(out, lambda m: m["seq"] >= 100, timeout=0.5) is None

    st = bus.query(f"nav/{robot}/arbiter/status")
    assert (st["mode"], st["deadline"], st["ok"], st["stale"], st["invalid"]) == ("full", 0.3, 3, 1, 1)
    # Every flood policy and malformed payload is accounted for: shed by an input ring,
    # rejected, evicted from the early buffer, or still waiting there (at most 32).
    assert st["rejected"] + st["dropped"] + st["dropped_seqs"] + st["early_inputs"] == 100 + 3 * len(MALFORMED)
    assert st["rejected"] > 0 and st["early_inputs"] <= 32
    assert st["last_seq"] == 5 and st["published"] == 5
    assert svc.stop() == 0


# The seed's matrix (README.md, CONTRACT.md), rows u low/medium/high, columns risk
# low/medium/high, and a u and a risk inside each level (thresholds u 0.10 / 0.15, risk
# 0.50 / 0.85).
SEED_MATRIX = ((1.0, 0.8, 0.5), (0.6, 0.4, 0.2), (0.3, 0.2, 0.0))
U_IN = {"low": 0.05, "medium": 0.12, "high": 0.20}
RISK_IN = {"low": 0.30, "medium": 0.60, "high": 0.90}


def test_every_cell_of_the_seed_matrix_over_the_bus(bus, robot, start_service):
    """The arbiter as the stack starts it (no options: full mode, the shield on, the seed's
    matrix). Clear scans, all beams +inf, leave the shield nothing to change."""
    out = bus.listen(f"nav/{robot}/cmd_vel")
    svc = start_service("arbiter")
    assert bus.alive(f"nav/{robot}/alive/arbiter"), svc.output()
    seq = 0
    for row, ul in enumerate(("low", "medium", "high")):
        for col, rl in enumerate(("low", "medium", "high")):
            seq += 1
            # Inputs first, then the scan: the tick closes on the scan's arrival, whatever
            # the machine's load does to the 0.1 s deadline.
            send(bus, robot, policy=policy(seq, v=0.2, w=-1.0, u=U_IN[ul]), risk=risk(seq, r=RISK_IN[rl]))
            send(bus, robot, scan=scan(seq))
            m = take(out, lambda m, s=seq: m["seq"] == s)
            alpha = SEED_MATRIX[row][col]
            assert m is not None, (ul, rl, svc.output())
            assert (m["reason"], m["unc_level"], m["risk_level"], m["alpha"]) == ("ok", ul, rl, alpha), m
            assert abs(m["v"] - alpha * 0.2) < 1e-12 and abs(m["w"] + alpha * 1.0) < 1e-12, m
            assert (m["shield"], m["v_policy"], m["w_policy"]) == ("none", 0.2, -1.0)
    assert svc.stop() == 0


def test_modes_and_a_matrix_file(bus, robot, start_service, tmp_path):
    matrix = tmp_path / "matrix.yaml"
    matrix.write_text("factors: [[1.0, 0.7, 0.3], [0.6, 0.4, 0.2], [0.3, 0.2, 0.0]]\n")
    runs = [("safety", ["--matrix", str(matrix)], 0.3, "none"),   # the file's low-u, high-risk cell
            ("passthrough", [], 1.0, "none")]
    outs, svcs = {}, {}
    for mode, extra, _, _ in runs:
        rb = f"{robot}{mode}"
        outs[mode] = bus.listen(f"nav/{rb}/cmd_vel")
        svcs[mode] = start_service("arbiter", "--mode", mode, *extra, robot=rb)
    for mode, _, alpha, unc_level in runs:
        rb = f"{robot}{mode}"
        assert bus.alive(f"nav/{rb}/alive/arbiter")
        # Deterministic policy (u nil) is fine where uncertainty is not used.
        send(bus, rb, scan=scan(7), policy=policy(7, u=None), risk=risk(7, r=1.0))
        m = take(outs[mode], lambda m: m["seq"] == 7)
        assert (m["reason"], m["alpha"], m["unc_level"], m["risk_level"]) == ("ok", alpha, unc_level, "high")
        assert bus.query(f"nav/{rb}/arbiter/status")["mode"] == mode
    for svc in svcs.values():
        assert svc.stop() == 0


def test_bad_options_are_one_line_errors_before_zenoh(tmp_path):
    bad = tmp_path / "m.json"
    bad.write_text('{"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.2]]}')
    for args, says in [(["--matrix", str(bad)], "factors must be 3 rows of 3 numbers"),
                       (["--deadline", "-1"], "--deadline must be a positive number")]:
        done = subprocess.run([sys.executable, "-m", "services.arbiter", *args], cwd=ROOT,
                              capture_output=True, text=True, timeout=20)
        lines = done.stderr.strip().splitlines()
        assert done.returncode == 2 and len(lines) == 1 and says in lines[0], done.stderr


def wall_scan(seq, gap_from_sensor):
    """360 beams of a flat wall across the path, `gap_from_sensor` metres ahead of the LiDAR."""
    import numpy as np
    angles = np.arange(360) * 2 * math.pi / 360
    c = np.cos(angles)
    with np.errstate(divide="ignore"):
        r = np.where(c > 1e-9, gap_from_sensor / c, np.inf)
    r[r > 3.5] = np.inf
    return {**scan(seq), "angle_increment": 2 * math.pi / 360, "ranges": r.astype("<f4").tobytes()}


def test_the_shield_is_on_by_default_and_one_flag_away(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/cmd_vel")
    svc = start_service("arbiter", "--deadline", "0.3")
    assert bus.alive(f"nav/{robot}/alive/arbiter")
    # A clear scan: the matrix's command unchanged, and the version-2 fields.
    send(bus, robot, scan=scan(1), policy=policy(1, v=0.2, w=0.0, u=0.05), risk=risk(1))
    m = take(out, lambda m: m["seq"] == 1)
    assert (m["v"], m["w"], m["shield"], m["ttc"]) == (0.2, 0.0, "none", math.inf)
    # A wall 0.02 m past the hull's front (the hull reaches 0.07 m ahead of the LiDAR): the
    # robot cannot stop in time from 0.2 m/s, whatever the matrix says (u and risk low).
    send(bus, robot, scan=wall_scan(2, 0.09), policy=policy(2, v=0.2, w=0.0, u=0.05), risk=risk(2))
    m = take(out, lambda m: m["seq"] == 2)
    assert m["reason"] == "ok" and m["alpha"] == 1.0 and m["shield"] != "none"
    assert m["v"] < 0.05 and m["ttc"] < 0.2 and m["v_policy"] == 0.2
    st = bus.query(f"nav/{robot}/arbiter/status")
    assert st["shield"] == "on" and st["shielded"]["none"] == 1 and sum(st["shielded"].values()) == 2
    assert svc.stop() == 0

    off = start_service("arbiter", "--deadline", "0.3", "--shield", "off")
    assert bus.alive(f"nav/{robot}/alive/arbiter")
    send(bus, robot, scan=wall_scan(3, 0.09), policy=policy(3, v=0.2, w=0.0, u=0.05), risk=risk(3))
    m = take(out, lambda m: m["seq"] == 3)
    assert (m["v"], m["alpha"], m["shield"]) == (0.2, 1.0, "none")
    # Off, the command is the seed's, and its ttc still says where it leads: the 0.02 m
    # gap at 0.2 m/s.
    assert abs(m["ttc"] - 0.02 / 0.2) < 0.02
    assert off.stop() == 0


def test_a_bad_shield_option_is_one_line():
    proc = subprocess.run([sys.executable, "-m", "services.arbiter", "--shield", "maybe"],
                          cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == ["error: --shield must be on or off, got 'maybe'"]


def hold_at_a_wall(bus, robot, out, seqs):
    """A tick per seq (stamps 0.2 s apart): a wall 0.03 m past the hull's front, the policy
    asking 0.2 m/s into it; the commands, in order."""
    got = []
    for seq in seqs:
        send(bus, robot, policy=policy(seq, v=0.2, w=0.0, u=0.05), risk=risk(seq))
        send(bus, robot, scan=wall_scan(seq, 0.10))
        got.append(take(out, lambda m, s=seq: m["seq"] == s))
    return got


def test_the_recovery_is_on_by_default_and_rides_with_the_shield(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/cmd_vel")
    svc = start_service("arbiter", "--deadline", "0.3", "--stuck-after", "1.0")
    assert bus.alive(f"nav/{robot}/alive/arbiter")
    got = hold_at_a_wall(bus, robot, out, range(1, 9))
    # Held (the shield stops it) from seq 1, stamp 0.2: stuck 1.0 s later, at seq 6. The wall
    # is 0.10 m off the LiDAR (front blocked) and nothing behind it: it backs up first.
    assert [m["recovery_event"] for m in got] == ["none"] * 5 + ["start", "none", "none"]
    assert [m["recovery"] for m in got] == ["none"] * 5 + ["backup"] * 3
    assert all((m["v"], m["shield"]) == (0.0, "stop") for m in got[:5])
    assert all((m["v"], m["w"], m["v_policy"]) == (-0.1, 0.0, 0.2) for m in got[5:])
    st = bus.query(f"nav/{robot}/arbiter/status")
    assert (st["recovery"], st["stuck_after"], st["recoveries"], st["recovering"], st["gave_up"]) == \
        ("on", 1.0, 1, 1, 0)
    assert svc.stop() == 0
    # With the shield off there is none (the seed's arbiter); --recovery off is the arbiter
    # without it: neither adds a field.
    for args in (["--shield", "off"], ["--recovery", "off"]):
        other = start_service("arbiter", "--deadline", "0.3", "--stuck-after", "1.0", *args)
        assert bus.alive(f"nav/{robot}/alive/arbiter")
        got = hold_at_a_wall(bus, robot, out, range(100, 108))
        assert not any("recovery" in m or "recovery_event" in m for m in got), args
        assert all(m["v"] == (0.2 if args[0] == "--shield" else 0.0) for m in got), args
        assert bus.query(f"nav/{robot}/arbiter/status")["recovery"] == "off"
        assert other.stop() == 0
