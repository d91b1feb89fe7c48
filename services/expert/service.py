"""The expert service's Zenoh shell: scan in, expert (v, w) out, one per scan, same seq/stamp.

    python -m services.expert [bus options]            the scripted expert (controller.py)
    python -m services.expert --teleop [bus options]   a person at the keyboard instead
    python -m services.expert --style teleop-like      a simulated person at the keyboard (person.py)

Both answer every scan on nav/<robot>/expert, so the sim's `--lockstep --drive expert` and the
recorder work the same with either; in teleop the answer is the current keyboard command.
"""
from __future__ import annotations

import argparse

from common import options
from common.bus import add_bus_args, open_session
from common.messages import EXPERT, SCAN, scan_ranges
from common.runtime import Input, Node, Output, ServiceRuntime
from services.expert.config import ExpertConfig
from services.expert.controller import ExpertParams, command_from_scan
from services.expert.person import PersonLikeExpert
from services.expert.teleop import BANNER, BANNER_EVERY, QUIT_KEYS, Keyboard, TeleopCommand, apply_key, say

# The expert labels every scan: beside a lockstep stack (wary up --lockstep, dagger, the
# study) the sim does not wait for it, and each label it drops is a scan the recording has no
# label for. With a ring of 8 (63 ms of scans at a lockstep stack's x25) a quiet machine
# running the suite on two workers lost 5 labels of 151. 256 scans are seconds of lag at any
# lockstep speed, 0.4 MB at most. Driving the sim (--drive expert) the sim waits for each of
# its commands, so there is never more than one scan to answer.
SCAN_RING = 256

NODE = Node("expert",
            inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=SCAN_RING)},
            outputs={"expert": Output("nav/{robot}/expert", EXPERT)})
# How long the teleop loop waits for a scan before it looks at the keyboard again.
TELEOP_POLL_S = 0.02


def parse_args(argv: list[str] | None) -> tuple[ExpertConfig, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(
        ExpertConfig, prog="python -m services.expert",
        description="The demonstrator: a scripted reactive expert (default) or keyboard teleop, "
                    "answering every scan on nav/<robot>/expert.")
    add_bus_args(parser)
    return options.parse(ExpertConfig, parser, argv)


def main(argv: list[str] | None = None) -> int:
    config, args = parse_args(argv)
    if config.teleop:
        with Keyboard() as keyboard:
            return serve(config, args, keyboard)
    return serve(config, args, None)


def serve(config: ExpertConfig, args: argparse.Namespace, keyboard: Keyboard | None) -> int:
    params = ExpertParams()
    person = PersonLikeExpert(seed=config.seed) if config.style == "teleop-like" else None
    teleop = TeleopCommand()
    lines = 0

    def status_extra() -> dict:
        return {"mode": "teleop" if keyboard else config.style}

    with open_session(args) as session, \
            ServiceRuntime(NODE, args.robot, session, status_extra) as rt:
        publisher = rt.publisher("expert")
        rt.set_ready()
        if keyboard:
            say(BANNER)
        while rt.running:
            if keyboard:
                key = keyboard.read(0.0)
                if key in QUIT_KEYS:
                    rt.stop()
                    break
                changed = apply_key(teleop, key) if key else None
                if changed is not None:
                    teleop = changed
                    if lines % BANNER_EVERY == 0 and lines:
                        say(BANNER)
                    say(teleop.describe())
                    lines += 1
            sample = rt.next_sample(TELEOP_POLL_S if keyboard else 0.1)
            if sample is None:
                continue
            scan = sample.msg
            if keyboard:
                v, w = teleop.v, teleop.w
            elif person:
                v, w = person.command(scan_ranges(scan), scan["angle_min"], scan["angle_increment"],
                                      scan["range_min"], scan["range_max"])
            else:
                v, w = command_from_scan(scan_ranges(scan), scan["angle_min"], scan["angle_increment"],
                                         scan["range_min"], scan["range_max"], params)
            # Before the put, so a status query answered once the command is out sees its seq.
            rt.last_seq = scan["seq"]
            publisher.put({"seq": scan["seq"], "stamp": scan["stamp"], "v": v, "w": w})
    return 0
