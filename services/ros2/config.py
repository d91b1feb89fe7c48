"""The ros2 bridge's options: `python -m services.ros2 --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass

from common.options import option
from services.ros2.convert import CMD_TYPES

# A cmd_vel later than this after its scan is of no use: the robot has moved on.
DEFAULT_MAX_AGE_S = 0.25
# How long a scan's odom waits for an Odometry stamped at or after the scan.
DEFAULT_ODOM_WAIT_S = 0.25

# An absolute ROS topic name: segments of letters, digits and _, none starting with a digit.
TOPIC_NAME = re.compile(r"(/[A-Za-z_][A-Za-z0-9_]*)+")


@dataclass(frozen=True)
class Ros2Config:
    domain: int = option(0, "the robot's ROS_DOMAIN_ID", metavar="N")
    scan_topic: str = option("/scan", "sensor_msgs/msg/LaserScan topic", metavar="TOPIC")
    odom_topic: str = option("/odom", "nav_msgs/msg/Odometry topic", metavar="TOPIC")
    cmd_topic: str = option("/cmd_vel", "the velocity command topic", metavar="TOPIC")
    cmd_type: str = option("Twist", "geometry_msgs type of the command: Twist (Humble-era drivers, turtlebot3_node) "
                                    "or TwistStamped (ros2_control's diff_drive_controller from Jazzy on)",
                           metavar="Twist|TwistStamped")
    max_age: float = option(DEFAULT_MAX_AGE_S, "a cmd_vel that comes more than S wall seconds after its scan went "
                                               "out is stale and not sent: the robot's driver timeout stops it",
                            metavar="S")
    odom_wait: float = option(DEFAULT_ODOM_WAIT_S, "a scan's odom is the Odometry stamped nearest the scan: it goes "
                                                   "out once an Odometry stamped at or after the scan has come, or S "
                                                   "wall seconds after the scan with the newest before it",
                              metavar="S")

    def __post_init__(self):
        for name in ("scan_topic", "odom_topic", "cmd_topic"):
            if not TOPIC_NAME.fullmatch(getattr(self, name)):
                raise ValueError(f"--{name.replace('_', '-')}: {getattr(self, name)!r} is not an absolute ROS topic "
                                 "name such as /scan (segments of letters, digits and _, none starting with a digit)")
        if self.cmd_type not in CMD_TYPES:
            raise ValueError(f"--cmd-type must be Twist or TwistStamped, got {self.cmd_type!r}")
        if not 0 <= self.domain <= 232:
            raise ValueError(f"--domain must be a ROS_DOMAIN_ID from 0 to 232, got {self.domain}")
        for name in ("max_age", "odom_wait"):
            if not (math.isfinite(getattr(self, name)) and getattr(self, name) > 0):
                raise ValueError(f"--{name.replace('_', '-')} must be a positive number of seconds, "
                                 f"got {getattr(self, name)}")
