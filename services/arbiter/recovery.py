"""Recovery for a robot that makes no progress: a progress monitor and the behaviour that then
drives, after Nav2's progress checker and its back-up and spin behaviours. Pure, no Zenoh.

The shield keeps a policy that pushes at what is in front of it from touching it, and so can
hold such a robot still for good: the policy asks to go on, the shield stops or turns it on
the spot, the next scan looks the same. This module notices that and drives the robot out:

1. `DeadReckoning` integrates the commands the arbiter actually sent (after alpha and the
   shield), each held from its scan's stamp to the next one's. The arbiter sees no odometry
   (the contract gives it scan, policy and risk), and what it sent is what it is answerable
   for: a robot sent nothing but zeros and turns on the spot went nowhere.
2. `ProgressMonitor` (Nav2's SimpleProgressChecker on that estimate) declares the robot stuck
   when for `stuck_after_s` seconds the policy asked to translate on every tick and the
   estimate stayed within `progress_m` of where it was. A policy asking to stand or only to
   turn is not stuck; a stale or invalid stop, or a gap between ticks, starts it over.
3. `Recovery` then drives: back up first when the front is blocked and the rear clear, then
   turn on the spot toward the most open direction of the scan, each phase bounded in
   distance or angle and in time, then hands control back to the matrix. Every command it
   sends passes the shield (`apply_shield`, the arbiter's own): with obstacles all around it
   sends zero. After `max_recoveries` recoveries within `window_s`, a robot stuck once more
   is given up on: it is stopped (fail safe) until the next episode.

Stale and invalid stops always go out as they are: they are the stack's own fail-safe, and a
recovery in progress ends at one. Times are the scans' stamps (simulated seconds), passed in.
"""
from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from common.messages import scan_ranges
from services.arbiter.decision import Command, apply_shield
from services.arbiter.shield import ShieldConfig

# Below this, two stamps are the same instant (float sums of control periods).
TIME_EPS = 1e-9


@dataclass(frozen=True)
class RecoveryConfig:
    """Every parameter of the progress monitor and the recovery, with its default and why."""
    # Stuck: asked to move for this long without progress (the arbiter's --stuck-after).
    # Nav2's default allowance is 10 s for 0.5 m; a robot held by the shield is held still,
    # so 15 control periods tell it apart from one that is slow.
    stuck_after_s: float = 3.0
    # Progress: the commands sent would take the robot this far from where it was when the
    # window began, i.e. 1.7 cm/s over 3 s (a robot at the lowest mean speed measured in an
    # unseen building, 0.009 m/s, is stuck; one at 0.05 m/s is not).
    progress_m: float = 0.05
    # The policy asks to move when its mean forward (or backward) speed is at least this.
    ask_v: float = 0.05
    # A gap between two ticks longer than this says nothing about what the robot did in it
    # (a paused sim, lost scans): the monitor starts over.
    max_gap_s: float = 1.0
    # Back up first when the nearest return within front_half_angle of straight ahead is
    # closer than front_blocked_m to the LiDAR (a turn on the spot sweeps the hull's rear
    # corners, 0.124 m about the axle, out to 0.156 m from the LiDAR, plus the shield's
    # turn margin and the sweep) and nothing within rear_half_angle of straight behind is
    # closer than rear_clear_m (the hull's rear face is 0.070 m behind the LiDAR, so 0.23 m
    # clear behind it before backing).
    front_blocked_m: float = 0.25
    front_half_angle: float = math.radians(30)
    rear_clear_m: float = 0.30
    rear_half_angle: float = math.radians(30)
    backup_v: float = 0.10          # m/s, half the Burger's top speed
    backup_m: float = 0.10          # enough to take a wall at the shield's stop to turning room
    backup_timeout_s: float = 2.0   # the shield may slow or stop it: backing ends by this
    turn_w: float = 1.0             # rad/s on the spot
    # The turn ends within this of the target (the estimate is of commands, not of wheels).
    turn_tolerance: float = 0.1
    turn_timeout_s: float = 4.5     # a half turn at turn_w, with room for the shield's slowing
    # A direction is as open as the nearest return within this of it: the Burger's half
    # width (0.089 m) seen at 0.25 m.
    open_half_angle: float = math.radians(20)
    max_recoveries: int = 3         # recoveries within window_s before giving up ...
    window_s: float = 60.0          # ... and the window they are counted in

    def __post_init__(self):
        positive = ("stuck_after_s", "progress_m", "ask_v", "max_gap_s", "front_blocked_m", "rear_clear_m",
                    "backup_v", "backup_m", "backup_timeout_s", "turn_w", "turn_timeout_s", "window_s")
        for name in positive:
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"recovery {name} must be a positive number, got {value}")
        if self.max_recoveries < 1:
            raise ValueError(f"recovery max_recoveries must be at least 1, got {self.max_recoveries}")


class DeadReckoning:
    """Where the commands sent would have taken the robot, in the frame of where it was at
    the first tick: each command held from its tick's stamp to the next tick's."""

    def __init__(self, max_gap_s: float):
        self.max_gap_s = max_gap_s
        self.x = self.y = self.yaw = 0.0
        self._last: tuple[float, float, float] | None = None   # stamp, v, w of the last command

    def advance(self, stamp: float) -> bool:
        """Move on to `stamp` under the last command; False when there was none, time went
        back, or the gap is too long to say anything (the pose then stays where it was)."""
        if self._last is None:
            return False
        t, v, w = self._last
        dt = stamp - t
        if not 0.0 < dt <= self.max_gap_s:
            return False
        heading = self.yaw + w * dt / 2          # the arc's chord for a command held dt
        self.x += v * dt * math.cos(heading)
        self.y += v * dt * math.sin(heading)
        self.yaw += w * dt
        return True

    def sent(self, stamp: float, v: float, w: float) -> None:
        self._last = (stamp, v, w)


class ProgressMonitor:
    """Stuck when, for `stuck_after_s`, every tick asked to move and the robot's estimated
    position stayed within `progress_m` of where the window began (Nav2's progress checker)."""

    def __init__(self, config: RecoveryConfig):
        self.config = config
        self._base: tuple[float, float, float] | None = None    # x, y, stamp of the window's start

    def reset(self) -> None:
        self._base = None

    def update(self, stamp: float, x: float, y: float, asking: bool) -> bool:
        base = self._base
        if not asking or base is None or math.hypot(x - base[0], y - base[1]) > self.config.progress_m:
            self._base = (x, y, stamp)
            return False
        return stamp - base[2] >= self.config.stuck_after_s - TIME_EPS


@dataclass(frozen=True)
class Recovered:
    """A tick's command with what the recovery did: `phase` (none, backup, turn, gave_up)
    and `event` (none, start, end, give_up)."""
    cmd: Command
    phase: str
    event: str


def _beam_view(scan: dict) -> tuple[np.ndarray, np.ndarray]:
    """(distances, angles in (-pi, pi]) of a scan's beams, for judging openness: +inf is as
    far as the sensor sees, -inf (closer than range_min) and NaN (unknown) are blocked."""
    ranges = np.asarray(scan_ranges(scan), dtype=np.float64)
    dist = np.where(np.isposinf(ranges), scan["range_max"], np.nan_to_num(ranges, nan=0.0, neginf=0.0))
    angles = scan["angle_min"] + scan["angle_increment"] * np.arange(ranges.size)
    return dist, np.angle(np.exp(1j * angles))


def nearest_within(dist: np.ndarray, angles: np.ndarray, towards: float, half_angle: float) -> float:
    """The nearest return within `half_angle` of the direction `towards` (+inf: no beam there)."""
    off = np.abs(np.angle(np.exp(1j * (angles - towards))))
    inside = dist[off <= half_angle + TIME_EPS]
    return float(inside.min()) if inside.size else math.inf


def most_open_direction(scan: dict, half_angle: float) -> float:
    """The beam angle (rad, counter-clockwise from ahead) whose sector of +-`half_angle` has
    its nearest return farthest away; among equals, the one needing the least turn."""
    dist, angles = _beam_view(scan)
    if dist.size == 0:
        return 0.0
    # Beams within half_angle either side (20 deg / 1 deg is 19.999... in floats: 20 beams).
    span = int(half_angle / abs(scan["angle_increment"]) + 1e-6) if scan["angle_increment"] else 0
    span = min(span, (dist.size - 1) // 2)
    # The scan is a ring: each beam's sector wraps past beam 0.
    sector = np.min([np.roll(dist, k) for k in range(-span, span + 1)], axis=0)
    best = np.flatnonzero(sector >= sector.max() - 1e-9)
    return float(angles[best[np.argmin(np.abs(angles[best]))]])


class Recovery:
    """The progress monitor and the recovery behaviour for one robot; `command` each tick."""

    def __init__(self, config: RecoveryConfig = RecoveryConfig(), shield: ShieldConfig = ShieldConfig()):
        self.config, self.shield = config, shield
        self.recoveries = 0            # recoveries started, over the object's life
        self.give_ups = 0
        self._starts: deque[float] = deque()   # stamps of the recoveries in the window
        self._pending_end = False              # a recovery cut short: its end goes on the next command
        self._new_run()

    def _new_run(self) -> None:
        self.odometry = DeadReckoning(self.config.max_gap_s)
        self.monitor = ProgressMonitor(self.config)
        self.phase = "none"
        self._starts.clear()
        self._phase_from = (0.0, 0.0, 0.0, 0.0)    # stamp, x, y, yaw where the phase began
        self._target = 0.0                        # the turn's angle, rad
        self._last_stamp: float | None = None

    def reset(self) -> None:
        """A new episode: a given-up robot may drive again, and the window starts empty. A
        recovery cut short by it ends on the next command, so every start has its end."""
        self._pending_end = self.phase in ("backup", "turn")
        self._new_run()

    def command(self, stamp: float, cmd: Command, scan: dict | None, latency: float | None = None) -> Recovered:
        """What to send for the tick at `stamp`: `cmd` (the matrix's, shielded) or the recovery's."""
        if self._last_stamp is not None and stamp < self._last_stamp - TIME_EPS:
            self.reset()                 # time went back: a restarted sim whose episode start we missed
        self._last_stamp = stamp
        event = "end" if self._pending_end else "none"
        self._pending_end = False
        if not self.odometry.advance(stamp):
            self.monitor.reset()
        if self.phase == "gave_up":
            out = cmd if cmd.reason != "ok" else replace(cmd, v=0.0, w=0.0, shield="none")
            return self._sent(stamp, out, event)
        if cmd.reason != "ok" or scan is None:
            if self.phase != "none":
                event, self.phase = "end", "none"
            self.monitor.reset()
            return self._sent(stamp, cmd, event)
        if self.phase == "none":
            if not self.monitor.update(stamp, self.odometry.x, self.odometry.y, abs(cmd.v_policy) >= self.config.ask_v):
                return self._sent(stamp, cmd, event)
            event = self._begin(stamp, scan)
            if self.phase == "gave_up":
                return self._sent(stamp, replace(cmd, v=0.0, w=0.0, shield="none"), event)
        elif self._phase_done(stamp, scan):
            self.phase = "none"
            self.monitor.reset()
            return self._sent(stamp, cmd, "end")
        v, w = (-self.config.backup_v, 0.0) if self.phase == "backup" else (0.0, math.copysign(self.config.turn_w, self._target))
        # The shield judges the recovery's command as it judges the matrix's; ttc stays the
        # matrix's (the contract: along the matrix's command).
        shielded = apply_shield(replace(cmd, v=v, w=w), scan, latency, config=self.shield)
        return self._sent(stamp, replace(shielded, ttc=cmd.ttc), event)

    def _begin(self, stamp: float, scan: dict) -> str:
        """Stuck at `stamp`: start a recovery (event start), or give up (give_up)."""
        while self._starts and stamp - self._starts[0] >= self.config.window_s - TIME_EPS:
            self._starts.popleft()
        if len(self._starts) >= self.config.max_recoveries:
            self.phase = "gave_up"
            self.give_ups += 1
            return "give_up"
        self._starts.append(stamp)
        self.recoveries += 1
        dist, angles = _beam_view(scan)
        c = self.config
        if (nearest_within(dist, angles, 0.0, c.front_half_angle) < c.front_blocked_m
                and nearest_within(dist, angles, math.pi, c.rear_half_angle) >= c.rear_clear_m):
            self._enter("backup", stamp)
        else:
            self._enter_turn(stamp, scan)
        return "start"

    def _enter(self, phase: str, stamp: float) -> None:
        self.phase = phase
        self._phase_from = (stamp, self.odometry.x, self.odometry.y, self.odometry.yaw)

    def _enter_turn(self, stamp: float, scan: dict) -> None:
        self._target = most_open_direction(scan, self.config.open_half_angle)
        self._enter("turn", stamp)

    def _phase_done(self, stamp: float, scan: dict) -> bool:
        """Whether the recovery is over at `stamp` (a backup that is done moves on to the turn)."""
        c = self.config
        t0, x0, y0, yaw0 = self._phase_from
        elapsed = stamp - t0
        if self.phase == "backup":
            if (math.hypot(self.odometry.x - x0, self.odometry.y - y0) >= c.backup_m - TIME_EPS
                    or elapsed >= c.backup_timeout_s - TIME_EPS):
                self._enter_turn(stamp, scan)
            return False
        turned = abs(self.odometry.yaw - yaw0)
        return turned >= abs(self._target) - c.turn_tolerance or elapsed >= c.turn_timeout_s - TIME_EPS

    def _sent(self, stamp: float, cmd: Command, event: str) -> Recovered:
        self.odometry.sent(stamp, cmd.v, cmd.w)
        return Recovered(cmd, self.phase, event)
