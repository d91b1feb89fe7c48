"""The recorder's files: one MCAP file per run (or per episode), written by one thread.

Layout (CONTRACT.md "Recorder files"): one channel per Zenoh key, message encoding msgpack,
schema id 0, the payload stored byte for byte (a ROS 2 key of rmw_zenoh's, recorded beside
the stack's under `wary up --ros2`, is a channel of encoding `cdr` with its type's ros2msg
schema, as rosbag2 writes them, so that ROS tools and Foxglove read it), log_time = receipt time (wall clock, ns),
publish_time = the message's `stamp` in ns where it has one, else log_time, and the
channel's message count from 1 as the message's sequence (a gap would mean loss).
Metadata records: `wary.recording` when a file starts, `wary.episode` for each episode start
event (world, seed), `wary.services` for each answer to a status query of the stack, and
`wary.config` (each top-level entry as JSON) when a run's configuration is given.
"""
from __future__ import annotations

import json
import math
import os
import time
from datetime import datetime, timezone

import msgpack
from mcap.well_known import MessageEncoding
from mcap.writer import CompressionType, Writer

from common.recording import META_EPISODE, META_RECORDING
from common.rmw_zenoh import message_definition, ros_type_of

META_SERVICES = "wary.services"
META_CONFIG = "wary.config"
LIBRARY = "wary-recorder"
# Status fields that are counters: they say nothing about which service ran, so they stay
# out of the file's metadata.
_COUNTERS = {"received", "published", "rejected", "last_seq", "dropped", "pending", "ready",
             "written", "bytes", "unparsed"}


def publish_time(payload, log_time: int) -> int:
    """The payload's stamp in ns where it is a map with a usable stamp (MCAP's times are
    unsigned 64-bit ns: 0 to ~584 years), else log_time."""
    stamp = payload.get("stamp") if isinstance(payload, dict) else None
    if isinstance(stamp, (int, float)) and not isinstance(stamp, bool) and math.isfinite(stamp) and stamp >= 0:
        ns = stamp * 1e9      # a float: a stamp near float's largest is inf here, not an error
        if ns < 2 ** 64:
            return int(round(ns))
    return log_time


class RunFile:
    """One open MCAP file."""

    def __init__(self, path: str, meta: dict[str, str]):
        self.path = path
        # Exclusive creation: a second recorder started in the same second never overwrites.
        self._stream = open(path, "xb")
        self._writer = Writer(self._stream, compression=CompressionType.ZSTD)
        self._writer.start(profile="", library=LIBRARY)
        self._channels: dict[str, int] = {}
        self._schemas: dict[str, int] = {}
        self._counts: dict[str, int] = {}
        self.messages = 0
        self.bytes = 0
        self._dirty = False
        self._writer.add_metadata(META_RECORDING, meta)
        self.flush()

    def write(self, key: str, log_time: int, publish_time: int, data: bytes) -> None:
        channel = self._channels.get(key)
        if channel is None:
            channel = self._channels[key] = self._register(key)
        self._counts[key] = self._counts.get(key, 0) + 1
        self._writer.add_message(channel, log_time=log_time, data=data, publish_time=publish_time,
                                 sequence=self._counts[key])
        self.messages += 1
        self._dirty = True

    def _register(self, key: str) -> int:
        ros_type = ros_type_of(key)
        if ros_type is None:
            return self._writer.register_channel(topic=key, message_encoding=MessageEncoding.MessagePack,
                                                 schema_id=0)
        if ros_type not in self._schemas:
            definition = message_definition(ros_type)
            self._schemas[ros_type] = 0 if definition is None else self._writer.register_schema(
                name=ros_type, encoding="ros2msg", data=definition.encode())
        return self._writer.register_channel(topic=key, message_encoding=MessageEncoding.CDR,
                                             schema_id=self._schemas[ros_type])

    def metadata(self, name: str, data: dict[str, str]) -> None:
        self._writer.add_metadata(name, data)
        self._dirty = True

    def flush(self) -> None:
        """Write the chunk in progress: what a SIGKILL can lose is what came since."""
        self._writer.flush()
        self.bytes = self._stream.tell()
        self._dirty = False

    @property
    def dirty(self) -> bool:
        return self._dirty

    def close(self) -> None:
        self._writer.finish()
        self._stream.flush()
        os.fsync(self._stream.fileno())
        self.bytes = self._stream.tell()
        self._stream.close()


class Recorder:
    """Writes samples into the current file, rotating per episode when asked."""

    def __init__(self, out_dir: str, keys: str, robot: str, rotate_per_episode: bool,
                 name: str | None = None, run_config: dict | None = None):
        self.out_dir, self.keys, self.robot = out_dir, keys, robot
        self.rotate_per_episode = rotate_per_episode
        self.name, self.run_config = name, run_config
        self.file: RunFile | None = None
        self.files: list[str] = []
        self.written = 0
        self.unparsed = 0
        self.last_seq: int | None = None
        # Receipt times come from time.monotonic() (see common.runtime.Sample); this offset,
        # taken once, turns them into wall-clock ns without a second clock read per message.
        self._wall_offset_ns = time.time_ns() - time.monotonic_ns()

    def open(self) -> None:
        """Start a new file, named by --name or else by the time it starts; raises OSError
        when --out is unusable."""
        os.makedirs(self.out_dir, exist_ok=True)
        now = datetime.now()
        stem = self.name or now.strftime("%Y-%m-%dT%H-%M-%S")
        meta = {"started": now.astimezone(timezone.utc).isoformat(), "keys": self.keys,
                "robot": self.robot, "library": LIBRARY, "pid": str(os.getpid())}
        # Files started in the same second get _002, _003...: names still sort in start order.
        for n in range(1, 1000):
            path = os.path.join(self.out_dir, stem + (f"_{n:03d}" if n > 1 else "") + ".mcap")
            try:
                self.file = RunFile(path, meta)
                break
            except FileExistsError:
                continue
        else:
            raise FileExistsError(f"no free file name for {stem} in {self.out_dir}")
        self.files.append(self.file.path)
        if self.run_config is not None:
            self.file.metadata(META_CONFIG, {k: json.dumps(v, default=str) for k, v in self.run_config.items()})

    def record(self, key: str, payload: bytes, t_recv: float) -> dict | None:
        """Store one sample; returns the episode start event it was, if it was one."""
        log_time = self._wall_offset_ns + int(t_recv * 1e9)
        if ros_type_of(key) is not None:   # CDR, not a map: stored as it came, at its receipt time
            self.file.write(key, log_time, log_time, payload)
            self.written += 1
            return None
        try:
            msg = msgpack.unpackb(payload, raw=False, strict_map_key=False)
        except Exception:  # msgpack raises several unrelated types on bad input
            msg = None
        if not isinstance(msg, dict):
            self.unparsed += 1
            msg = None
        elif isinstance(msg.get("seq"), int) and not isinstance(msg.get("seq"), bool):
            self.last_seq = msg["seq"]
        start = (msg if msg is not None and key.endswith("/episode") and msg.get("event") == "start"
                 else None)
        if start is not None and self.rotate_per_episode and self.file.messages:
            self.close()
            self.open()
        self.file.write(key, log_time, publish_time(msg, log_time), payload)
        self.written += 1
        if start is not None:
            self.file.metadata(META_EPISODE, {
                "key": key, "robot": key.split("/")[1] if key.count("/") >= 2 else "",
                "world": str(start.get("world", "")), "seed": json.dumps(start.get("seed")),
                "stamp": json.dumps(start.get("stamp")), "log_time": str(log_time)})
        return start

    def services(self, robot: str, reason: str, statuses: dict[str, dict]) -> None:
        """Record which services (and versions, models, options) answered a status query."""
        data = {"robot": robot, "reason": reason}
        for name, st in sorted(statuses.items()):
            data[name] = json.dumps({k: v for k, v in st.items() if k not in _COUNTERS},
                                    default=repr, sort_keys=True)
        self.file.metadata(META_SERVICES, data)

    def flush_if_dirty(self) -> None:
        if self.file.dirty:
            self.file.flush()

    def close(self) -> None:
        if self.file is not None:
            self.file.close()

    def status(self) -> dict:
        f = self.file
        return {"file": f.path if f else None, "files": len(self.files), "written": self.written,
                "file_messages": f.messages if f else 0, "bytes": f.bytes if f else 0,
                "unparsed": self.unparsed}
