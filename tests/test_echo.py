"""`wary echo` as a person runs it in a second terminal, against a real bus (the test's own
Zenoh peer publishing the contract's messages): a silent key is said to be silent, with the
keys that are live, and --timeout ends the wait; a scan's ranges are shown as numbers."""
from __future__ import annotations

import json
import math
import os
import struct
import subprocess
import sys
import threading
import time

import pytest

from tests.conftest import ROOT, Bus


@pytest.fixture
def publishing(tmp_path):
    """A bus on which nav/<robot>/odom and nav/<robot>/scan come at 10 Hz: (bus, robot, ranges)."""
    bus, robot = Bus(tmp_path), f"echo{os.getpid()}"
    ranges = [0.5, 1.25, math.inf, math.nan, 2.0, -math.inf]
    stop = threading.Event()

    def publish() -> None:
        seq = 0
        while not stop.is_set():
            # CONTRACT.md's odom and scan; ranges float32 little-endian.
            bus.put(f"nav/{robot}/odom", {"seq": seq, "stamp": seq * 0.1, "x": 0.0, "y": 0.0, "yaw": 0.0,
                                          "v": 0.1, "w": 0.0, "clearance": 1.0})
            bus.put(f"nav/{robot}/scan", {"seq": seq, "stamp": seq * 0.1, "angle_min": 0.0,
                                          "angle_increment": 2 * math.pi / len(ranges), "range_min": 0.12,
                                          "range_max": 3.5, "ranges": struct.pack(f"<{len(ranges)}f", *ranges)})
            seq += 1
            time.sleep(0.1)

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    yield bus, robot, ranges
    stop.set()
    thread.join()
    bus.close()


def echo(bus: Bus, *argv: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wary.cli", "echo", *argv], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout, env={**os.environ, "NAV_CONNECT": bus.endpoint})


def test_a_silent_key_says_it_waits_names_the_live_keys_and_times_out_with_status_1(publishing):
    bus, robot, _ = publishing
    t0 = time.monotonic()
    done = echo(bus, f"nav/{robot}/nosuch", "--count", "1", "--timeout", "5")
    took = time.monotonic() - t0
    lines = done.stderr.splitlines()
    assert done.returncode == 1 and done.stdout == "", done.stderr     # docs/cli.md: a failure
    assert lines[0] == f"wary echo: waiting for messages on nav/{robot}/nosuch (Ctrl-C stops)", lines
    hint = [line for line in lines if line.startswith(f"wary echo: nothing on nav/{robot}/nosuch for ")]
    assert len(hint) == 1 and f"nav/{robot}/odom" in hint[0] and f"nav/{robot}/scan" in hint[0], lines
    assert lines[-1].startswith(f"wary echo: error: no message on nav/{robot}/nosuch within 5 s; live on nav/**: ")
    assert "wary topics" in lines[-1] and len(lines) == 3, lines
    assert 5.0 <= took < 30.0, took


def test_a_bad_timeout_is_one_line_and_status_2(publishing):
    bus, robot, _ = publishing
    done = echo(bus, f"nav/{robot}/odom", "--timeout", "-1")
    assert done.returncode == 2 and done.stderr.splitlines() == [
        "wary echo: error: --timeout must be 0 (wait until Ctrl-C) or a number of seconds"], done.stderr


def test_a_scan_shows_its_ranges_as_numbers(publishing):
    bus, robot, ranges = publishing
    done = echo(bus, f"nav/{robot}/scan", "--count", "1", "--timeout", "20")
    assert done.returncode == 0, done.stderr
    scan = json.loads(done.stdout)
    # The finite beams' extremes: +inf is no return within range_max, -inf one closer than range_min.
    assert scan["ranges"] == {"beams": 6, "min": 0.5, "max": 2.0}, scan
    assert scan["range_max"] == 3.5 and scan["seq"] >= 0
    done = echo(bus, f"nav/{robot}/scan", "--count", "1", "--ranges", "--timeout", "20")
    assert done.returncode == 0, done.stderr
    values = json.loads(done.stdout)["ranges"]["values"]
    assert values[:3] == [0.5, 1.25, math.inf] and values[3] is None and values[4:] == [2.0, -math.inf], values
