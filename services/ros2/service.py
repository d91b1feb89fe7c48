"""The ros2 bridge's Zenoh shell: a ROS 2 robot on rmw_zenoh in, the contract's keys out.

    python -m services.ros2 [--domain N] [--scan-topic T] [--odom-topic T]
                            [--cmd-topic T] [--cmd-type Twist|TwistStamped] [bus options]

Keys, tokens and attachments are common/rmw_zenoh.py's (the recorder and the Foxglove
export read ROS 2 keys too); CDR and the conversions are convert.py's; this file declares
the inputs and outputs and the node's liveliness tokens, and moves messages.
"""
from __future__ import annotations

import argparse
import math
import re
import time
from collections import deque

import zenoh

from common import rmw_zenoh as rmw
from common.bus import add_bus_args, open_session
from common.messages import CMD_VEL, ODOM, SCAN, MessageError
from common.runtime import Input, Node, Output, ServiceRuntime
from services.ros2 import convert

# A scan for an old tick is of no use to the arbiter; the robot's driver runs at 5-10 Hz.
RING = 16
# Commands for seqs that have not been answered yet, newest kept: a bound against a flood.
PENDING = 64
NODE_NAME = "wary_bridge"
DEFAULT_MAX_AGE_S = 0.25
# A scan's odom is the Odometry stamped nearest the scan, from the newest ODOM_RING that came;
# it goes out once one stamped at or after the scan has come, or --odom-wait after the scan.
ODOM_RING = 32
DEFAULT_ODOM_WAIT_S = 0.25

NODE = Node("ros2",
            inputs={"ros_scan": Input(rmw.topic_key(0, "/scan", convert.LASER_SCAN), None, capacity=RING),
                    "ros_odom": Input(rmw.topic_key(0, "/odom", convert.ODOMETRY), None, capacity=RING),
                    "cmd_vel": Input("nav/{robot}/cmd_vel", CMD_VEL, capacity=RING)},
            outputs={"scan": Output("nav/{robot}/scan", SCAN),
                     "odom": Output("nav/{robot}/odom", ODOM)})


# An absolute ROS topic name: segments of letters, digits and _, none starting with a digit.
TOPIC_NAME = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog="python -m services.ros2",
        description="Bridges a ROS 2 robot on rmw_zenoh to the stack, with no ROS installation: "
                    "its LaserScan becomes nav/<r>/scan (360 beams, resampled by angle), its "
                    "Odometry nav/<r>/odom, and each nav/<r>/cmd_vel of the arbiter one Twist on "
                    "its cmd_vel topic. Connect it to the robot's Zenoh router (rmw_zenohd, "
                    "e.g. --connect tcp/192.168.1.20:7447).")
    parser.add_argument("--domain", type=int, default=0, metavar="N",
                        help="the robot's ROS_DOMAIN_ID (default 0)")
    parser.add_argument("--scan-topic", default="/scan", metavar="TOPIC",
                        help="sensor_msgs/msg/LaserScan topic (default /scan)")
    parser.add_argument("--odom-topic", default="/odom", metavar="TOPIC",
                        help="nav_msgs/msg/Odometry topic (default /odom)")
    parser.add_argument("--cmd-topic", default="/cmd_vel", metavar="TOPIC",
                        help="the velocity command topic (default /cmd_vel)")
    parser.add_argument("--cmd-type", default="Twist", metavar="Twist|TwistStamped",
                        help="geometry_msgs type of the command: Twist (Humble-era drivers, "
                             "turtlebot3_node) or TwistStamped (ros2_control's diff_drive_controller "
                             "from Jazzy on); default Twist")
    parser.add_argument("--max-age", type=float, default=DEFAULT_MAX_AGE_S, metavar="S",
                        help="a cmd_vel that comes more than S wall seconds after its scan went out "
                             f"is stale and not sent: the robot's driver timeout stops it (default {DEFAULT_MAX_AGE_S})")
    parser.add_argument("--odom-wait", type=float, default=DEFAULT_ODOM_WAIT_S, metavar="S",
                        help="a scan's odom is the Odometry stamped nearest the scan: it goes out once an "
                             "Odometry stamped at or after the scan has come, or S wall seconds after the "
                             f"scan with the newest before it (default {DEFAULT_ODOM_WAIT_S})")
    add_bus_args(parser)
    args = parser.parse_args(argv)
    for option in ("scan_topic", "odom_topic", "cmd_topic"):
        if not TOPIC_NAME.fullmatch(getattr(args, option)):
            parser.exit(2, f"error: --{option.replace('_', '-')}: {getattr(args, option)!r} is not an absolute "
                           "ROS topic name such as /scan (segments of letters, digits and _, none "
                           "starting with a digit)\n")
    if args.cmd_type not in convert.CMD_TYPES:
        parser.exit(2, f"error: --cmd-type must be Twist or TwistStamped, got {args.cmd_type!r}\n")
    if not 0 <= args.domain <= 232:
        parser.exit(2, f"error: --domain must be a ROS_DOMAIN_ID from 0 to 232, got {args.domain}\n")
    for option in ("max_age", "odom_wait"):
        if not (math.isfinite(getattr(args, option)) and getattr(args, option) > 0):
            parser.exit(2, f"error: --{option.replace('_', '-')} must be a positive number of seconds, "
                           f"got {getattr(args, option)}\n")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    cmd_type = convert.CMD_TYPES[args.cmd_type]
    node = (NODE.with_key("ros_scan", rmw.topic_key(args.domain, args.scan_topic, convert.LASER_SCAN))
                .with_key("ros_odom", rmw.topic_key(args.domain, args.odom_topic, convert.ODOMETRY)))
    cmd_key = rmw.topic_key(args.domain, args.cmd_topic, cmd_type)
    counts = {"scans": 0, "odoms": 0, "commands_sent": 0, "stale": 0, "unmatched": 0, "scans_without_odom": 0}
    sent_at: dict[int, float] = {}     # seq -> monotonic time its scan went out, until answered
    odometry: deque[tuple[float, convert.Pose]] = deque(maxlen=ODOM_RING)   # (stamp, pose), newest last
    # seq -> (its scan's stamp, when the scan came): scans whose odom has not gone out yet.
    awaiting_odom: dict[int, tuple[float, float]] = {}
    seq = 0

    def status_extra() -> dict:
        return {"domain": args.domain, "scan_key": node.inputs["ros_scan"].key,
                "odom_key": node.inputs["ros_odom"].key, "cmd_key": cmd_key, **counts}

    with open_session(args) as session, \
            ServiceRuntime(node, args.robot, session, status_extra) as rt:
        ros_node = rmw.NodeName(args.domain, str(session.info.zid()), 0, NODE_NAME)
        cmd_token = rmw.token(ros_node, rmw.PUBLISHER, 3, args.cmd_topic, cmd_type, rmw.DEFAULT_QOS)
        cmd_gid = rmw.gid(cmd_token)
        tokens = [rmw.token(ros_node, rmw.NODE, 0),
                  rmw.token(ros_node, rmw.SUBSCRIPTION, 1, args.scan_topic, convert.LASER_SCAN, rmw.SENSOR_QOS),
                  rmw.token(ros_node, rmw.SUBSCRIPTION, 2, args.odom_topic, convert.ODOMETRY, rmw.DEFAULT_QOS),
                  cmd_token]
        declared = [session.liveliness().declare_token(t) for t in tokens]
        cmd_publisher = session.declare_publisher(cmd_key, congestion_control=zenoh.CongestionControl.BLOCK,
                                                  express=True)
        scan_out, odom_out = rt.publisher("scan"), rt.publisher("odom")

        def send_odometry(now: float) -> None:
            """The odom of each scan that has its Odometry now: one stamped at or after the scan
            has come, or its wait is over. `now` is the arrival time of the sample just taken
            (the monotonic clock when none came), so a bridge that falls behind still pairs
            each scan with Odometry that had already arrived."""
            newest = max((stamp for stamp, _ in odometry), default=-math.inf)
            for n, (stamp, came) in list(awaiting_odom.items()):
                if newest < stamp and now - came < args.odom_wait and len(awaiting_odom) <= PENDING:
                    continue
                del awaiting_odom[n]
                if odometry:
                    pose = min(odometry, key=lambda sp: abs(sp[0] - stamp))[1]
                    odom_out.put(convert.contract_odom(pose, n, stamp))
                else:
                    counts["scans_without_odom"] += 1

        rt.set_ready()
        rt.log.info("ROS 2 domain %d: %s -> scan, %s -> odom, cmd_vel -> %s (%s)", args.domain,
                    args.scan_topic, args.odom_topic, args.cmd_topic, args.cmd_type)
        try:
            while rt.running:
                wait_ends = min((came + args.odom_wait for _, came in awaiting_odom.values()), default=None)
                sample = rt.next_sample(None if wait_ends is None else max(0.0, wait_ends - time.monotonic()))
                if sample is None:
                    send_odometry(time.monotonic())
                    continue
                try:
                    if sample.input == "ros_scan":
                        scan = convert.decode(sample.payload, convert.LASER_SCAN, sample.key)
                        convert.check_scan(scan, sample.key)
                        msg = convert.contract_scan(scan, seq)
                        sent_at[seq] = time.monotonic()
                        while len(sent_at) > PENDING:
                            sent_at.pop(next(iter(sent_at)))
                        rt.last_seq = seq
                        scan_out.put(msg)
                        awaiting_odom[seq] = (msg["stamp"], sample.t_recv)
                        counts["scans"] += 1
                        seq += 1
                    elif sample.input == "ros_odom":
                        odom = convert.decode(sample.payload, convert.ODOMETRY, sample.key)
                        odometry.append((convert.seconds(odom.header.stamp), convert.pose_of(odom, sample.key)))
                        counts["odoms"] += 1
                    else:
                        cmd = sample.msg
                        went_out = sent_at.pop(cmd["seq"], None)
                        if went_out is None:
                            counts["unmatched"] += 1      # not a scan of ours, or answered already
                        elif sample.t_recv - went_out > args.max_age:
                            counts["stale"] += 1
                        else:
                            # The arbiter's own stop (reason stale or invalid, v = w = 0) is a
                            # command like any other: sent, it stops the robot at once.
                            n = counts["commands_sent"] + 1
                            cmd_publisher.put(convert.twist_cdr(cmd["v"], cmd["w"], cmd_type, cmd["stamp"]),
                                              attachment=rmw.attachment(n, time.time_ns(), cmd_gid))
                            counts["commands_sent"] = n
                except MessageError as exc:
                    rt.reject(exc)
                send_odometry(sample.t_recv)
        finally:
            cmd_publisher.undeclare()
            for t in declared:
                t.undeclare()
    return 0
