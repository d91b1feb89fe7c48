"""A run as a ROS 2 bag: `wary export RUN.mcap --rosbag2 DIR`, for `ros2 bag play`, rviz and
PlotJuggler, written with rosbags (rosbag2 version 8, MCAP storage, Humble's types).

The mapping, per robot (topics as below with one robot; under /<robot>/ with several):

  nav/r/scan     /scan             sensor_msgs/msg/LaserScan, frame base_scan: angle_min,
                                   angle_increment, range_min, range_max and the ranges as
                                   recorded (float32), angle_max the last beam's angle
  nav/r/odom     /odom             nav_msgs/msg/Odometry, frame odom, child base_footprint:
                                   x, y, the yaw as a quaternion about z; twist linear.x = v,
                                   angular.z = w
                 /tf               tf2_msgs/msg/TFMessage: odom -> base_footprint, per odom
                 /tf_static        base_footprint -> base_scan (the LiDAR behind the axle), once
  nav/r/cmd_vel  /cmd_vel          geometry_msgs/msg/Twist: linear.x = v, angular.z = w (what
                                   drove the robot in a stack run)
  nav/r/expert   /expert/cmd_vel   geometry_msgs/msg/Twist: the expert's command (what drove
                                   it in a `wary collect` run; the labels)
  nav/r/policy   /wary/u           std_msgs/msg/Float64: u (left out where u is nil)
  nav/r/risk     /wary/risk        std_msgs/msg/Float64: R, the LiDAR collision risk
  nav/r/cmd_vel  /wary/decision    diagnostic_msgs/msg/DiagnosticArray, one status `arbiter`
                                   (hardware_id the robot; level OK when reason is ok, WARN
                                   otherwise; message the reason) whose values are alpha,
                                   unc_level, risk_level, reason, v_policy, w_policy and, in
                                   version 2, shield and ttc, and the arbiter's recovery and
                                   recovery_event where present, as text (floats as repr, exact)

Every message's header stamp and its bag time are the contract stamp (sim time; play it
with `ros2 bag play --clock` and use_sim_time). Messages that break the contract are left
out and counted, as in the Foxglove export.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from common.robot import LIDAR_OFFSET_X
from common.rosbag import LASER_SCAN, ODOMETRY, TWIST, TYPESTORE

TF = "tf2_msgs/msg/TFMessage"
FLOAT64 = "std_msgs/msg/Float64"
DIAGNOSTICS = "diagnostic_msgs/msg/DiagnosticArray"
ODOM_FRAME, BASE_FRAME, SCAN_FRAME = "odom", "base_footprint", "base_scan"
DECISION_VALUES = ("alpha", "unc_level", "risk_level", "reason", "v_policy", "w_policy", "shield", "ttc",
                   "recovery", "recovery_event")

_T = TYPESTORE.types


def ros_time(stamp: float):
    sec = math.floor(stamp)
    return _T["builtin_interfaces/msg/Time"](sec=sec, nanosec=min(int(round((stamp - sec) * 1e9)), 999_999_999))


def _header(stamp: float, frame: str):
    return _T["std_msgs/msg/Header"](stamp=ros_time(stamp), frame_id=frame)


def _yaw_quaternion(yaw: float):
    return _T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def _vector(x: float = 0.0, y: float = 0.0, z: float = 0.0):
    return _T["geometry_msgs/msg/Vector3"](x=float(x), y=float(y), z=float(z))


def laser_scan(scan: dict, ranges: np.ndarray, scan_time: float = 0.2):
    """A LaserScan of a contract scan (its beams given as float32)."""
    return _T[LASER_SCAN](
        header=_header(scan["stamp"], SCAN_FRAME), angle_min=scan["angle_min"],
        angle_max=scan["angle_min"] + scan["angle_increment"] * (ranges.size - 1),
        angle_increment=scan["angle_increment"], time_increment=0.0, scan_time=scan_time,
        range_min=scan["range_min"], range_max=scan["range_max"], ranges=np.asarray(ranges, np.float32),
        intensities=np.zeros(0, np.float32))


def odometry(odom: dict):
    point = _T["geometry_msgs/msg/Point"](x=float(odom["x"]), y=float(odom["y"]), z=0.0)
    pose = _T["geometry_msgs/msg/PoseWithCovariance"](
        pose=_T["geometry_msgs/msg/Pose"](position=point, orientation=_yaw_quaternion(odom["yaw"])),
        covariance=np.zeros(36))
    twist = _T["geometry_msgs/msg/TwistWithCovariance"](twist=twist_of(odom["v"], odom["w"]),
                                                         covariance=np.zeros(36))
    return _T[ODOMETRY](header=_header(odom["stamp"], ODOM_FRAME), child_frame_id=BASE_FRAME, pose=pose, twist=twist)


def twist_of(v: float, w: float):
    return _T[TWIST](linear=_vector(x=v), angular=_vector(z=w))


def _transform(stamp: float, parent: str, child: str, x: float, y: float, yaw: float):
    return _T["geometry_msgs/msg/TransformStamped"](
        header=_header(stamp, parent), child_frame_id=child,
        transform=_T["geometry_msgs/msg/Transform"](translation=_vector(x, y), rotation=_yaw_quaternion(yaw)))


def _decision(robot: str, cmd: dict):
    key_value = _T["diagnostic_msgs/msg/KeyValue"]
    status = _T["diagnostic_msgs/msg/DiagnosticStatus"]
    values = [key_value(key=k, value=repr(cmd[k]) if isinstance(cmd[k], float) else str(cmd[k]))
              for k in DECISION_VALUES if k in cmd]
    level = status.OK if cmd["reason"] == "ok" else status.WARN
    return _T[DIAGNOSTICS](header=_header(cmd["stamp"], ""), status=[status(
        level=level, name="arbiter",
        message=cmd["reason"], hardware_id=robot, values=values)])


class BagExport:
    """Contract messages in, a rosbag2 bag out (the mapping in the module docstring)."""

    def __init__(self, out: Path, robots: list[str]):
        from rosbags.rosbag2 import StoragePlugin, Writer

        self.writer = Writer(out, version=8, storage_plugin=StoragePlugin.MCAP)
        self.writer.open()
        self.prefix = {r: ("" if len(robots) == 1 else f"/{r}") for r in robots}
        self.connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self._static: set[str] = set()

    def _write(self, topic: str, ros_type: str, msg, stamp: float) -> None:
        connection = self.connections.get(topic)
        if connection is None:
            connection = self.connections[topic] = self.writer.add_connection(topic, ros_type, typestore=TYPESTORE)
        self.writer.write(connection, max(0, int(round(stamp * 1e9))), TYPESTORE.serialize_cdr(msg, ros_type))
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def contract(self, topic: str, robot: str, msg: dict) -> None:
        from common.messages import scan_ranges

        p, stamp = self.prefix.get(robot, f"/{robot}"), float(msg.get("stamp", 0.0))
        if topic == "scan":
            self._write(f"{p}/scan", LASER_SCAN, laser_scan(msg, scan_ranges(msg)), stamp)
        elif topic == "odom":
            self._write(f"{p}/odom", ODOMETRY, odometry(msg), stamp)
            frames = (f"{p[1:]}/" if p else "")
            self._write(f"{p}/tf", TF, _T[TF](transforms=[_transform(
                stamp, frames + ODOM_FRAME, frames + BASE_FRAME, msg["x"], msg["y"], msg["yaw"])]), stamp)
            if robot not in self._static:
                self._static.add(robot)
                self._write(f"{p}/tf_static", TF, _T[TF](transforms=[_transform(
                    stamp, frames + BASE_FRAME, frames + SCAN_FRAME, LIDAR_OFFSET_X, 0.0, 0.0)]), stamp)
        elif topic == "cmd_vel":
            self._write(f"{p}/cmd_vel", TWIST, twist_of(msg["v"], msg["w"]), stamp)
            self._write(f"{p}/wary/decision", DIAGNOSTICS, _decision(robot, msg), stamp)
        elif topic == "expert":
            self._write(f"{p}/expert/cmd_vel", TWIST, twist_of(msg["v"], msg["w"]), stamp)
        elif topic == "policy" and msg["u"] is not None:
            self._write(f"{p}/wary/u", FLOAT64, _T[FLOAT64](data=float(msg["u"])), stamp)
        elif topic == "risk":
            self._write(f"{p}/wary/risk", FLOAT64, _T[FLOAT64](data=float(msg["risk"])), stamp)

    def close(self) -> None:
        self.writer.close()


def storage_name(out: Path) -> str:
    """The bag's storage file, as rosbag2 names it: DIR_0.mcap in the bag folder DIR."""
    return f"{out.name}_0.mcap"


def _named_as_rosbag2(partial: Path, out: Path) -> None:
    """rosbags names its storage file after the folder it writes (.DIR.partial.mcap, here):
    renamed DIR_0.mcap, with metadata.yaml naming it, before the folder becomes DIR."""
    import yaml

    meta_file = partial / "metadata.yaml"
    meta = yaml.safe_load(meta_file.read_text())
    info = meta["rosbag2_bagfile_information"]
    (partial / info["relative_file_paths"][0]).rename(partial / storage_name(out))
    info["relative_file_paths"] = [storage_name(out)]
    for entry in info.get("files") or []:
        entry["path"] = storage_name(out)
    meta_file.write_text(yaml.safe_dump(meta, sort_keys=False))


def export(recording: Path, out: Path, overwrite: bool = False) -> tuple[dict[str, int], int]:
    """Write the bag `out` (a folder: metadata.yaml and OUT_0.mcap) from `recording`: the
    messages written per topic, and how many broke the contract. ValueError for a file that
    cannot be read or a bag that cannot be written, one line naming it. The bag is written
    beside `out` and renamed when whole, so a failed export leaves no half bag; `out` was
    checked by wary.places (it is replaced only with `overwrite`)."""
    import shutil

    from common.progress import Progress
    from common.recording import RecordingError
    from common.rosbag import BagError, ContractMessages, read_run

    if not recording.exists():
        raise ValueError(f"{recording}: no such recording")
    if out.is_dir() and any(out.iterdir()) and not (out / "metadata.yaml").is_file():
        raise ValueError(f"{out} exists and is no bag (no metadata.yaml): it is left alone")
    try:
        keys = [rec.key for rec in read_run(recording)]
    except (RecordingError, BagError) as exc:
        raise ValueError(str(exc)) from None
    contract = lambda key: len(key.split("/")) == 3 and key.startswith("nav/")  # noqa: E731
    robots = sorted({key.split("/")[1] for key in keys if contract(key)})
    partial = out.with_name(f".{out.name}.partial")
    shutil.rmtree(partial, ignore_errors=True)
    try:
        bag = BagExport(partial, robots)
    except Exception as exc:   # rosbags' WriterError, or the folder cannot be made
        raise ValueError(f"cannot write {out}: {exc}") from None
    messages = ContractMessages(recording, Progress("export", len(keys)))
    try:
        for rec, msg in messages:
            if msg is not None:
                _, robot, topic = rec.key.split("/")
                bag.contract(topic, robot, msg)
        bag.close()
        _named_as_rosbag2(partial, out)
    except BaseException:
        shutil.rmtree(partial, ignore_errors=True)
        raise
    if out.exists():
        shutil.rmtree(out)
    partial.rename(out)
    return bag.counts, messages.broken
