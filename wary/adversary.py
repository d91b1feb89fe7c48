"""A policy that is wrong and sure of itself, as a process that honours the policy contract.

    python -m wary.adversary --policy nearest|straight|swing|reverse|expert [--seed N] [bus options]

It answers every scan on nav/<r>/policy with the adversary's command and u = 0 (total
certainty), so the decision matrix never slows it: whatever keeps the robot from contact is
the shield. `wary up --replace policy="python -m wary.adversary --policy straight"` drives a
real stack with it; `wary stress` runs the same adversaries without the bus. `expert` is no
adversary but the yardstick: the scripted expert's command in the policy's place, so that
`wary campaign --policy expert` measures what the expert does through the same stack.
"""
from __future__ import annotations

import argparse

from common.bus import add_bus_args, open_session
from common.contract import DEFAULT_WORLD
from common.messages import POLICY, SCAN, scan_ranges
from common.options import OneLineParser
from common.runtime import Input, Node, Output, ServiceRuntime
from wary.stress import Run, make_policy

# The adversaries that need no model and no other world: a function of the scan and the tick.
STACK_ADVERSARIES = ("nearest", "straight", "swing", "reverse", "expert")
SCAN_RING = 16

# The service name the stack waits for and the arbiter's inputs expect.
NODE = Node("policy",
            inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=SCAN_RING)},
            outputs={"policy": Output("nav/{robot}/policy", POLICY)})


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = OneLineParser(prog="python -m wary.adversary", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--policy", default="straight", metavar="|".join(STACK_ADVERSARIES),
                        help="which adversary (default straight)")
    parser.add_argument("--seed", type=int, default=0, help="unused by these adversaries; accepted "
                                                             "like the policy service's (default 0)")
    add_bus_args(parser)
    args = parser.parse_args(argv)
    if args.policy not in STACK_ADVERSARIES:
        parser.exit(2, f"error: unknown --policy {args.policy!r} (known: {', '.join(STACK_ADVERSARIES)})\n")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    policy = make_policy(args.policy, Run(DEFAULT_WORLD, args.policy, args.seed, 0.0, True))
    with open_session(args) as session, ServiceRuntime(NODE, args.robot, session) as rt:
        publisher = rt.publisher("policy")
        rt.set_ready()
        for sample in rt.samples():
            scan = sample.msg
            v, w, u = policy(scan_ranges(scan), scan["range_min"], scan["seq"])
            publisher.put({"seq": scan["seq"], "stamp": scan["stamp"], "v": v, "w": w,
                           "sigma_v": 0.0, "sigma_w": 0.0, "u": u, "samples": 1,
                           "model": f"adversary-{args.policy}", "infer_ms": 0.0})
            rt.last_seq = scan["seq"]
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
