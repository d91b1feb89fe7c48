"""The safety service's Zenoh shell: scan in, risk out, one per scan with its seq and stamp.

    python -m services.safety [--risk-profile NAME] [--fleet] [bus options]

The options are config.py's, the maths is in risk.py; this file declares the keys, calls it and publishes. With --fleet
it serves every robot: nav/*/scan in, each robot's nav/<robot>/risk out (a scan's risk
depends on that scan alone, so a robot's risks are those it would get from a safety of its
own).
"""
from __future__ import annotations

import argparse

from common import options
from common.bus import add_bus_args, open_session
from common.messages import RISK, SCAN, scan_ranges
from common.runtime import Input, Node, Output, RobotPublishers, ServiceRuntime
from services.safety.config import SafetyConfig
from services.safety.risk import PROFILES, risk_from_scan

# A risk for an old scan is of no use (the arbiter has stopped the robot for that seq
# already), so the scan input is a ring: if the worker ever lags, the oldest scans go. Deep
# enough that a burst (a replay, a checker) is not lost: a scan takes microseconds here, so
# a full ring is drained long before the arbiter's deadline.
SCAN_RING = 16

# --fleet: one ring for every robot's scans, 64 each for a fleet of 64.
FLEET_RING = 4096

# --fleet reads fleet_scans in place of scan.
NODE = Node("safety",
            inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=SCAN_RING),
                    "fleet_scans": Input("nav/*/scan", SCAN, capacity=FLEET_RING)},
            outputs={"risk": Output("nav/{robot}/risk", RISK)})


def parse_args(argv: list[str] | None) -> tuple[SafetyConfig, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(SafetyConfig, prog="python -m services.safety",
                                description="LiDAR collision risk for every scan.")
    add_bus_args(parser)
    return options.parse(SafetyConfig, parser, argv)


def main(argv: list[str] | None = None) -> int:
    config, args = parse_args(argv)
    profile = PROFILES[config.risk_profile]
    faults = 0
    risks: RobotPublishers | None = None

    def status_extra() -> dict:
        return {"profile": profile.name, "sensor_faults": faults, "fleet": config.fleet,
                "robots": len(risks.by_robot) if risks else 0}

    with open_session(args) as session, \
            ServiceRuntime(NODE.only("fleet_scans" if config.fleet else "scan"), args.robot, session,
                           status_extra) as rt:
        risks = RobotPublishers(rt, "risk")
        if not config.fleet:
            risks.for_robot(args.robot)   # declared before the token, as every output
        rt.set_ready()
        for sample in rt.samples():
            if rt.admit(sample.key) is None:
                continue
            scan = sample.msg
            r = risk_from_scan(scan_ranges(scan), scan["angle_min"], scan["angle_increment"], profile)
            if r.sensor_fault:
                faults += 1
            rt.last_seq = scan["seq"]   # before the put: a status query never lags the answer
            risks.for_key(sample.key).put({
                "seq": scan["seq"], "stamp": scan["stamp"], "risk": r.risk, "level": r.level,
                "min_range": r.min_range, "bearing": r.bearing, "profile": profile.name,
                "nan_beams": r.nan_beams, "sensor_fault": r.sensor_fault})
    return 0
