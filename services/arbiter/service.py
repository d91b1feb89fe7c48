"""The arbiter's Zenoh shell: scan, policy and risk in; one cmd_vel per scan out.

    python -m services.arbiter [--deadline S] [--mode MODE] [--matrix FILE] [--shield on|off] [--fleet]
                               [bus options]

The pairing is in pairing.py, the decision in decision.py, the shield in shield.py; this
file declares the keys, feeds them and publishes. One worker thread: it waits for input at most until the earliest open tick's
deadline, so stale stops go out on time without a timer thread. With --fleet it serves every
robot (nav/*/scan, policy, risk and episode in; each robot's nav/<robot>/cmd_vel out), each
robot paired apart from the others, so its commands are those an arbiter of its own gives.
"""
from __future__ import annotations

import argparse
import math
import time

from common.bus import add_bus_args, open_session
from common.contract import ARBITER_DEADLINE_S, MODES
from common.messages import CMD_VEL, EPISODE, POLICY, RISK, SCAN
from common.runtime import Input, Node, Output, RobotPublishers, ServiceRuntime
from services.arbiter.decision import MATRIX_FILE_HELP, DecisionMatrix, MatrixError, apply_shield, command_for, load_matrix
from services.arbiter.pairing import Pairing, Tick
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


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.arbiter", formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Scales the policy's command by the decision matrix, one cmd_vel per scan.",
        epilog="--matrix FILE: " + MATRIX_FILE_HELP)
    parser.add_argument("--deadline", type=float, default=ARBITER_DEADLINE_S, metavar="S",
                        help="wall seconds after a scan to wait for its policy and risk before a "
                             f"stale stop (default {ARBITER_DEADLINE_S})")
    # Checked below rather than with argparse's choices, whose error is the whole usage
    # block: a bad option is one line, as for every other option here.
    parser.add_argument("--mode", default="full", metavar="|".join(MODES),
                        help="what sets alpha: the full matrix, its uncertainty row, its risk "
                             "column, or 1.0 (default full)")
    parser.add_argument("--matrix", metavar="FILE",
                        help="decision matrix and thresholds, JSON or YAML (default: the seed's)")
    parser.add_argument("--shield", default="on", metavar="on|off",
                        help="pass every command through the shield, which slows, turns or stops "
                             "it so the robot can always stop before contact (default on; off is "
                             "the seed's arbiter exactly)")
    parser.add_argument("--fleet", action="store_true",
                        help="serve every robot: nav/*/scan, policy, risk and episode in, each robot's "
                             "nav/<robot>/cmd_vel out, each paired apart; status and liveliness stay "
                             "under --robot")
    add_bus_args(parser)
    args = parser.parse_args(argv)
    if args.shield not in ("on", "off"):
        parser.exit(2, f"error: --shield must be on or off, got {args.shield!r}\n")
    if args.mode not in MODES:
        parser.exit(2, f"error: unknown --mode {args.mode!r} (known: {', '.join(MODES)})\n")
    if not (math.isfinite(args.deadline) and args.deadline > 0):
        parser.exit(2, f"error: --deadline must be a positive number of seconds, got {args.deadline}\n")
    try:
        args.decision_matrix = load_matrix(args.matrix) if args.matrix else DecisionMatrix()
    except MatrixError as exc:
        parser.exit(2, f"error: --matrix {exc}\n")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    matrix = args.decision_matrix
    pairings: dict[str, Pairing] = {}      # robot -> its pairing (one robot unless --fleet)
    reasons = {"ok": 0, "stale": 0, "invalid": 0}
    shielded = dict.fromkeys(SHIELD_WORDS, 0)

    def pairing_of(robot: str) -> Pairing:
        if robot not in pairings:
            pairings[robot] = Pairing(args.deadline)
        return pairings[robot]

    def status_extra() -> dict:
        counters = {name: sum(getattr(p, name) for p in list(pairings.values()))
                    for name in ("dropped_seqs", "late", "duplicate_scans", "open_ticks", "early_inputs")}
        return {"mode": args.mode, "deadline": args.deadline, "matrix": args.matrix or "seed",
                "shield": args.shield, "shielded": shielded, **reasons, **counters,
                "fleet": args.fleet, "robots": len(pairings)}

    with open_session(args) as session, \
            ServiceRuntime(FLEET_NODE if args.fleet else NODE, args.robot, session, status_extra) as rt:
        commands = RobotPublishers(rt, "cmd_vel")
        if not args.fleet:
            commands.for_robot(args.robot)   # declared before the token, as every output
            pairing_of(args.robot)

        def publish(robot: str, ticks: list[Tick]) -> None:
            for tick in ticks:
                cmd = command_for(args.mode, matrix, tick.stamp, tick.policy, tick.risk)
                if cmd.reason == "ok":
                    cmd = apply_shield(cmd, tick.scan, tick.period, enforce=args.shield == "on")
                    shielded[cmd.shield] += args.shield == "on"
                commands.for_robot(robot).put({"seq": tick.seq, "stamp": tick.stamp, **vars(cmd)})
                reasons[cmd.reason] += 1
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
            pairing = pairing_of(robot)
            if sample.input == "episode":
                if msg["event"] == "start":
                    pairing.new_episode()
            elif sample.input == "scan":
                publish(robot, pairing.scan(msg["seq"], msg["stamp"], sample.t_recv, msg))
            else:
                publish(robot, getattr(pairing, sample.input)(msg))
    return 0
