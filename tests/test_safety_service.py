"""The safety service over real Zenoh: scan in, risk out, malformed scans rejected."""
import math
import queue
import subprocess
import sys
import time

import msgpack
import numpy as np
from conftest import ROOT, take

N = 360


def scan(seq, ranges, range_min=0.12, range_max=3.5, angle_min=0.0):
    ranges = np.asarray(ranges, dtype="<f4")
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": angle_min,
            "angle_increment": 2 * math.pi / ranges.size, "range_min": range_min,
            "range_max": range_max, "ranges": ranges.tobytes()}


def wall_ahead(dist, n=N):
    r = np.full(n, np.inf)
    r[0] = dist
    return r


MALFORMED = [b"\xc1", msgpack.packb([1, 2]), msgpack.packb({"seq": 1}),
             msgpack.packb({**scan(1, wall_ahead(1.0)), "ranges": b"\x00" * 5}),
             msgpack.packb({**scan(1, wall_ahead(1.0)), "range_min": 4.0}),
             msgpack.packb({**scan(1, wall_ahead(1.0)), "stamp": math.nan})]


def test_default_footprint_profile_end_to_end(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/risk")
    svc = start_service("safety")
    assert bus.alive(f"nav/{robot}/alive/safety")
    # 0.15 m ahead: the paper's bands would say 0.1 low; 0.08 m beyond the hull is medium.
    bus.put(f"nav/{robot}/scan", scan(3, wall_ahead(0.15)))
    m = take(out, lambda m: m["seq"] == 3)
    assert m["stamp"] == 3 * 0.2 and m["profile"] == "footprint"
    assert (m["risk"], m["level"]) == (0.5, "medium")
    assert abs(m["min_range"] - 0.15) < 1e-6 and m["bearing"] == 0.0
    # Another beam count, another start angle, a -inf beam.
    r = np.full(90, 3.0)
    r[45] = -np.inf
    bus.put(f"nav/{robot}/scan", scan(4, r, angle_min=-math.pi))
    m = take(out, lambda m: m["seq"] == 4)
    assert (m["risk"], m["level"], m["min_range"]) == (1.0, "high", 0.0)
    assert abs(m["bearing"]) < 1e-9

    for payload in MALFORMED:
        bus.put(f"nav/{robot}/scan", payload)
    bus.put(f"nav/{robot}/scan", scan(5, wall_ahead(3.0)))
    assert take(out, lambda m: m["seq"] == 5)["risk"] == 0.0, "still answering after malformed scans"
    st = bus.query(f"nav/{robot}/safety/status")
    assert st["rejected"] == len(MALFORMED) and st["published"] == 3 and st["last_seq"] == 5
    assert st["profile"] == "footprint"
    assert svc.stop() == 0


def test_paper_profile_and_sensor_fault(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/risk")
    svc = start_service("safety", "--risk-profile", "paper")
    assert bus.alive(f"nav/{robot}/alive/safety")
    bus.put(f"nav/{robot}/scan", scan(1, wall_ahead(0.07), range_min=0.01))
    m = take(out, lambda m: m["seq"] == 1)
    assert (m["risk"], m["level"], m["profile"]) == (0.5, "medium", "paper")
    nan_scan = np.full(N, 3.0)
    nan_scan[:37] = np.nan
    bus.put(f"nav/{robot}/scan", scan(2, nan_scan))
    m = take(out, lambda m: m["seq"] == 2)
    assert (m["risk"], m["level"]) == (1.0, "high")
    assert bus.query(f"nav/{robot}/safety/status")["sensor_faults"] == 1
    assert svc.stop() == 0


def test_unknown_profile_is_a_one_line_error_before_zenoh():
    done = subprocess.run([sys.executable, "-m", "services.safety", "--risk-profile", "gazebo"],
                          cwd=ROOT, capture_output=True, text=True, timeout=20)
    assert done.returncode != 0
    assert done.stderr.strip().splitlines() == [
        "error: unknown risk profile 'gazebo' (known: footprint, paper)"]


def test_a_fleet_flooded_with_made_up_robots_serves_the_first_1024_and_stays_bounded(bus, robot, start_service):
    """An attacker (or a bug) publishing scans under ever new robot names must not grow a
    --fleet service's per-robot state without bound: the runtime admits 1,024 robots
    (common/runtime.py FLEET_ROBOTS), rejects the rest by name, and the admitted still get
    their answers."""
    risks = bus.listen("nav/*/risk")
    svc = start_service("safety", "--fleet")
    assert bus.alive(f"nav/{robot}/alive/safety", 30), svc.output()
    names = [f"{robot}x{i}" for i in range(1100)]
    for name in names:
        bus.put(f"nav/{name}/scan", scan(1, wall_ahead(1.0)))
    end, answered = time.time() + 60, set()
    while time.time() < end and len(answered) < 1024:
        try:
            key, _, _ = risks.get(timeout=1.0)
        except queue.Empty:
            continue
        answered.add(key.split("/")[1])
    time.sleep(0.5)   # the last of the flood, counted
    st = bus.query(f"nav/{robot}/safety/status")
    assert len(answered) == 1024 and answered == set(names[:1024]), len(answered)
    assert st["robots"] == 1024 and st["rejected"] == 1100 - 1024, st
    bus.put(f"nav/{names[0]}/scan", scan(2, wall_ahead(1.0)))    # an admitted robot is still served
    assert take(risks, lambda m: m["seq"] == 2, timeout=10) is not None, svc.output()
    assert svc.stop() == 0
