"""A recording in the form Foxglove's panels read: `wary export RUN.mcap --foxglove OUT.mcap`,
or as a ROS 2 bag: `wary export RUN.mcap --rosbag2 DIR` (wary/export_rosbag2.py has the mapping).

The recorder's files are msgpack without schemas (the contract's format), which Foxglove
cannot decode. The export writes, with the foxglove-sdk, per robot r:

  /<r>/scan          foxglove.LaserScan in frame <r>/base_scan (the 3D panel)
  /tf                foxglove.FrameTransforms: world -> <r>/base_link (the odometry),
                     <r>/base_link -> <r>/base_scan (the LiDAR behind the axle)
  /<r>/robot         foxglove.SceneUpdate: the hull, frame-locked to <r>/base_scan
  /<r>/trajectory    foxglove.SceneUpdate: the path so far, one strip per second added
  /<r>/series        JSON, one per command: v, w, alpha (cmd_vel), u (policy), R (risk),
                     for the Plot panel (/<r>/series.u ...); u and R are the policy's and
                     the risk of the command's seq, whatever order the three arrived in
                     (SeriesJoin)
  /world/obstacles   foxglove.SceneUpdate: the outline of each obstacle of the run's world

and the ROS 2 topics of a `wary up --ros2` run as they were (CDR with their ros2msg
schemas), under their ROS names (/scan, /odom, /cmd_vel). Times are each message's stamp.
Open OUT.mcap in Foxglove (File > Open local file, or drag it in) and add a 3D panel
(frame `world`) and a Plot panel.

examples:
  wary export runs/2026-12-14T10-00-00/run.mcap --foxglove run.foxglove.mcap
  wary export runs/2026-12-14T10-00-00/run.mcap --rosbag2 run_bag      then: ros2 bag info run_bag
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from wary.errors import warnings_as_lines
from wary.places import add_overwrite_arg

WORLD_FRAME = "world"
TRAJECTORY_EVERY_S = 1.0     # a new trajectory strip at most this often (sim seconds)
SERIES_SCHEMA_NAME = "wary.Series"
SERIES_SCHEMA = {"type": "object", "properties": {
    "seq": {"type": "integer"}, "stamp": {"type": "number", "description": "s"},
    "v": {"type": "number", "description": "commanded forward speed, m/s"},
    "w": {"type": "number", "description": "commanded turn rate, rad/s"},
    "alpha": {"type": "number", "description": "the arbiter's speed factor"},
    "u": {"type": ["number", "null"], "description": "the policy's uncertainty"},
    "R": {"type": ["number", "null"], "description": "the LiDAR collision risk"}}}


# `wary up --foxglove`: how many ticks past its seq a row waits for a late u or R before it
# goes out without it (a live view cannot wait for the end); a file waits for its episode's end.
LIVE_SERIES_WAIT_TICKS = 5


class ExportError(Exception):
    """What stops an export; one line naming the file and what was wrong."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("recording", metavar="RUN.mcap",
                   help="a recording of the recorder (runs/<time>/run.mcap), or a robot's ROS 2 bag "
                        "(its scans, odometry and commands, as wary replay reads it)")
    into = p.add_mutually_exclusive_group(required=True)
    into.add_argument("--foxglove", metavar="OUT.mcap", help="the MCAP file to write for Foxglove")
    into.add_argument("--rosbag2", metavar="DIR", help="the ROS 2 bag (a folder, MCAP storage) to write")
    add_overwrite_arg(p, "the output")


def _time(stamp: float):
    import foxglove.messages as fm

    sec = math.floor(stamp)
    return fm.Timestamp(sec, min(int(round((stamp - sec) * 1e9)), 999_999_999))


def _yaw_quaternion(yaw: float):
    import foxglove.messages as fm

    return fm.Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


class SeriesJoin:
    """One robot's /<r>/series rows: each command (cmd_vel) joined by seq with the policy's u
    and the safety's R of the same tick, in whatever order the three arrive.

    A row goes out as soon as its command, u and R are all in; one still missing a value goes
    out without it (null) once the robot's messages have come `wait_ticks` seqs past it, or
    at the end of its episode (`flush`); `wait_ticks` None waits for the episode's end. The
    sim counts seq from 0 in each episode, so an episode's start flushes the one before."""

    def __init__(self, wait_ticks: int | None):
        self.wait_ticks = wait_ticks
        self.commands: dict[int, dict] = {}           # seq -> the row, waiting for u or R
        self.values: dict[str, dict[int, float | None]] = {"u": {}, "R": {}}
        self.newest = -1

    def add(self, topic: str, msg: dict) -> list[dict]:
        """The rows that are complete (or done waiting) once `msg` (cmd_vel, policy or risk) is in."""
        seq = msg["seq"]
        if topic == "cmd_vel":
            self.commands[seq] = {"seq": seq, "stamp": float(msg["stamp"]), "v": msg["v"], "w": msg["w"],
                                  "alpha": msg["alpha"]}
        elif topic == "policy":
            self.values["u"][seq] = msg["u"]
        else:
            self.values["R"][seq] = msg["risk"]
        self.newest = max(self.newest, seq)
        # A row is complete only when one of its own three parts comes.
        done = [seq] if seq in self.commands and all(seq in v for v in self.values.values()) else []
        if self.wait_ticks is not None:
            oldest = self.newest - self.wait_ticks
            done += [s for s in self.commands if s < oldest and s != seq]
            for values in self.values.values():     # a value whose command did not come in time
                for s in [s for s in values if s < oldest and s not in self.commands]:
                    del values[s]
        return [self._row(s) for s in sorted(done)]

    def flush(self) -> list[dict]:
        """Every row still waiting, with what came; the join starts afresh (a new episode)."""
        rows = [self._row(s) for s in sorted(self.commands)]
        self.values = {"u": {}, "R": {}}
        self.newest = -1
        return rows

    def _row(self, seq: int) -> dict:
        return {**self.commands.pop(seq), **{name: values.pop(seq, None) for name, values in self.values.items()}}


class FoxgloveExport:
    """Contract messages in, Foxglove channels out; one instance per output file.

    series_wait_ticks: how long a series row waits for a late u or R (SeriesJoin)."""

    def __init__(self, ctx, series_wait_ticks: int | None = None):
        import foxglove
        from foxglove import channels as ch

        self._foxglove, self._ch, self.ctx = foxglove, ch, ctx
        self.tf = ch.FrameTransformsChannel("/tf", context=ctx)
        self.obstacles = ch.SceneUpdateChannel("/world/obstacles", context=ctx)
        self._series_schema = foxglove.Schema(name=SERIES_SCHEMA_NAME, encoding="jsonschema",
                                              data=json.dumps(SERIES_SCHEMA).encode())
        self._series_wait_ticks = series_wait_ticks
        self._robots: dict[str, dict] = {}
        self._worlds: set[str] = set()
        self._ros: dict[str, object] = {}
        self.counts: dict[str, int] = {}

    def _count(self, channel) -> None:
        # The SDK's typed channels have topic(), its generic Channel a topic attribute.
        topic = channel.topic() if callable(channel.topic) else channel.topic
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def _robot(self, r: str, stamp: float) -> dict:
        if r not in self._robots:
            ch = self._ch
            self._robots[r] = robot = {
                "scan": ch.LaserScanChannel(f"/{r}/scan", context=self.ctx),
                "robot": ch.SceneUpdateChannel(f"/{r}/robot", context=self.ctx),
                "trajectory": ch.SceneUpdateChannel(f"/{r}/trajectory", context=self.ctx),
                "series": self._foxglove.Channel(f"/{r}/series", schema=self._series_schema,
                                                 message_encoding="json", context=self.ctx),
                "join": SeriesJoin(self._series_wait_ticks), "path": [], "strips": 0, "strip_t": -math.inf}
            self._log_robot(r, robot["robot"], stamp)
        return self._robots[r]

    def _log(self, channel, msg, stamp: float) -> None:
        channel.log(msg, log_time=max(0, int(round(stamp * 1e9))))
        self._count(channel)

    def _log_robot(self, r: str, channel, stamp: float) -> None:
        import foxglove.messages as fm

        from common.robot import HULL_HALF

        side = 2 * HULL_HALF
        hull = fm.SceneEntity(
            timestamp=_time(stamp), frame_id=f"{r}/base_scan", id=f"{r}/hull", frame_locked=True,
            cubes=[fm.CubePrimitive(pose=fm.Pose(position=fm.Vector3(x=0.0, y=0.0, z=0.05),
                                                 orientation=_yaw_quaternion(0.0)),
                                    size=fm.Vector3(x=side, y=side, z=0.1),
                                    color=fm.Color(r=0.16, g=0.47, b=0.9, a=0.8))],
            arrows=[fm.ArrowPrimitive(pose=fm.Pose(position=fm.Vector3(x=0.0, y=0.0, z=0.1),
                                                   orientation=_yaw_quaternion(0.0)),
                                      shaft_length=0.1, shaft_diameter=0.01, head_length=0.04,
                                      head_diameter=0.03, color=fm.Color(r=1.0, g=1.0, b=1.0, a=1.0))])
        self._log(channel, fm.SceneUpdate(entities=[hull]), stamp)

    def world(self, name: str, stamp: float) -> None:
        """The outline of each obstacle of `name`, from the sim's own world files (once)."""
        import foxglove.messages as fm

        from navsim.world import obstacle_outlines

        if name in self._worlds:
            return
        self._worlds.add(name)
        try:
            outlines = obstacle_outlines(name)
        except Exception as exc:   # an unknown world, a file that moved: the export goes on
            print(f"export: no obstacles for world {name!r}: {exc}", file=sys.stderr)
            return
        entities = []
        for label, outline in outlines:
            points = [fm.Point3(x=float(x), y=float(y), z=0.0) for x, y in outline]
            entities.append(fm.SceneEntity(
                timestamp=_time(stamp), frame_id=WORLD_FRAME, id=f"obstacle/{label}",
                lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineLoop, thickness=0.02,
                                        points=points, color=fm.Color(r=0.55, g=0.55, b=0.65, a=1.0))]))
        self._log(self.obstacles, fm.SceneUpdate(entities=entities), stamp)

    def contract(self, topic: str, r: str, msg: dict) -> None:
        import foxglove.messages as fm
        import numpy as np

        from common.robot import LIDAR_OFFSET_X

        stamp = float(msg.get("stamp", 0.0))
        robot = self._robot(r, stamp)
        if topic == "episode":
            if msg["event"] == "start":
                self._series(robot, robot["join"].flush())
                self.world(msg["world"], stamp)
            return
        if topic == "scan":
            ranges = np.frombuffer(msg["ranges"], "<f4").astype(float)
            end = msg["angle_min"] + msg["angle_increment"] * (ranges.size - 1)
            self._log(robot["scan"], fm.LaserScan(
                timestamp=_time(stamp), frame_id=f"{r}/base_scan", start_angle=msg["angle_min"],
                end_angle=end, ranges=ranges.tolist()), stamp)
        elif topic == "odom":
            self._log(self.tf, fm.FrameTransforms(transforms=[
                fm.FrameTransform(timestamp=_time(stamp), parent_frame_id=WORLD_FRAME,
                                  child_frame_id=f"{r}/base_link",
                                  translation=fm.Vector3(x=msg["x"], y=msg["y"], z=0.0),
                                  rotation=_yaw_quaternion(msg["yaw"])),
                fm.FrameTransform(timestamp=_time(stamp), parent_frame_id=f"{r}/base_link",
                                  child_frame_id=f"{r}/base_scan",
                                  translation=fm.Vector3(x=LIDAR_OFFSET_X, y=0.0, z=0.0),
                                  rotation=_yaw_quaternion(0.0))]), stamp)
            robot["path"].append((msg["x"], msg["y"]))
            if stamp - robot["strip_t"] >= TRAJECTORY_EVERY_S and len(robot["path"]) >= 2:
                self._trajectory(r, robot, stamp)
        elif topic in ("cmd_vel", "policy", "risk"):
            self._series(robot, robot["join"].add(topic, msg))

    def _series(self, robot: dict, rows: list[dict]) -> None:
        for row in rows:
            robot["series"].log(json.dumps(row).encode(), log_time=max(0, int(round(row["stamp"] * 1e9))))
            self._count(robot["series"])

    def _trajectory(self, r: str, robot: dict, stamp: float) -> None:
        import foxglove.messages as fm

        # A strip from the last one's end: Foxglove keeps each entity (lifetime 0), so the
        # file grows with the path, not with its square.
        points = [fm.Point3(x=float(x), y=float(y), z=0.01) for x, y in robot["path"]]
        robot["path"] = robot["path"][-1:]
        robot["strips"] += 1
        robot["strip_t"] = stamp
        self._log(robot["trajectory"], fm.SceneUpdate(entities=[fm.SceneEntity(
            timestamp=_time(stamp), frame_id=WORLD_FRAME, id=f"{r}/trajectory/{robot['strips']}",
            lines=[fm.LinePrimitive(type=fm.LinePrimitiveLineType.LineStrip, thickness=0.02, points=points,
                                    color=fm.Color(r=0.95, g=0.6, b=0.1, a=1.0))])]), stamp)

    def ros2(self, key: str, data: bytes, log_time: int) -> None:
        """A ROS 2 sample as it was recorded, under its ROS topic name."""
        from common.rmw_zenoh import message_definition, ros_type_of

        channel = self._ros.get(key)
        if channel is None:
            ros_type = ros_type_of(key)
            topic = "/" + "/".join(key.split("/")[1:-2])
            definition = message_definition(ros_type)
            schema = None if definition is None else self._foxglove.Schema(
                name=ros_type, encoding="ros2msg", data=definition.encode())
            channel = self._ros[key] = self._foxglove.Channel(topic, schema=schema, message_encoding="cdr",
                                                              context=self.ctx)
        channel.log(data, log_time=log_time)
        self._count(channel)

    def finish(self, stamp: float) -> None:
        for r, robot in self._robots.items():
            self._series(robot, robot["join"].flush())
            if len(robot["path"]) >= 2:
                self._trajectory(r, robot, stamp)


def export(recording: Path, out: Path, overwrite: bool = False) -> dict[str, int]:
    """Write `out` from `recording`; the messages written per topic. ExportError for a file
    that cannot be read or written. `out` was checked by wary.places (none of the inputs,
    replaced only with `overwrite`)."""
    import foxglove

    from common.progress import Progress
    from common.recording import RecordingError, episodes
    from common.rmw_zenoh import ros_type_of
    from common.rosbag import BagError, ContractMessages, is_bag, read_run

    if not recording.exists():
        raise ExportError(f"{recording}: no such recording")
    try:
        first = [] if is_bag(recording) else episodes(recording)
        total = sum(1 for _ in read_run(recording))
    except (RecordingError, BagError) as exc:
        raise ExportError(str(exc)) from None
    ctx = foxglove.Context()
    try:
        writer = foxglove.open_mcap(str(out), allow_overwrite=overwrite, context=ctx)
    except Exception as exc:
        raise ExportError(f"cannot write {out}: {exc}") from None
    fox = FoxgloveExport(ctx)
    messages, last = ContractMessages(recording, Progress("export", total)), 0.0
    try:
        # The world is known from the metadata even when the file starts after the episode event.
        for meta in first:
            if meta.get("world"):
                fox.world(str(meta["world"]), float(meta.get("stamp") or 0.0))
        for rec, msg in messages:
            if msg is None:
                if ros_type_of(rec.key) is not None:
                    fox.ros2(rec.key, rec.data, rec.publish_time)
                continue
            _, robot, topic = rec.key.split("/")
            fox.contract(topic, robot, msg)
            last = max(last, float(msg.get("stamp", 0.0)))
        fox.finish(last)
    finally:
        writer.close()
    bad = messages.broken
    if bad:
        print(f"export: {bad} message{'' if bad == 1 else 's'} broke the contract and {'was' if bad == 1 else 'were'} left out",
              file=sys.stderr)
    return fox.counts


DEFAULT_LISTEN = "127.0.0.1:8765"   # Foxglove's own default port, on loopback only


class FoxgloveLive:
    """`wary up --foxglove`: the running stack served on Foxglove's WebSocket protocol, the
    same channels as an export. A server that cannot start costs the view, never the run."""

    def __init__(self, listen: str, say):
        import foxglove

        self.say, self.server, self.fox = say, None, None
        host, _, port = listen.rpartition(":")
        try:
            ctx = foxglove.Context()
            self.server = foxglove.start_server(name="wary", host=host or "127.0.0.1", port=int(port), context=ctx)
        except Exception as exc:
            say("wary", f"foxglove: cannot serve on {listen}: {exc}; the run goes on without it")
            return
        self.fox = FoxgloveExport(ctx, series_wait_ticks=LIVE_SERIES_WAIT_TICKS)
        say("wary", f"foxglove: ws://{host or '127.0.0.1'}:{self.server.port} (in Foxglove: Open "
                    f"connection > Foxglove WebSocket)")

    def log(self, key: str, msg: dict) -> None:
        parts = key.split("/")
        if self.fox is None or len(parts) != 3:
            return
        try:
            self.fox.contract(parts[2], parts[1], msg)
        except Exception as exc:   # a view's failure is not the run's
            self.say("wary", f"foxglove: the live view stopped: {exc}")
            self.fox = None

    def close(self) -> None:
        if self.server is not None:
            self.server.stop()


@warnings_as_lines("wary export")
def run(args: argparse.Namespace) -> int:
    from common.recording import partial_note
    from wary import export_rosbag2
    from wary.places import check_output_place, make_output_place, refuse_writing_over_inputs

    option = "--foxglove" if args.foxglove else "--rosbag2"
    refuse_writing_over_inputs([args.recording], [args.foxglove or args.rosbag2], option)
    out = check_output_place(args.foxglove or args.rosbag2, option, folder=not args.foxglove,
                             overwrite=args.overwrite)
    # The bag folder itself is written beside its place and renamed: only its parents are made.
    make_output_place(out, folder=False)
    note = partial_note(args.recording)
    if note:
        print(f"wary export: note: {note}", file=sys.stderr)
    try:
        if args.rosbag2:
            counts, bad = export_rosbag2.export(Path(args.recording), out, args.overwrite)
            if bad:
                print(f"export: {bad} message(s) broke the contract and were left out", file=sys.stderr)
        else:
            counts = export(Path(args.recording), out, args.overwrite)
    except (ExportError, ValueError) as exc:
        print(f"wary export: error: {exc}", file=sys.stderr)
        return 2
    width = max((len(t) for t in counts), default=5)
    print(f"wary export: {out}, {sum(counts.values())} messages")
    for topic, n in sorted(counts.items()):
        print(f"  {topic:<{width}}  {n}")
    return 0
