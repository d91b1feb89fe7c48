"""A robot's own log made ready to learn from: numpy in, numpy out, nothing else.

- `resample`: any LaserScan (beam count, angle range, range limits: LDS-01/02, RPLIDAR,
  Hokuyo) as the contract's 360 beams, beam i at i degrees counter-clockwise from ahead.
  Each output beam takes the input beam nearest to it in angle (wrapping at 360 degrees),
  so REP 117's values pass through untouched: an interpolation would turn `+inf` next to a
  wall into a wall, and `NaN` into anything. An output beam no input beam lies within one
  input increment of (a LiDAR that does not see all round) is NaN, "no valid reading".
  Finite readings outside the scan's own limits are what drivers write instead of REP 117's
  values: above `range_max` is "no return within range_max" (+inf, some drivers write
  range_max + 1); at or below 0 (the TurtleBot3's LDS drivers write 0.0 where they got no
  return) and below `range_min` (Hokuyo's error codes, 1 to 19 mm) are no valid reading
  (NaN), as LaserScan's definition says such values are to be discarded.
- `label_scans`: each scan labelled with the command the operator gave in response to it.
  A robot's bag pairs nothing by sequence number: a teleop node republishes the newest
  command at its own rate (10 Hz for teleop_twist_keyboard's repeat), the scan comes at 5 Hz,
  and the operator answers a scan some time after it arrived. The label of a scan received
  at t is the newest command received at or before t + lag.latest, provided it was
  received no earlier than t + lag.earliest: the command in force once the operator had time
  to answer, and not one older than the scan (or from before a pause in the commands).
  Teleop's repeats change nothing under this rule (a repeat is the command in force
  again), and they are counted. Stretches of zero commands longer than `idle_after` are the
  operator not driving (the robot parked while the bag records): those scans are dropped as
  idle, while a shorter stop (a panic stop before an obstacle) is a demonstration and kept.
- `clock_jumps`: pairing runs on the bag's clock (each message's receipt), the one clock
  every message has (Twist has no header). A step of that clock (NTP setting the recorder's
  time) interleaves messages from either side of it, and a step of the robot's own clock
  makes its stamps worthless; either shows as the scans' stamps and their receipt times
  parting suddenly. The scans the step can have mislabelled are dropped: a recorder stepped
  back by D interleaves D seconds of messages from either side, which shows as steps back
  and forth within D of the first; from the first of such a run of steps to the last, and
  the lag window after it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BEAMS = 360
ANGLE_INCREMENT = 2 * math.pi / BEAMS

# Why a scan got no label (codes of `Labels.reason`), in the words the summary prints.
LABELLED, NO_COMMAND, IDLE = 0, 1, 2
REASONS = {NO_COMMAND: "no command in the lag window", IDLE: "idle (zero command)"}
# s: how suddenly stamps and receipt may part before it is a clock step, not transport
# jitter (a scan's transport is milliseconds; Wi-Fi stalls stay well under this).
CLOCK_STEP = 0.5


def resample(ranges, angle_min: float, angle_increment: float, range_min: float,
             range_max: float) -> np.ndarray:
    """The contract's 360 beams (float32) from any scan; see the module's docstring."""
    ranges = np.asarray(ranges, dtype=np.float32)
    n, turn = ranges.size, 2 * math.pi
    out_angles = np.arange(BEAMS) * ANGLE_INCREMENT
    # The nearest input beam to each output angle, trying the angle a turn either way too,
    # so that a scan from -pi to pi (or one that wraps past 2 pi) is read all round.
    candidates = np.stack([np.clip(np.rint((out_angles + k * turn - angle_min) / angle_increment), 0, n - 1)
                           for k in (-1, 0, 1)]).astype(np.int64)
    gaps = np.abs(np.mod(angle_min + candidates * angle_increment - out_angles + math.pi, turn) - math.pi)
    best = np.argmin(gaps, axis=0)
    nearest = candidates[best, np.arange(BEAMS)]
    covered = gaps[best, np.arange(BEAMS)] <= abs(angle_increment)
    out = np.where(covered, ranges[nearest], np.float32(np.nan)).astype(np.float32)
    finite = np.isfinite(out)
    out[finite & (out > range_max)] = np.inf
    out[finite & ((out <= 0) | (out < range_min))] = np.nan
    return out


@dataclass(frozen=True)
class LagWindow:
    """Seconds after a scan's receipt in which the command answering it is received."""
    earliest: float
    latest: float

    def __post_init__(self):
        if not (math.isfinite(self.earliest) and math.isfinite(self.latest) and self.earliest <= self.latest):
            raise ValueError(f"a lag window needs finite earliest <= latest, not "
                             f"{self.earliest}..{self.latest}")

    @classmethod
    def parse(cls, text: str) -> "LagWindow":
        """From 'EARLIEST,LATEST' in seconds, e.g. '0,0.19'."""
        try:
            earliest, latest = (float(v) for v in text.split(","))
        except ValueError:
            raise ValueError(f"a lag window is EARLIEST,LATEST in seconds (e.g. 0,0.19), not {text!r}") from None
        return cls(earliest, latest)

    def __str__(self) -> str:
        return f"{self.earliest:g},{self.latest:g}"


@dataclass(frozen=True)
class Labels:
    command: np.ndarray   # (scans,) int64: index into the commands, -1 where none
    reason: np.ndarray    # (scans,) int8: LABELLED, NO_COMMAND or IDLE
    repeats: int          # commands equal to the one before them (teleop's republishing)


def label_scans(scan_t, cmd_t, cmd_v, cmd_w, lag: LagWindow, idle_after: float) -> Labels:
    """Each scan's command (see the module's docstring). Times in seconds on one clock;
    commands sorted by time."""
    scan_t, cmd_t = np.asarray(scan_t, np.float64), np.asarray(cmd_t, np.float64)
    cmd_v, cmd_w = np.asarray(cmd_v, np.float64), np.asarray(cmd_w, np.float64)
    newest = np.searchsorted(cmd_t, scan_t + lag.latest, side="right") - 1
    fresh = newest >= 0
    fresh[fresh] = cmd_t[newest[fresh]] >= scan_t[fresh] + lag.earliest
    command = np.where(fresh, newest, -1)
    reason = np.where(fresh, LABELLED, NO_COMMAND).astype(np.int8)
    idle = _idle(cmd_t, (cmd_v == 0) & (cmd_w == 0), idle_after)
    reason[fresh & idle[np.maximum(command, 0)]] = IDLE
    command[reason == IDLE] = -1
    repeats = int(np.sum((cmd_v[1:] == cmd_v[:-1]) & (cmd_w[1:] == cmd_w[:-1])))
    return Labels(command, reason, repeats)


def _idle(t: np.ndarray, zero: np.ndarray, idle_after: float) -> np.ndarray:
    """Which commands lie in a stretch of zeros lasting at least idle_after: from its first
    zero to the next command that is not zero (or its own last zero at the end)."""
    idle = np.zeros(t.size, bool)
    edges = np.diff(np.concatenate([[0], zero.astype(np.int8), [0]]))
    for first, end in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)):
        until = t[end] if end < t.size else t[end - 1]
        if until - t[first] >= idle_after:
            idle[first:end] = True
    return idle


@dataclass(frozen=True)
class ClockJumps:
    at: np.ndarray        # (jumps,) receipt time (s) of the first scan after each step
    size: np.ndarray      # (jumps,) s, how far the two clocks moved apart there (signed)
    dropped: np.ndarray   # (scans,) bool, scans the steps can have mislabelled


def clock_jumps(scan_t, scan_stamp, lag: LagWindow) -> ClockJumps:
    """Steps between the bag's clock and the scans' stamps (see the module's docstring);
    scans in receipt order."""
    scan_t, scan_stamp = np.asarray(scan_t, np.float64), np.asarray(scan_stamp, np.float64)
    offset = scan_t - scan_stamp
    steps = np.flatnonzero(np.abs(np.diff(offset)) > CLOCK_STEP) + 1
    size = offset[steps] - offset[steps - 1]
    dropped = np.zeros(scan_t.size, bool)
    start = end = reach = -np.inf
    for t, d in zip(scan_t[steps], size):
        if t > reach:               # not the interleaving of the step before: a run of its own
            dropped |= (scan_t >= start) & (scan_t <= end + lag.latest)
            start, reach = t, t + abs(d)
        end = t
    dropped |= (scan_t >= start) & (scan_t <= end + lag.latest)
    return ClockJumps(scan_t[steps], size, dropped)
