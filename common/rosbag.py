"""The one reader of ROS 2 bags: a robot's own recordings, read with `rosbags`.

    from common.rosbag import is_bag, read_robot_log

    log = read_robot_log("rosbag2_2026_12_20-10_00_00")     # or one .mcap / .db3 file
    log.scan_t, log.ranges, log.cmd_t, log.cmd_v, log.cmd_w, log.notes

A bag is a rosbag2 folder (metadata.yaml beside .mcap or .db3 storage: MCAP since Iron,
sqlite3 before) or a single ROS 2 storage file. What learning needs from it: the
`sensor_msgs/msg/LaserScan` topic, resampled to the contract's 360 beams
(common.scan_pairing.resample), the command topic (`geometry_msgs/msg/Twist`, or
`TwistStamped` as Jazzy's teleop sends), and how many `nav_msgs/msg/Odometry` messages there
are. Topics are named, or found by type when one topic has it (/scan and /cmd_vel win
when several do). Times are the bag's own (each message's receipt, seconds): Twist has no
header, and the bag's clock is the one every message has.

What cannot be used raises `BagError`, one line naming the bag. What can be used in part
is read in part and said so in `RobotLog.notes`: a bag whose recorder was killed (an MCAP
without its footer is read up to its last complete chunk through common.recording's
stream reader, a folder without metadata.yaml through its storage files), a storage file
that fails part way.
"""
from __future__ import annotations

import math
import os
import struct
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from common.contract import DEFAULT_ROBOT
from common.messages import BY_TOPIC, MessageError, decode_contract
from common.recording import MAGIC, Record, RecordingError, TruncatedRecordingWarning, key_matcher, read_messages
from common.robot import CLEARANCE_CAP
from common.scan_pairing import ANGLE_INCREMENT, resample

# Humble's definitions: a TurtleBot3's distribution. The four types are the same in Jazzy.
TYPESTORE = get_typestore(Stores.ROS2_HUMBLE)
LASER_SCAN = "sensor_msgs/msg/LaserScan"
TWIST = "geometry_msgs/msg/Twist"
TWIST_STAMPED = "geometry_msgs/msg/TwistStamped"
ODOMETRY = "nav_msgs/msg/Odometry"
COMMAND_TYPES = (TWIST, TWIST_STAMPED)
DEFAULT_SCAN_TOPIC, DEFAULT_CMD_TOPIC = "/scan", "/cmd_vel"
STORAGE_SUFFIXES = (".mcap", ".db3")


class BagError(Exception):
    """A bag that gives nothing to learn from: one line naming it and what was wrong."""


def _mcap_profile(path: Path) -> str | None:
    """The profile in an MCAP file's header ('ros2' for a ROS 2 bag, '' for the recorder's)."""
    try:
        with open(path, "rb") as f:
            head = f.read(len(MAGIC) + 1 + 8 + 4)
            if len(head) < len(MAGIC) + 13 or not head.startswith(MAGIC) or head[len(MAGIC)] != 0x01:
                return None
            (length,) = struct.unpack_from("<I", head, len(MAGIC) + 9)
            return f.read(length).decode(errors="replace")
    except (OSError, struct.error):
        return None


def is_bag(path: str | os.PathLike) -> bool:
    """A rosbag2 folder, a .db3 file, or an .mcap file of the ROS 2 profile. A folder without
    metadata.yaml (its recorder was killed) is a bag when its storage is named after it, as
    rosbag2 names it (`<folder>_0.mcap`); other folders merely hold bags."""
    path = Path(path)
    if path.is_dir():
        return (path / "metadata.yaml").is_file() or \
            any(p.name.startswith(path.name) for p in _storage_files(path))
    if path.suffix == ".db3":
        return True
    return path.suffix == ".mcap" and _mcap_profile(path) == "ros2"


def _storage_files(folder: Path) -> list[Path]:
    return sorted(p for p in folder.iterdir() if p.suffix == ".db3"
                  or (p.suffix == ".mcap" and _mcap_profile(p) == "ros2"))


@dataclass
class RobotLog:
    """What a bag holds for learning, as arrays in receipt order (seconds on the bag's clock)."""
    scan_topic: str
    cmd_topic: str
    scan_t: np.ndarray        # (N,) receipt
    scan_stamp: np.ndarray    # (N,) the scan's header stamp (the robot's clock)
    ranges: np.ndarray        # (N, 360) float32, the contract's beams
    range_min: np.ndarray     # (N,) float32
    range_max: np.ndarray     # (N,) float32
    cmd_t: np.ndarray         # (M,) receipt
    cmd_v: np.ndarray         # (M,) m/s
    cmd_w: np.ndarray         # (M,) rad/s
    odom: np.ndarray          # (K, 6): receipt, x, y, yaw, v, w of each Odometry (learning does not use it)
    invalid_scans: int = 0    # LaserScans that could not be decoded or used
    invalid_commands: int = 0
    notes: list[str] = field(default_factory=list)


def _pick(path: Path, topics: dict[str, str], wanted: tuple[str, ...], named: str | None,
          default: str, role: str, option: str) -> str:
    """The topic for `role`: the one named, else the only one of a wanted type (or the default
    name among several)."""
    kinds = " or ".join(wanted)
    if named is not None:
        if named not in topics:
            raise BagError(f"{path}: no topic {named} ({option}); topics: {_listing(topics)}")
        if topics[named] not in wanted:
            raise BagError(f"{path}: {named} is {topics[named]}, not {kinds}")
        return named
    found = sorted(t for t, kind in topics.items() if kind in wanted)
    if len(found) == 1:
        return found[0]
    if default in found:
        return default
    if found:
        raise BagError(f"{path}: several {role} topics ({', '.join(found)}): name one with {option}")
    if default in topics:
        raise BagError(f"{path}: {default} is {topics[default]}, not {kinds}")
    raise BagError(f"{path}: no {role} topic ({kinds}); topics: {_listing(topics)}")


def _listing(topics: dict[str, str]) -> str:
    return ", ".join(f"{t} ({kind})" for t, kind in sorted(topics.items())) or "none"


def _raw_messages(path: Path, notes: list[str]):
    """(topic, type, receipt ns, CDR) of every message in the bag, as far as it reads."""
    try:
        if path.is_dir() and not (path / "metadata.yaml").is_file():
            raise BagError("no metadata.yaml: its recorder did not finish")
        reader = Reader(path)
        reader.open()
    except Exception as exc:   # rosbags raises ReaderError and others (yaml, sqlite) for bad input
        files = _storage_files(path) if path.is_dir() else []
        if files:
            notes.append(f"{path}: cannot be read whole ({_why(exc)}); read its storage "
                         f"{', '.join(p.name for p in files)} one by one")
            for f in files:
                yield from _raw_messages(f, notes)
            return
        if path.is_file() and path.suffix == ".mcap" and _mcap_profile(path) == "ros2":
            yield from _torn_mcap(path, notes)
            return
        raise BagError(f"{path}: not a readable bag ({_why(exc)})") from None
    count = 0
    try:
        for connection, t, data in reader.messages():
            count += 1
            yield connection.topic, connection.msgtype, t, data
    except Exception as exc:
        notes.append(f"{path}: storage fails after {count} messages ({_why(exc)}); "
                     f"the {count} read before are used")
    finally:
        reader.close()


def _torn_mcap(path: Path, notes: list[str]):
    """An MCAP whose recorder was killed (no footer, which rosbags needs): its complete chunks."""
    count = 0
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TruncatedRecordingWarning)
            for rec in read_messages(path):
                count += 1
                yield rec.key, rec.schema, rec.log_time, rec.data
    except RecordingError as exc:
        raise BagError(str(exc)) from None
    notes.append(f"{path}: truncated (its recorder did not finish the file); read the "
                 f"{count} messages before the cut")


def _why(exc: Exception) -> str:
    text = str(exc).strip()
    return text.splitlines()[0] if isinstance(exc, BagError) and text else \
        f"{type(exc).__name__}: {text.splitlines()[0] if text else '-'}"


def _topics(path: Path) -> dict[str, str]:
    """topic -> type, from the bag's index; empty when it cannot be read whole."""
    try:
        with Reader(path) as reader:
            return {c.topic: c.msgtype for c in reader.connections}
    except Exception:
        return {}


def read_robot_log(path: str | os.PathLike, scan_topic: str | None = None,
                   cmd_topic: str | None = None) -> RobotLog:
    """The bag's scans and commands; BagError when it has none to learn from."""
    path = Path(path)
    if not path.exists():
        raise BagError(f"{path}: no such bag")
    if path.is_file() and path.stat().st_size == 0:
        raise BagError(f"{path}: empty file")
    notes: list[str] = []
    messages = list(_raw_messages(path, notes))
    topics = _topics(path) or {topic: kind for topic, kind, _, _ in messages}
    if not messages:
        raise BagError(f"{path}: no messages" + (f" ({'; '.join(notes)})" if notes else ""))
    scan = _pick(path, topics, (LASER_SCAN,), scan_topic, DEFAULT_SCAN_TOPIC, "scan", "--scan-topic")
    cmd = _pick(path, topics, COMMAND_TYPES, cmd_topic, DEFAULT_CMD_TOPIC, "command", "--cmd-topic")
    messages.sort(key=lambda m: m[2])
    scans, commands, odometry, invalid_scans, invalid_commands = [], [], [], 0, 0
    for topic, kind, t, data in messages:
        if topic == scan:
            try:
                msg = TYPESTORE.deserialize_cdr(data, LASER_SCAN)
                usable = len(msg.ranges) > 0 and msg.angle_increment != 0 and \
                    np.isfinite([msg.angle_min, msg.angle_increment, msg.range_min, msg.range_max]).all()
            except Exception:   # a short or corrupt buffer: rosbags raises several types
                usable = False
            if not usable:
                invalid_scans += 1
                continue
            scans.append((t * 1e-9, msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9,
                          resample(msg.ranges, msg.angle_min, msg.angle_increment, msg.range_min,
                                   msg.range_max), msg.range_min, msg.range_max))
        elif topic == cmd:
            try:
                msg = TYPESTORE.deserialize_cdr(data, kind)
                twist = msg.twist if kind == TWIST_STAMPED else msg
                v, w = float(twist.linear.x), float(twist.angular.z)
            except Exception:
                v = w = float("nan")
            if not (np.isfinite(v) and np.isfinite(w)):
                invalid_commands += 1
                continue
            commands.append((t * 1e-9, v, w))
        elif kind == ODOMETRY:
            try:
                msg = TYPESTORE.deserialize_cdr(data, ODOMETRY)
            except Exception:
                continue
            p, twist = msg.pose.pose.position, msg.twist.twist
            odometry.append((t * 1e-9, p.x, p.y, yaw(msg.pose.pose.orientation), twist.linear.x, twist.angular.z))
    if not scans:
        raise BagError(f"{path}: no usable scan on {scan}" +
                       (f" ({invalid_scans} could not be read)" if invalid_scans else ""))
    if not commands:
        raise BagError(f"{path}: no usable command on {cmd}" +
                       (f" ({invalid_commands} could not be read)" if invalid_commands else ""))
    scan_t, scan_stamp, ranges, range_min, range_max = zip(*scans)
    cmd_t, cmd_v, cmd_w = (np.array(c, np.float64) for c in zip(*commands))
    return RobotLog(scan, cmd, np.array(scan_t), np.array(scan_stamp), np.stack(ranges),
                    np.array(range_min, np.float32), np.array(range_max, np.float32), cmd_t, cmd_v, cmd_w,
                    np.array(odometry, np.float64).reshape(-1, 6), invalid_scans, invalid_commands, notes)


def yaw(q) -> float:
    """The rotation about z of a quaternion (a planar robot's heading)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def read_contract(path: str | os.PathLike, robot: str = DEFAULT_ROBOT, scan_topic: str | None = None,
                  cmd_topic: str | None = None) -> list[Record]:
    """A bag as the contract's messages, in receipt order, for what shows or replays a run:
    `nav/<robot>/scan` per LaserScan (seq from 0, the contract's 360 beams), `odom` per
    Odometry and `expert` per command (the operator is the demonstrator), each with the seq
    of the newest scan before it. A real robot knows no clearance: CLEARANCE_CAP with
    `clearance_known` False, as the bridge sends it. `stamp` is seconds on the bag's clock
    since its first of these (the robot's clock may be anything), `log_time` the receipt."""
    log = read_robot_log(path, scan_topic, cmd_topic)
    start = min(log.scan_t[0], log.cmd_t[0], *log.odom[:1, 0])
    newest_scan = lambda t: max(0, int(np.searchsorted(log.scan_t, t, side="right")) - 1)  # noqa: E731
    out = []

    def add(topic: str, t: float, msg: dict) -> None:
        stamp = float(t - start)
        data = BY_TOPIC[topic].encode({**msg, "stamp": stamp})
        out.append(Record(f"nav/{robot}/{topic}", int(round(t * 1e9)), int(round(stamp * 1e9)), data, len(out) + 1))

    for seq, t in enumerate(log.scan_t):
        add("scan", t, {"seq": seq, "angle_min": 0.0, "angle_increment": ANGLE_INCREMENT,
                        "range_min": float(log.range_min[seq]), "range_max": float(log.range_max[seq]),
                        "ranges": log.ranges[seq].astype("<f4").tobytes()})
    for t, x, y, heading, v, w in log.odom:
        add("odom", t, {"seq": newest_scan(t), "x": x, "y": y, "yaw": heading, "v": v, "w": w,
                        "clearance": CLEARANCE_CAP, "clearance_known": False})
    for t, v, w in zip(log.cmd_t, log.cmd_v, log.cmd_w):
        add("expert", t, {"seq": newest_scan(t), "v": float(v), "w": float(w)})
    out.sort(key=lambda r: r.log_time)
    return out


def read_run(path: str | os.PathLike, keys=None, start: float | None = None,
             end: float | None = None) -> Iterator[Record]:
    """The messages of a recording (common.recording.read_messages, same arguments) or of a
    bag (read_contract, the stamps its seconds since its start): what wary replay and wary
    export read, so that each takes either by the same path."""
    if not is_bag(path):
        yield from read_messages(path, keys, start, end)
        return
    wanted = key_matcher(keys)
    for rec in read_contract(path):
        if wanted(rec.key) and (start is None or rec.stamp >= start) and (end is None or rec.stamp < end):
            yield rec


class ContractMessages:
    """A run's records (read_run) in the order recorded, for an export: iterating gives
    (record, msg), msg the decoded message for a key of the contract (nav/<robot>/<topic>)
    and None for any other key. A message that breaks the contract is left out and counted
    in `broken`: what broke it on the bus is in the file, not in the export. Each record
    read is one step of `progress` (a common.progress.Progress)."""

    def __init__(self, recording: str | os.PathLike, progress):
        self.recording, self.progress = recording, progress
        self.broken = 0

    def __iter__(self) -> Iterator[tuple[Record, dict | None]]:
        for rec in read_run(self.recording):
            self.progress.step()
            parts = rec.key.split("/")
            if len(parts) != 3 or parts[0] != "nav":
                yield rec, None
                continue
            try:
                msg = decode_contract(rec.key, rec.data)
            except MessageError:
                self.broken += 1
                continue
            if msg is not None:
                yield rec, msg
