"""The arbiter's Zenoh shell: scan, policy and risk in; one cmd_vel per scan out.

    python -m services.arbiter [--deadline S] [--mode MODE] [--matrix FILE] [--shield on|off]
                               [--recovery on|off] [--stuck-after S] [--fleet] [bus options]

The options are config.py's, the pairing is in pairing.py, the decision in decision.py, the shield in
shield.py, the recovery of a stuck robot in recovery.py; this file declares the keys, feeds them and
publishes. One worker thread: it waits for input at most until the earliest open tick's deadline, so
stale stops go out on time without a timer thread. With --fleet it serves every robot (nav/*/scan,
policy, risk and episode in; each robot's nav/<robot>/cmd_vel out), each robot paired apart from the
others, so its commands are those an arbiter of its own gives.
"""
from __future__ import annotations

import argparse
import time

from common import options
from common.bus import add_bus_args, open_session
from common.messages import CMD_VEL, EPISODE, POLICY, RISK, SCAN
from common.runtime import Input, Node, Output, RobotPublishers, ServiceRuntime
from services.arbiter.config import ArbiterConfig
from services.arbiter.decision import MATRIX_FILE_HELP, DecisionMatrix, MatrixError, apply_shield, command_for, load_matrix
from services.arbiter.pairing import Pairing, Tick
from services.arbiter.recovery import Recovery
from services.arbiter.shield import WORDS as SHIELD_WORDS

# All three inputs are rings (drop oldest): a command built on an old scan is worse than
# none, so a lagging worker sheds the oldest samples. Losing a scan means no command for that
# seq (the sim holds or times out to zero); losing a policy or risk makes that seq stale.
# Either way the robot stops, never acts late.
RING = 16

# --fleet: the same rings for every robot together, 64 deep a robot for a fleet of 64.
FLEET_RING = 4096
INPUTS = {"scan": SCAN, "policy": POLICY, "risk": RISK, "episode": EPISODE}

NODE = Node("arbiter",
            inputs={name: Input(f"nav/{{robot}}/{name}", message, capacity=RING) for name, message in INPUTS.items()},
            outputs={"cmd_vel": Output("nav/{robot}/cmd_vel", CMD_VEL)})
# --fleet: the same inputs on every robot's keys.
FLEET_NODE = Node("arbiter",
                  inputs={name: Input(f"nav/*/{name}", message, capacity=FLEET_RING) for name, message in INPUTS.items()},
                  outputs=NODE.outputs)


def parse_args(argv: list[str] | None) -> tuple[ArbiterConfig, DecisionMatrix, argparse.Namespace]:
    """The service's config, the decision matrix it names and the bus options."""
    parser = options.parser_for(ArbiterConfig, prog="python -m services.arbiter",
                                description="Scales the policy's command by the decision matrix, one cmd_vel per scan.",
                                epilog="--matrix FILE: " + MATRIX_FILE_HELP)
    add_bus_args(parser)
    config, args = options.parse(ArbiterConfig, parser, argv)
    try:
        matrix = load_matrix(config.matrix) if config.matrix else DecisionMatrix()
    except MatrixError as exc:
        parser.exit(2, f"error: --matrix {exc}\n")
    return config, matrix, args


class Robots:
    """Each robot's pairing and recovery (one robot unless --fleet), the command each tick
    gets, and the counters the status reports."""

    def __init__(self, config: ArbiterConfig, matrix: DecisionMatrix):
        self.config, self.matrix = config, matrix
        self.pairings: dict[str, Pairing] = {}
        self.recoveries: dict[str, Recovery] = {}      # --recovery on (with the shield)
        self.reasons = {"ok": 0, "stale": 0, "invalid": 0}
        self.shielded = dict.fromkeys(SHIELD_WORDS, 0)

    def pairing_of(self, robot: str) -> Pairing:
        if robot not in self.pairings:
            self.pairings[robot] = Pairing(self.config.deadline)
            if self.config.recovers:
                self.recoveries[robot] = Recovery(self.config.recovery_config())
        return self.pairings[robot]

    def new_episode(self, robot: str) -> None:
        self.pairing_of(robot).new_episode()
        if robot in self.recoveries:
            self.recoveries[robot].reset()

    def command(self, robot: str, tick: Tick) -> dict:
        """The cmd_vel message for one closed tick."""
        config = self.config
        cmd = command_for(config.mode, self.matrix, tick.stamp, tick.policy, tick.risk)
        if cmd.reason == "ok":
            cmd = apply_shield(cmd, tick.scan, tick.period, enforce=config.shield == "on")
        marks = {}
        if config.recovers:
            out = self.recoveries[robot].command(tick.stamp, cmd, tick.scan, tick.period)
            cmd, marks = out.cmd, {"recovery": out.phase, "recovery_event": out.event}
        if cmd.reason == "ok":
            self.shielded[cmd.shield] += config.shield == "on"
        self.reasons[cmd.reason] += 1
        return {"seq": tick.seq, "stamp": tick.stamp, **vars(cmd), **marks}

    def status(self) -> dict:
        config, pairings = self.config, list(self.pairings.values())
        counters = {name: sum(getattr(p, name) for p in pairings)
                    for name in ("dropped_seqs", "late", "duplicate_scans", "open_ticks", "early_inputs")}
        return {"mode": config.mode, "deadline": config.deadline, "matrix": config.matrix or "seed",
                "shield": config.shield, "shielded": self.shielded, **self.reasons, **counters,
                "fleet": config.fleet, "robots": len(pairings), **self._recovery_status()}

    def _recovery_status(self) -> dict:
        if not self.config.recovers:
            return {"recovery": "off"}
        robots = list(self.recoveries.values())
        return {"recovery": "on", "stuck_after": self.config.stuck_after,
                "recoveries": sum(r.recoveries for r in robots), "gave_up": sum(r.give_ups for r in robots),
                "recovering": sum(r.phase in ("backup", "turn") for r in robots)}


def main(argv: list[str] | None = None) -> int:
    config, matrix, args = parse_args(argv)
    robots = Robots(config, matrix)
    pairings = robots.pairings

    with open_session(args) as session, \
            ServiceRuntime(FLEET_NODE if config.fleet else NODE, args.robot, session, robots.status) as rt:
        commands = RobotPublishers(rt, "cmd_vel")
        if not config.fleet:
            commands.for_robot(args.robot)   # declared before the token, as every output
            robots.pairing_of(args.robot)

        def publish(robot: str, ticks: list[Tick]) -> None:
            for tick in ticks:
                commands.for_robot(robot).put(robots.command(robot, tick))
                rt.last_seq = tick.seq

        def expire(now: float) -> None:
            for robot, pairing in pairings.items():
                publish(robot, pairing.expire(now))

        rt.set_ready()
        while rt.running:
            deadlines = [d for p in pairings.values() if (d := p.next_deadline()) is not None]
            sample = rt.next_sample(max(0.0, min(deadlines) - time.monotonic()) if deadlines else None)
            if sample is None:
                expire(time.monotonic())
                continue
            # Judge each input by when it arrived, not when the worker got to it.
            expire(sample.t_recv)
            msg, robot = sample.msg, rt.admit(sample.key)
            if robot is None:
                continue
            pairing = robots.pairing_of(robot)
            if sample.input == "episode":
                if msg["event"] == "start":
                    robots.new_episode(robot)
            elif sample.input == "scan":
                publish(robot, pairing.scan(msg["seq"], msg["stamp"], sample.t_recv, msg))
            else:
                publish(robot, getattr(pairing, sample.input)(msg))
    return 0
