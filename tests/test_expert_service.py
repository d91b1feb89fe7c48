"""The expert service over real Zenoh: one answer per scan, malformed scans rejected, clean exit."""
import math
import signal

import msgpack
import numpy as np
from conftest import take

from services.expert.controller import command_from_scan

INC = 2 * math.pi / 360


def scan(seq, ranges, range_min=0.12, range_max=3.5):
    ranges = np.asarray(ranges, dtype="<f4")
    return {"seq": seq, "stamp": seq * 0.2 + 0.05, "angle_min": 0.0, "angle_increment": INC,
            "range_min": range_min, "range_max": range_max, "ranges": ranges.tobytes()}


OPEN = np.full(360, np.inf)
WALL = np.where((np.arange(360) <= 30) | (np.arange(360) >= 330), 0.25, 3.0)
MALFORMED = [b"\xc1", msgpack.packb([1, 2]), msgpack.packb({"seq": 1}),
             msgpack.packb({**scan(1, OPEN), "ranges": b"\x00" * 5}),
             msgpack.packb({**scan(1, OPEN), "range_min": 4.0}),
             msgpack.packb({**scan(1, OPEN), "stamp": math.nan})]


def test_answers_each_scan_rejects_malformed_and_exits_cleanly(bus, robot, start_service):
    out = bus.listen(f"nav/{robot}/expert")
    svc = start_service("expert")
    assert bus.alive(f"nav/{robot}/alive/expert")

    for seq, ranges in [(10, OPEN), (11, WALL)]:
        bus.put(f"nav/{robot}/scan", scan(seq, ranges))
        m = take(out, lambda m, s=seq: m["seq"] == s)
        assert m is not None, f"no answer to scan {seq}"
        assert m["stamp"] == seq * 0.2 + 0.05
        # The service is the controller and nothing else.
        assert (m["v"], m["w"]) == command_from_scan(ranges.astype("<f4"), 0.0, INC, 0.12, 3.5)

    for payload in MALFORMED:
        bus.put(f"nav/{robot}/scan", payload)
    bus.put(f"nav/{robot}/scan", scan(12, OPEN))
    assert take(out, lambda m: m["seq"] == 12) is not None, "still answering after malformed scans"
    st = bus.query(f"nav/{robot}/expert/status")
    # published == 3: nothing was sent in answer to a malformed scan.
    assert (st["rejected"], st["published"], st["last_seq"]) == (len(MALFORMED), 3, 12)
    assert st["mode"] == "scripted" and st["ready"] is True
    assert svc.stop() == 0


def test_an_expert_that_falls_behind_still_labels_every_scan(bus, robot, start_service):
    """Beside a lockstep stack the sim does not wait for the expert: every scan it missed
    while it was held up (here: stopped outright) is still answered, in order."""
    out = bus.listen(f"nav/{robot}/expert")
    svc = start_service("expert")
    assert bus.alive(f"nav/{robot}/alive/expert")
    svc.proc.send_signal(signal.SIGSTOP)
    try:
        for seq in range(60):          # 12 s of scans at 5 Hz, 2.4 s of a lockstep stack's
            bus.put(f"nav/{robot}/scan", scan(seq, OPEN if seq % 2 else WALL))
    finally:
        svc.proc.send_signal(signal.SIGCONT)
    answered = []
    while 59 not in answered and (m := take(out, timeout=30)) is not None:
        answered.append(m["seq"])
    assert answered == list(range(60)), answered
