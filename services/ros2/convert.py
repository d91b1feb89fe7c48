"""ROS 2 messages <-> the contract's: CDR through `rosbags`, the rest numpy. No Zenoh.

- LaserScan -> contract scan: any beam count, angle range and range limits becomes the
  contract's 360 beams by common.scan_pairing.resample, the one resampling of the project
  (a bag's scans go through it too): the nearest input beam by angle, REP 117's values
  untouched, unseen angles and readings outside the scan's limits as the contract says.
- Odometry -> contract odom: x, y, yaw of the pose, v and w of the twist (the body frame's
  forward and yaw rates). `clearance` is the simulator's ground truth and a real robot has
  none: it is sent as navsim's CLEARANCE_CAP, what the sim says when nothing is in reach
  and the evaluation tools read as "none", with `clearance_known` False beside it.
- cmd_vel -> geometry_msgs/msg/Twist (or TwistStamped): linear.x = v, angular.z = w.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from common.messages import MAX_BEAMS, MessageError
from common.rmw_zenoh import typestore
from common.rosbag import yaw
from common.scan_pairing import ANGLE_INCREMENT, resample
from navsim.core import CLEARANCE_CAP

LASER_SCAN = "sensor_msgs/msg/LaserScan"
ODOMETRY = "nav_msgs/msg/Odometry"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
CMD_TYPES = {"Twist": TWIST, "TwistStamped": TWIST_STAMPED}

# TwistStamped's frame: the TurtleBot3's root link, whose x axis is the robot's forward.
CMD_FRAME = "base_footprint"

_STORE = typestore()
_T = _STORE.types
Header, Time = _T["std_msgs/msg/Header"], _T["builtin_interfaces/msg/Time"]
Vector3, Twist, TwistStamped = _T["geometry_msgs/msg/Vector3"], _T[TWIST], _T[TWIST_STAMPED]


def decode(payload: bytes, ros_type: str, key: str):
    """The rosbags message in `payload`; MessageError naming the key when it is not CDR of
    that type (rosbags raises several unrelated types for a short or corrupt buffer)."""
    try:
        return _STORE.deserialize_cdr(payload, ros_type)
    except Exception as exc:
        raise MessageError(key, None, f"not CDR of {ros_type} ({type(exc).__name__}: {exc})") from None


def seconds(stamp) -> float:
    return stamp.sec + stamp.nanosec * 1e-9


def check_scan(msg, key: str) -> None:
    n = len(msg.ranges)
    if n == 0 or n > MAX_BEAMS:
        raise MessageError(key, "ranges", f"{n} beams (need 1 to {MAX_BEAMS})")
    for field in ("angle_min", "angle_increment", "range_min", "range_max"):
        if not math.isfinite(getattr(msg, field)):
            raise MessageError(key, field, f"non-finite value {getattr(msg, field)}")
    if msg.angle_increment == 0:
        raise MessageError(key, "angle_increment", "is zero")
    if not 0 <= msg.range_min < msg.range_max:
        raise MessageError(key, "range_min", f"need 0 <= range_min < range_max, got "
                                             f"{msg.range_min} and {msg.range_max}")


def contract_scan(msg, seq: int) -> dict:
    """A contract scan from a decoded, checked LaserScan."""
    return {"seq": seq, "stamp": seconds(msg.header.stamp), "angle_min": 0.0,
            "angle_increment": ANGLE_INCREMENT, "range_min": float(msg.range_min),
            "range_max": float(msg.range_max),
            "ranges": resample(msg.ranges, msg.angle_min, msg.angle_increment, msg.range_min,
                               msg.range_max).tobytes()}


@dataclass(frozen=True)
class Pose:
    x: float
    y: float
    yaw: float
    v: float
    w: float


def pose_of(msg, key: str) -> Pose:
    p, q, t = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
    pose = Pose(float(p.x), float(p.y), yaw(q), float(t.linear.x), float(t.angular.z))
    for field in ("x", "y", "yaw", "v", "w"):
        if not math.isfinite(getattr(pose, field)):
            raise MessageError(key, field, f"non-finite value {getattr(pose, field)}")
    return pose


def contract_odom(pose: Pose, seq: int, stamp: float) -> dict:
    return {"seq": seq, "stamp": stamp, "x": pose.x, "y": pose.y, "yaw": pose.yaw, "v": pose.v,
            "w": pose.w, "clearance": CLEARANCE_CAP, "clearance_known": False}


def twist_cdr(v: float, w: float, ros_type: str, stamp: float) -> bytes:
    """CDR of the command; TwistStamped carries `stamp` (the scan's ROS time) in CMD_FRAME."""
    twist = Twist(linear=Vector3(x=float(v), y=0.0, z=0.0), angular=Vector3(x=0.0, y=0.0, z=float(w)))
    if ros_type == TWIST_STAMPED:
        sec = math.floor(stamp)
        header = Header(stamp=Time(sec=sec, nanosec=min(int(round((stamp - sec) * 1e9)), 999_999_999)),
                        frame_id=CMD_FRAME)
        return bytes(_STORE.serialize_cdr(TwistStamped(header=header, twist=twist), ros_type))
    return bytes(_STORE.serialize_cdr(twist, ros_type))
