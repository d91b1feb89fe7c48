"""The arbiter's Zenoh shell: scan, policy and risk in; one cmd_vel per scan out.

    python -m services.arbiter [--deadline S] [--mode MODE] [--matrix FILE] [--shield on|off] [bus options]

The pairing is in pairing.py, the decision in decision.py, the shield in shield.py; this
file declares the keys, feeds them and publishes. One worker thread: it waits for input at most until the earliest open tick's
deadline, so stale stops go out on time without a timer thread.
"""
from __future__ import annotations

import argparse
import math
import time

from common.bus import add_bus_args, open_session
from common.contract import ARBITER_DEADLINE_S, MODES
from common.messages import CMD_VEL, EPISODE, POLICY, RISK, SCAN
from common.runtime import Input, Node, Output, ServiceRuntime
from services.arbiter.decision import (MATRIX_FILE_HELP, DecisionMatrix, MatrixError, apply_shield,
                                       command_for, load_matrix)
from services.arbiter.shield import WORDS as SHIELD_WORDS
from services.arbiter.pairing import Pairing, Tick

# All three inputs are rings (drop oldest): a command built on an old scan is worse than
# none, so a lagging worker sheds the oldest samples. Losing a scan means no command for that
# seq (the sim holds or times out to zero); losing a policy or risk makes that seq stale.
# Either way the robot stops, never acts late.
RING = 16

NODE = Node("arbiter",
            inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=RING),
                    "policy": Input("nav/{robot}/policy", POLICY, capacity=RING),
                    "risk": Input("nav/{robot}/risk", RISK, capacity=RING),
                    "episode": Input("nav/{robot}/episode", EPISODE, capacity=RING)},
            outputs={"cmd_vel": Output("nav/{robot}/cmd_vel", CMD_VEL)})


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
    pairing = Pairing(args.deadline)
    reasons = {"ok": 0, "stale": 0, "invalid": 0}
    shielded = dict.fromkeys(SHIELD_WORDS, 0)

    def status_extra() -> dict:
        return {"mode": args.mode, "deadline": args.deadline, "matrix": args.matrix or "seed",
                "shield": args.shield, "shielded": shielded, **reasons, "dropped_seqs": pairing.dropped_seqs, "late": pairing.late,
                "duplicate_scans": pairing.duplicate_scans, "open_ticks": pairing.open_ticks,
                "early_inputs": pairing.early_inputs}

    with open_session(args) as session, \
            ServiceRuntime(NODE, args.robot, session, status_extra) as rt:
        publisher = rt.publisher("cmd_vel")

        def publish(ticks: list[Tick]) -> None:
            for tick in ticks:
                cmd = command_for(args.mode, matrix, tick.stamp, tick.policy, tick.risk)
                if cmd.reason == "ok":
                    cmd = apply_shield(cmd, tick.scan, tick.period, enforce=args.shield == "on")
                    shielded[cmd.shield] += args.shield == "on"
                publisher.put({"seq": tick.seq, "stamp": tick.stamp, **vars(cmd)})
                reasons[cmd.reason] += 1
                rt.last_seq = tick.seq

        rt.set_ready()
        while rt.running:
            deadline = pairing.next_deadline()
            sample = rt.next_sample(None if deadline is None else max(0.0, deadline - time.monotonic()))
            if sample is None:
                publish(pairing.expire(time.monotonic()))
                continue
            # Judge each input by when it arrived, not when the worker got to it.
            publish(pairing.expire(sample.t_recv))
            msg = sample.msg
            if sample.input == "episode":
                if msg["event"] == "start":
                    pairing.new_episode()
            elif sample.input == "scan":
                publish(pairing.scan(msg["seq"], msg["stamp"], sample.t_recv, msg))
            else:
                publish(getattr(pairing, sample.input)(msg))
    return 0
