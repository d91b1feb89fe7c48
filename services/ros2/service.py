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
import time
from collections import deque

import zenoh

from common import options
from common import rmw_zenoh as rmw
from common.bus import add_bus_args, open_session
from common.messages import CMD_VEL, ODOM, SCAN, MessageError
from common.runtime import Input, Node, Output, ServiceRuntime
from services.ros2 import convert
from services.ros2.config import Ros2Config

# A scan for an old tick is of no use to the arbiter; the robot's driver runs at 5-10 Hz.
RING = 16
# Commands for seqs that have not been answered yet, newest kept: a bound against a flood.
PENDING = 64
NODE_NAME = "wary_bridge"
# A scan's odom is the Odometry stamped nearest the scan, from the newest ODOM_RING that came;
# it goes out once one stamped at or after the scan has come, or --odom-wait after the scan.
ODOM_RING = 32

NODE = Node("ros2",
            inputs={"ros_scan": Input(rmw.topic_key(0, "/scan", convert.LASER_SCAN), None, capacity=RING),
                    "ros_odom": Input(rmw.topic_key(0, "/odom", convert.ODOMETRY), None, capacity=RING),
                    "cmd_vel": Input("nav/{robot}/cmd_vel", CMD_VEL, capacity=RING)},
            outputs={"scan": Output("nav/{robot}/scan", SCAN),
                     "odom": Output("nav/{robot}/odom", ODOM)})


def parse_args(argv: list[str] | None) -> tuple[Ros2Config, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(
        Ros2Config, prog="python -m services.ros2",
        description="Bridges a ROS 2 robot on rmw_zenoh to the stack, with no ROS installation: "
                    "its LaserScan becomes nav/<r>/scan (360 beams, resampled by angle), its "
                    "Odometry nav/<r>/odom, and each nav/<r>/cmd_vel of the arbiter one Twist on "
                    "its cmd_vel topic. Connect it to the robot's Zenoh router (rmw_zenohd, "
                    "e.g. --connect tcp/192.168.1.20:7447).")
    add_bus_args(parser)
    return options.parse(Ros2Config, parser, argv)


def main(argv: list[str] | None = None) -> int:
    config, args = parse_args(argv)
    cmd_type = convert.CMD_TYPES[config.cmd_type]
    node = (NODE.with_key("ros_scan", rmw.topic_key(config.domain, config.scan_topic, convert.LASER_SCAN))
                .with_key("ros_odom", rmw.topic_key(config.domain, config.odom_topic, convert.ODOMETRY)))
    cmd_key = rmw.topic_key(config.domain, config.cmd_topic, cmd_type)
    counts = {"scans": 0, "odoms": 0, "commands_sent": 0, "stale": 0, "unmatched": 0, "scans_without_odom": 0}

    def status_extra() -> dict:
        return {"domain": config.domain, "scan_key": node.inputs["ros_scan"].key,
                "odom_key": node.inputs["ros_odom"].key, "cmd_key": cmd_key, **counts}

    with open_session(args) as session, \
            ServiceRuntime(node, args.robot, session, status_extra) as rt:
        declared, cmd_gid = declare_ros_node(session, config, cmd_type)
        cmd_publisher = session.declare_publisher(cmd_key, congestion_control=zenoh.CongestionControl.BLOCK,
                                                  express=True)
        bridge = Bridge(config, rt, counts, cmd_publisher, cmd_type, cmd_gid)
        rt.set_ready()
        rt.log.info("ROS 2 domain %d: %s -> scan, %s -> odom, cmd_vel -> %s (%s)", config.domain,
                    config.scan_topic, config.odom_topic, config.cmd_topic, config.cmd_type)
        try:
            bridge.serve()
        finally:
            cmd_publisher.undeclare()
            for t in declared:
                t.undeclare()
    return 0


def declare_ros_node(session: zenoh.Session, config: Ros2Config, cmd_type: str) -> tuple[list, bytes]:
    """The bridge's node on the ROS graph, as rmw_zenoh's liveliness tokens (declared here;
    the caller undeclares them), and the GID of its cmd_vel publisher."""
    ros_node = rmw.NodeName(config.domain, str(session.info.zid()), 0, NODE_NAME)
    cmd_token = rmw.token(ros_node, rmw.PUBLISHER, 3, config.cmd_topic, cmd_type, rmw.DEFAULT_QOS)
    tokens = [rmw.token(ros_node, rmw.NODE, 0),
              rmw.token(ros_node, rmw.SUBSCRIPTION, 1, config.scan_topic, convert.LASER_SCAN, rmw.SENSOR_QOS),
              rmw.token(ros_node, rmw.SUBSCRIPTION, 2, config.odom_topic, convert.ODOMETRY, rmw.DEFAULT_QOS),
              cmd_token]
    return [session.liveliness().declare_token(t) for t in tokens], rmw.gid(cmd_token)


class Bridge:
    """The messages between the robot and the stack, and what the bridge holds between them:
    the scans not answered yet, those whose odom has not gone out, and the newest Odometry."""

    def __init__(self, config: Ros2Config, rt: ServiceRuntime, counts: dict, cmd_publisher: zenoh.Publisher,
                 cmd_type: str, cmd_gid: bytes):
        self.config, self.rt, self.counts = config, rt, counts
        self.cmd_publisher, self.cmd_type, self.cmd_gid = cmd_publisher, cmd_type, cmd_gid
        self.scan_out, self.odom_out = rt.publisher("scan"), rt.publisher("odom")
        self.sent_at: dict[int, float] = {}     # seq -> monotonic time its scan went out, until answered
        self.odometry: deque[tuple[float, convert.Pose]] = deque(maxlen=ODOM_RING)   # (stamp, pose), newest last
        # seq -> (its scan's stamp, when the scan came): scans whose odom has not gone out yet.
        self.awaiting_odom: dict[int, tuple[float, float]] = {}
        self.seq = 0

    def serve(self) -> None:
        """Take samples until the service stops; a scan's odom goes out as soon as it is due."""
        rt = self.rt
        while rt.running:
            wait_ends = min((came + self.config.odom_wait for _, came in self.awaiting_odom.values()), default=None)
            sample = rt.next_sample(None if wait_ends is None else max(0.0, wait_ends - time.monotonic()))
            if sample is None:
                self.send_odometry(time.monotonic())
                continue
            try:
                if sample.input == "ros_scan":
                    self.take_scan(sample)
                elif sample.input == "ros_odom":
                    self.take_odom(sample)
                else:
                    self.take_command(sample)
            except MessageError as exc:
                rt.reject(exc)
            self.send_odometry(sample.t_recv)

    def take_scan(self, sample) -> None:
        scan = convert.decode(sample.payload, convert.LASER_SCAN, sample.key)
        convert.check_scan(scan, sample.key)
        msg = convert.contract_scan(scan, self.seq)
        self.sent_at[self.seq] = time.monotonic()
        while len(self.sent_at) > PENDING:
            self.sent_at.pop(next(iter(self.sent_at)))
        self.rt.last_seq = self.seq
        self.scan_out.put(msg)
        self.awaiting_odom[self.seq] = (msg["stamp"], sample.t_recv)
        self.counts["scans"] += 1
        self.seq += 1

    def take_odom(self, sample) -> None:
        odom = convert.decode(sample.payload, convert.ODOMETRY, sample.key)
        self.odometry.append((convert.seconds(odom.header.stamp), convert.pose_of(odom, sample.key)))
        self.counts["odoms"] += 1

    def take_command(self, sample) -> None:
        cmd = sample.msg
        went_out = self.sent_at.pop(cmd["seq"], None)
        if went_out is None:
            self.counts["unmatched"] += 1      # not a scan of ours, or answered already
        elif sample.t_recv - went_out > self.config.max_age:
            self.counts["stale"] += 1
        else:
            # The arbiter's own stop (reason stale or invalid, v = w = 0) is a
            # command like any other: sent, it stops the robot at once.
            n = self.counts["commands_sent"] + 1
            self.cmd_publisher.put(convert.twist_cdr(cmd["v"], cmd["w"], self.cmd_type, cmd["stamp"]),
                                   attachment=rmw.attachment(n, time.time_ns(), self.cmd_gid))
            self.counts["commands_sent"] = n

    def send_odometry(self, now: float) -> None:
        """The odom of each scan that has its Odometry now: one stamped at or after the scan
        has come, or its wait is over. `now` is the arrival time of the sample just taken
        (the monotonic clock when none came), so a bridge that falls behind still pairs
        each scan with Odometry that had already arrived."""
        newest = max((stamp for stamp, _ in self.odometry), default=-math.inf)
        for n, (stamp, came) in list(self.awaiting_odom.items()):
            if newest < stamp and now - came < self.config.odom_wait and len(self.awaiting_odom) <= PENDING:
                continue
            del self.awaiting_odom[n]
            if self.odometry:
                pose = min(self.odometry, key=lambda sp: abs(sp[0] - stamp))[1]
                self.odom_out.put(convert.contract_odom(pose, n, stamp))
            else:
                self.counts["scans_without_odom"] += 1
