"""A person drives a running stack from the keyboard (issue 13): `wary up` runs the sim on the
expert's commands with no expert of its own, and `python -m services.expert --teleop`, started
in a second terminal with the NAV_CONNECT=... that `wary up` printed, is that expert. The keys
go in through a real pseudo-terminal, as a person's would, and the robot's motion is read back
from the run's recording."""
from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import struct
import subprocess
import sys
import termios
import time

from common.recording import read_messages
from tests.conftest import ROOT, start_up

ROBOT = "keys"
# TurtleBot3 teleop_key: each `w` adds 0.01 m/s, `s` (or space) stops (teleop_keyboard.py).
PRESSES = 5
LINEAR_STEP = 0.01


class Terminal:
    """A process on a pseudo-terminal we type into and read from."""

    def __init__(self, argv: list[str], env: dict):
        master, slave = pty.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
        self.proc = subprocess.Popen(argv, cwd=ROOT, stdin=slave, stdout=slave, stderr=slave, env=env)
        os.close(slave)
        self.master, self.out = master, ""

    def read_until(self, pattern: str, timeout: float) -> bool:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if re.search(pattern, self.out):
                return True
            ready, _, _ = select.select([self.master], [], [], 0.2)
            if ready:
                try:
                    self.out += os.read(self.master, 65536).decode(errors="replace")
                except OSError:
                    return bool(re.search(pattern, self.out))
        return bool(re.search(pattern, self.out))

    def type(self, keys: str, gap_s: float = 0.1) -> None:
        for key in keys:
            os.write(self.master, key.encode())
            time.sleep(gap_s)

    def close(self) -> int:
        try:
            return self.proc.wait(timeout=20)
        finally:
            os.close(self.master)


def test_a_person_at_the_keyboard_drives_the_running_stack(tmp_path):
    config = tmp_path / "keys.yaml"
    config.write_text("sim: {drive: expert}\n")
    up, seen, endpoint = start_up(["--out", str(tmp_path / "runs"), "--robot", ROBOT, "--only", "sim,recorder",
                                   "--config", str(config), "--duration", "30"])
    assert endpoint, seen
    keyboard = Terminal([sys.executable, "-m", "services.expert", "--teleop", "--robot", ROBOT],
                        {**os.environ, "NAV_CONNECT": endpoint})
    try:
        assert keyboard.read_until("Control Your TurtleBot3", 60), keyboard.out
        time.sleep(2.0)                       # standing: the robot gets v = 0 commands
        keyboard.type("w" * PRESSES)
        assert keyboard.read_until(rf"linear velocity {PRESSES * LINEAR_STEP:.2f}", 10), keyboard.out
        time.sleep(5.0)                       # driving at 0.05 m/s
        keyboard.type("s")
        time.sleep(2.0)
        keyboard.type("\x03")                 # Ctrl-C: raw mode gives it as a key, and teleop ends
        assert keyboard.close() == 0, keyboard.out[-2000:]
    finally:
        if keyboard.proc.poll() is None:
            keyboard.proc.kill()
        up.terminate()                        # the run ends early, as a person's Ctrl-C would end it
        out, _ = up.communicate(timeout=120)
    seen += out
    assert "wary up: run summary" in seen, seen[-3000:]

    recording = next((tmp_path / "runs").iterdir()) / "run.mcap"
    expert = [r.decode() for r in read_messages(recording, f"nav/{ROBOT}/expert")]
    speeds = [round(m["v"], 3) for m in expert]
    # Standing, then rising by whole key steps to five of them (presses 0.1 s apart, scans 0.2 s,
    # so a scan may see two presses at once), held, then stopped by `s`: nothing else.
    top = PRESSES * LINEAR_STEP
    assert speeds[0] == 0.0 and speeds[-1] == 0.0 and all(m["w"] == 0.0 for m in expert), speeds
    assert set(speeds) <= {round(k * LINEAR_STEP, 3) for k in range(PRESSES + 1)}, speeds
    first, last = speeds.index(top), len(speeds) - 1 - speeds[::-1].index(top)
    assert speeds[:first] == sorted(speeds[:first]) and set(speeds[first:last + 1]) == {top}, speeds
    assert set(speeds[last + 1:]) == {0.0} and (last - first) / 5.0 >= 4.0, speeds   # held >= 4 s at 5 Hz
    # The robot moved forward under those commands (5 s at 0.05 m/s, less the acceleration).
    odom = [r.decode() for r in read_messages(recording, f"nav/{ROBOT}/odom")]
    travelled = sum(((b["x"] - a["x"]) ** 2 + (b["y"] - a["y"]) ** 2) ** 0.5 for a, b in zip(odom, odom[1:]))
    assert 0.15 <= travelled <= 0.40, travelled
