"""The sim service's Zenoh shell: drive commands in; scan, odom, collision, episode out.

    python -m services.sim [--world NAME-or-PATH] [--spawn=X,Y,YAW] [--seed N] [--lockstep]
                           [--deadline S] [--drive cmd_vel|expert] [--rate HZ]
                           [--duration S] [--cmd-timeout S] [bus options]
    python -m services.sim --fleet FILE --lockstep [--deadline S] [--drive ...] [--rate HZ] [bus options]

The physics and the LiDAR are in navsim; this file declares the keys, paces the loop and
publishes. With --fleet one process steps several robots, each in a simulation of its own
(FILE: a JSON list of {"robot", "world", "spawn": [x, y, yaw] or null, "seed", "duration"}),
each in lockstep with its own commands (it steps as soon as the command for its scan comes);
each robot's messages go on its own keys and are those a sim of its own would publish for the
same commands. Configuration is checked (world loaded, spawn tested) before Zenoh opens, so a
bad option costs one line on stderr and exit status 2, never a half-started service.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass

from common import keys, options
from common import robot as tb3
from common.bus import add_bus_args, await_live_services, is_client, open_session
from common.files import read_json_or_yaml
from common.keys import check_robot
from common.messages import CMD_VEL, COLLISION, EPISODE, EXPERT, ODOM, SCAN, pack_ranges
from common.runtime import Input, Node, Output, ServiceRuntime
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, SpawnError
from navsim.world import WorldError
from services.sim.config import SimConfig, parse_spawn

# Commands queue up only if the worker stalls; the newest ones are the ones that matter.
DRIVE_RING = 16

# --fleet: every robot's commands in one ring, 16 a robot for a fleet of 64.
FLEET_DRIVE_RING = 1024
FLEET_FIELDS = {"robot", "world", "spawn", "seed", "duration"}

# --drive picks which of the two drive inputs the sim reads (--fleet: on every robot's keys).
NODE = Node("sim",
            inputs={"cmd_vel": Input("nav/{robot}/cmd_vel", CMD_VEL, capacity=DRIVE_RING),
                    "expert": Input("nav/{robot}/expert", EXPERT, capacity=DRIVE_RING),
                    "fleet_cmd_vel": Input("nav/*/cmd_vel", CMD_VEL, capacity=FLEET_DRIVE_RING),
                    "fleet_expert": Input("nav/*/expert", EXPERT, capacity=FLEET_DRIVE_RING)},
            outputs={name: Output(f"nav/{{robot}}/{name}", message) for name, message in
                     (("scan", SCAN), ("odom", ODOM), ("collision", COLLISION), ("episode", EPISODE))})
# Before its first scan the sim waits at most this long for its consumers to be linked
# (see Sim.settle), then goes on regardless.
SETTLE_S = 3.0


def parse_args(argv: list[str] | None) -> tuple[SimConfig, argparse.Namespace]:
    """The service's config (for one robot: world and seed filled in) and the bus options."""
    parser = options.parser_for(SimConfig, prog="python -m services.sim",
                                description="A TurtleBot3 Burger with a 360-beam LiDAR in a MuJoCo world.")
    add_bus_args(parser)
    config, args = options.parse(SimConfig, parser, argv)
    return (config if config.fleet is not None else config.single()), args


@dataclass(frozen=True)
class FleetRobot:
    """One robot of a --fleet file."""
    robot: str
    world: str
    spawn: tuple[float, float, float] | None
    seed: int
    duration: float


def read_fleet(path: str) -> list[FleetRobot]:
    """The robots of a --fleet file; ValueError naming the file, the entry and what is wrong."""
    entries = read_json_or_yaml(path, f"--fleet {path}", json_only=True)
    if not isinstance(entries, list) or not entries:
        raise ValueError(f"--fleet {path}: want a non-empty JSON list of robots, one object each")
    robots = []
    for i, entry in enumerate(entries):
        where = f"--fleet {path}: entry {i}"
        if not isinstance(entry, dict) or set(entry) != FLEET_FIELDS:
            raise ValueError(f"{where}: want exactly the fields {', '.join(sorted(FLEET_FIELDS))}, got "
                             f"{sorted(entry) if isinstance(entry, dict) else type(entry).__name__}")
        try:
            robot = check_robot(entry["robot"]) if isinstance(entry["robot"], str) else None
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
        if robot is None or not isinstance(entry["world"], str):
            raise ValueError(f"{where}: robot and world are text")
        spawn = entry["spawn"]
        if spawn is not None:
            try:
                if not isinstance(spawn, list):
                    raise ValueError(spawn)
                spawn = parse_spawn(",".join(str(v) for v in spawn))
            except ValueError:
                raise ValueError(f"{where}: spawn is [x, y, yaw] (three numbers, metres and radians) or null, "
                                 f"got {spawn!r}") from None
        seed, duration = entry["seed"], entry["duration"]
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f"{where}: seed is a whole number, 0 or more, got {seed!r}")
        if not isinstance(duration, (int, float)) or isinstance(duration, bool) \
                or not (math.isfinite(duration) and duration > 0):
            raise ValueError(f"{where}: duration is a positive number of simulated seconds, got {duration!r}")
        robots.append(FleetRobot(robot, entry["world"], spawn, seed, float(duration)))
    names = [r.robot for r in robots]
    if len(set(names)) < len(names):
        raise ValueError(f"--fleet {path}: robot {next(n for n in names if names.count(n) > 1)!r} comes twice")
    return robots


class RobotSim:
    """One robot's simulation on the bus: its outputs, published on its own keys."""

    def __init__(self, sim: Simulation, rt: ServiceRuntime, robot: str, world: str, seed: int,
                 duration: float | None):
        self.sim, self.rt, self.robot, self.world, self.seed, self.duration = sim, rt, robot, world, seed, duration
        self.scan_pub = rt.publisher("scan", robot)
        self.odom_pub = rt.publisher("odom", robot)
        self.collision_pub = rt.publisher("collision", robot)
        self.episode_pub = rt.publisher("episode", robot)
        self.collisions = 0

    @property
    def over(self) -> bool:
        """Its --duration is reached (checked after each observation, as the contract says)."""
        return self.duration is not None and self.sim.stamp >= self.duration - 1e-9

    def observe(self) -> None:
        sim = self.sim
        seq, stamp = sim.seq, sim.stamp
        x, y, yaw = sim.pose()
        v, w = sim.velocity()
        self.scan_pub.put({
            "seq": seq, "stamp": stamp, "angle_min": ANGLE_MIN, "angle_increment": ANGLE_INCREMENT,
            "range_min": tb3.RANGE_MIN, "range_max": tb3.RANGE_MAX, "ranges": pack_ranges(sim.scan())})
        self.odom_pub.put({"seq": seq, "stamp": stamp, "x": x, "y": y, "yaw": yaw,
                           "v": v, "w": w, "clearance": sim.clearance()})
        self.rt.last_seq = seq

    def step(self, v: float, w: float) -> None:
        for other in self.sim.step(v, w):
            # Reported with the seq and stamp of the first scan taken after the contact began.
            x, y, _ = self.sim.pose()
            self.collisions += 1
            self.collision_pub.put({"seq": self.sim.seq, "stamp": self.sim.stamp,
                                    "x": x, "y": y, "other": other})
            self.rt.log.info("%s: collision with %s at (%.2f, %.2f), seq %d", self.robot, other, x, y, self.sim.seq)

    def episode(self, event: str, reason: str) -> None:
        self.episode_pub.put({"event": event, "stamp": self.sim.stamp, "world": self.world, "seed": self.seed,
                              "reason": reason, "spawn": list(self.sim.spawn)})


class SimService:
    """One episode of the simulation on the bus."""

    def __init__(self, sim: Simulation, rt: ServiceRuntime, config: SimConfig, args: argparse.Namespace):
        self.rt, self.config, self.args = rt, config, args
        self.robot = RobotSim(sim, rt, args.robot, config.world, config.seed, config.duration)
        self.sim = sim
        self.commands = 0          # drive commands applied
        self.missed = 0            # lockstep periods with no command in time
        self.ignored = 0           # valid commands for a seq other than the one awaited

    def status(self) -> dict:
        return {"world": self.config.world, "seed": self.config.seed, "lockstep": self.config.lockstep,
                "drive": self.config.drive, "stamp": self.sim.stamp, "commands": self.commands,
                "missed": self.missed, "ignored": self.ignored, "collisions": self.robot.collisions}

    def settle(self) -> None:
        """Before scan 0: wait until someone subscribes to scans and this session is linked
        to every live service, so none misses scan 0 (a recorder would lose it; a seeded
        policy would drift from a replay of the run)."""
        settle(self.rt, [self.robot.scan_pub.key], self.rt.robot, own_tokens=1, client=is_client(self.args))

    def run(self) -> None:
        self.settle()
        self.robot.episode("start", "start")
        reason = "shutdown"
        v = w = 0.0
        last_command = -math.inf
        next_tick = time.monotonic()
        while self.rt.running:
            self.robot.observe()
            if self.config.lockstep:
                # The last scan's command too: its answer is then on the bus before the sim
                # exits, and a recording of the run labels every scan (a stack stops its
                # services once the sim has exited).
                v, w = self._command_for(self.sim.seq)
            if self.robot.over:
                reason = "duration"
                break
            if not self.config.lockstep:
                next_tick = max(next_tick + self.sim.period, time.monotonic())
                newest = self._newest_until(next_tick)
                if newest is not None:
                    (v, w), last_command = newest
                if time.monotonic() - last_command > self.config.cmd_timeout:
                    v = w = 0.0
            if not self.rt.running:
                break
            self.robot.step(v, w)
        self.robot.episode("end", reason)

    # -- commands ----------------------------------------------------------------------
    def _command_for(self, seq: int) -> tuple[float, float]:
        """Lockstep: the command for scan `seq`, or a stop once the deadline passes."""
        end = time.monotonic() + self.config.deadline
        while self.rt.running:
            left = end - time.monotonic()
            if left <= 0:
                break
            sample = self.rt.next_sample(left)
            if sample is None:
                continue
            msg = sample.msg
            if msg["seq"] == seq:
                self.commands += 1
                return float(msg["v"]), float(msg["w"])
            self.ignored += 1
        self.missed += 1
        return 0.0, 0.0

    def _newest_until(self, until: float):
        """Wall-clock mode: ((v, w), arrival time) of the newest valid command before `until`."""
        newest = None
        while self.rt.running:
            left = until - time.monotonic()
            if left <= 0:
                break
            sample = self.rt.next_sample(left)
            if sample is not None:
                newest = (float(sample.msg["v"]), float(sample.msg["w"])), sample.t_recv
        if newest is not None:
            self.commands += 1
        return newest


class FleetSim:
    """--fleet: several robots' episodes in one process, each in lockstep on its own keys.

    Each robot steps as soon as the command for its scan comes (or its deadline passes, as
    a stop), then publishes its next scan: the robots do not wait for one another, so the
    policy and the arbiter work on some robots' scans while the sim steps others."""

    def __init__(self, robots: list[RobotSim], rt: ServiceRuntime, config: SimConfig, args: argparse.Namespace):
        self.robots, self.rt, self.config, self.args = robots, rt, config, args
        self.awaiting: dict[str, tuple[RobotSim, float]] = {}   # robot -> (it, when its wait ends)
        self.commands = self.missed = self.ignored = 0

    def status(self) -> dict:
        return {"fleet": True, "robots": len(self.robots), "running": len(self.awaiting),
                "lockstep": True, "drive": self.config.drive, "commands": self.commands, "missed": self.missed,
                "ignored": self.ignored, "collisions": sum(r.collisions for r in self.robots)}

    def run(self) -> None:
        session = self.rt.session
        # Every robot's sim is alive on its own key too, for tools that look a robot up.
        tokens = [session.liveliness().declare_token(keys.alive(r.robot, "sim")) for r in self.robots]
        try:
            settle(self.rt, [r.scan_pub.key for r in self.robots], "*", own_tokens=1 + len(tokens),
                   client=is_client(self.args))
            for r in self.robots:
                r.episode("start", "start")
                self._observe(r)
            while self.rt.running and self.awaiting:
                first = min(until for _, until in self.awaiting.values())
                sample = self.rt.next_sample(max(0.0, first - time.monotonic()))
                if sample is not None:
                    robot = keys.robot_of(sample.key)
                    waiting = self.awaiting.get(robot)
                    if waiting is not None and sample.msg["seq"] == waiting[0].sim.seq:
                        self.commands += 1
                        self._advance(waiting[0], float(sample.msg["v"]), float(sample.msg["w"]))
                    else:
                        self.ignored += 1
                now = time.monotonic()
                for r, _until in [w for w in self.awaiting.values() if w[1] <= now]:
                    self.missed += 1
                    self._advance(r, 0.0, 0.0)
            for r, _ in self.awaiting.values():
                r.episode("end", "shutdown")
        finally:
            for token in tokens:
                token.undeclare()

    def _observe(self, r: RobotSim) -> None:
        """Publish r's scan; then it waits for that scan's command (its last scan's too, as
        SimService does)."""
        r.observe()
        self.awaiting[r.robot] = (r, time.monotonic() + self.config.deadline)

    def _advance(self, r: RobotSim, v: float, w: float) -> None:
        """r's awaited scan has its command (or its deadline passed): step, or end its episode."""
        if not self.rt.running:
            return
        if r.over:
            del self.awaiting[r.robot]
            r.episode("end", "duration")
            return
        r.step(v, w)
        self._observe(r)     # r stays in `awaiting` (the status's `running`) while it steps


def settle(rt: ServiceRuntime, scan_keys: list[str], robot: str, own_tokens: int, client: bool) -> None:
    """Before scan 0: wait (at most SETTLE_S in all) until each scan key has a subscriber and
    this session is linked to every service alive under nav/<robot>/alive/ ("*": any robot)."""
    end = time.monotonic() + SETTLE_S
    for key in scan_keys:
        probe = rt.session.declare_publisher(key)
        while rt.running and time.monotonic() < end and not probe.matching_status.matching:
            time.sleep(0.02)
        probe.undeclare()
    await_live_services(rt.session, robot, max(0.0, end - time.monotonic()), own_tokens=own_tokens, client=client)


def main(argv: list[str] | None = None) -> int:
    config, args = parse_args(argv)
    try:
        if config.fleet is not None:
            sims = []
            for e in read_fleet(config.fleet):
                try:
                    sims.append((e, Simulation(e.world, spawn=e.spawn, seed=e.seed, rate=config.rate,
                                                physics_dt=config.physics_dt)))
                except (WorldError, SpawnError) as exc:
                    raise ValueError(f"--fleet {config.fleet}: robot {e.robot}: {exc}") from None
        else:
            sim = Simulation(config.world, spawn=parse_spawn(config.spawn) if config.spawn is not None else None,
                             seed=config.seed, rate=config.rate, physics_dt=config.physics_dt)
    except (WorldError, SpawnError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    drive = ("fleet_" if config.fleet is not None else "") + config.drive
    with open_session(args) as session:
        service = None
        with ServiceRuntime(NODE.only(drive), args.robot, session,
                            lambda: service.status() if service else {}) as rt:
            if config.fleet is not None:
                service = FleetSim([RobotSim(sim, rt, e.robot, e.world, e.seed, e.duration) for e, sim in sims],
                                   rt, config, args)
            else:
                service = SimService(sim, rt, config, args)
            rt.set_ready()
            service.run()
    return 0
