"""Keyboard teleoperation with TurtleBot3's teleop_key bindings, as the seed's human expert.

The key-to-velocity logic (`apply_key`) is pure; `Keyboard` owns the terminal: raw mode
while it is open, the saved settings restored on close whatever happened.
"""
from __future__ import annotations

import os
import select
import sys
import termios
import tty
from dataclasses import dataclass

from common.robot import MAX_V, MAX_W

LINEAR_STEP = 0.01   # m/s per key press, as teleop_key's LIN_VEL_STEP_SIZE
ANGULAR_STEP = 0.1   # rad/s per key press, as teleop_key's ANG_VEL_STEP_SIZE
QUIT_KEYS = ("\x03",)  # Ctrl-C: raw mode turns it into a byte instead of SIGINT
# teleop_key prints the banner again after this many velocity lines, so it stays on screen.
BANNER_EVERY = 20

BANNER = f"""
Control Your TurtleBot3!
---------------------------
Moving around:
        w
   a    s    d
        x

w/x : increase/decrease linear velocity (Burger : ~ {MAX_V})
a/d : increase/decrease angular velocity (Burger : ~ {MAX_W})

space key, s : force stop

CTRL-C to quit
"""


@dataclass(frozen=True)
class TeleopCommand:
    v: float = 0.0
    w: float = 0.0

    def describe(self) -> str:
        return f"currently:\tlinear velocity {self.v:.2f}\t angular velocity {self.w:.1f}"


def _clamp(x: float, limit: float) -> float:
    return max(-limit, min(limit, x))


def apply_key(cmd: TeleopCommand, key: str) -> TeleopCommand | None:
    """The command after `key`, or None when the key means nothing to teleop."""
    # Rounding to the step keeps repeated presses on the grid instead of drifting
    # (0.1 + 0.1 + 0.1 != 0.3 in binary floating point); the clamp comes after it so the
    # limits themselves, which are off the grid, can still be reached.
    if key in ("w", "x"):
        step = LINEAR_STEP if key == "w" else -LINEAR_STEP
        return TeleopCommand(_clamp(round(cmd.v + step, 2), MAX_V), cmd.w)
    if key in ("a", "d"):
        step = ANGULAR_STEP if key == "a" else -ANGULAR_STEP
        return TeleopCommand(cmd.v, _clamp(round(cmd.w + step, 1), MAX_W))
    if key in (" ", "s"):
        return TeleopCommand(0.0, 0.0)
    return None


class Keyboard:
    """Single key presses from a terminal in raw mode, without blocking."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stdin
        if not self.stream.isatty():
            raise SystemExit("error: --teleop reads single key presses from a terminal, but stdin "
                             "is not a TTY; run it in an interactive terminal (not piped or detached)")
        self.fd = self.stream.fileno()
        self._saved = termios.tcgetattr(self.fd)
        tty.setraw(self.fd)

    def read(self, timeout: float) -> str | None:
        """One key, or None when none was pressed within `timeout` s."""
        ready, _, _ = select.select([self.fd], [], [], timeout)
        if not ready:
            return None
        return os.read(self.fd, 1).decode(errors="replace")

    def close(self) -> None:
        termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)

    def __enter__(self) -> "Keyboard":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def say(text: str) -> None:
    """Print in raw mode, where a bare newline does not return the carriage."""
    sys.stdout.write(text.replace("\n", "\r\n") + "\r\n")
    sys.stdout.flush()
