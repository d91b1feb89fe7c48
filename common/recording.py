"""The one reader of recorder files (MCAP, see CONTRACT.md "Recorder files").

Every tool of the project that reads a recording goes through here:

    from common.recording import read_messages, read_metadata

    for rec in read_messages("run.mcap", keys="nav/*/scan", start=10.0, end=20.0):
        scan = rec.decode()            # validated against common.messages
        rec.key, rec.stamp, rec.log_time, rec.data

Files are read front to back with the mcap package's stream reader rather than through the
summary at the end, so that a file whose recorder was killed (no summary, no footer) reads
up to its last complete chunk with a `TruncatedRecordingWarning` instead of failing. A file
that is damaged anywhere else raises `RecordingError`, which names the file; reading never
waits for data that is not there.
"""
from __future__ import annotations

import json
import os
import re
import warnings
from dataclasses import dataclass
from typing import Iterable, Iterator

from mcap.exceptions import RecordLengthLimitExceeded
from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from common import messages as m

MAGIC = b"\x89MCAP0\r\n"

# Names of the metadata records the recorder writes (see services/recorder).
META_RECORDING = "wary.recording"
META_EPISODE = "wary.episode"


class RecordingError(Exception):
    """A recording that cannot be read: the message names the file and what was wrong."""


class TruncatedRecordingWarning(UserWarning):
    """The file ends inside a record (its recorder was killed): read up to the last complete chunk."""


def decode(key: str, data: bytes) -> dict:
    """A payload decoded and validated as the message of its key (a plain map for other keys).

    Raises common.messages.MessageError when the payload breaks the contract.
    """
    message = m.message_for_key(key)
    return message.decode(data, key) if message is not None else m.unpack_map(data, key)


@dataclass(frozen=True)
class Record:
    key: str
    log_time: int        # ns since the Unix epoch, when the recorder received it
    publish_time: int    # ns: the message's stamp (sim time) where it has one, else log_time
    data: bytes          # the payload exactly as it was on the bus
    sequence: int        # per-key count of the recorder, from 1: a gap means loss
    schema: str = ""     # the channel's schema name (a ROS 2 type in a ROS 2 MCAP; none in the recorder's)

    @property
    def stamp(self) -> float:
        """publish_time in seconds: the sim time for messages that carry a stamp."""
        return self.publish_time / 1e9

    def decode(self) -> dict:
        return decode(self.key, self.data)


def key_matcher(keys: str | Iterable[str] | None):
    """A predicate on keys for Zenoh-style expressions (`*` one segment, `**` any number)."""
    if keys is None:
        return lambda key: True
    exprs = [keys] if isinstance(keys, str) else list(keys)
    pattern = re.compile("|".join(f"(?:{_key_regex(e)})" for e in exprs) or "(?!)")
    # Each segment of the regex carries its leading slash, so `**` can match zero segments.
    return lambda key: pattern.fullmatch("/" + key) is not None


def _key_regex(expr: str) -> str:
    out = []
    for seg in expr.split("/"):
        if seg == "**":
            out.append("(?:/[^/]+)*")
        elif seg == "*":
            out.append("/[^/]+")
        else:
            out.append("/" + "[^/]*".join(re.escape(part) for part in seg.split("*")))
    return "".join(out)


def _records(path: str | os.PathLike) -> Iterator:
    """The file's records in order; a torn end warns, any other damage raises RecordingError."""
    path = os.fspath(path)
    try:
        f = open(path, "rb")
    except OSError as exc:
        raise RecordingError(f"{path}: cannot open: {exc.strerror}") from None
    with f:
        size = os.fstat(f.fileno()).st_size
        if size < len(MAGIC) or f.read(len(MAGIC)) != MAGIC:
            raise RecordingError(f"{path}: not an MCAP file (bad magic)")
        f.seek(size - len(MAGIC))
        complete = size >= 2 * len(MAGIC) and f.read(len(MAGIC)) == MAGIC
        f.seek(0)
        # The size limit turns a damaged length field into an error, not a huge allocation.
        reader = StreamReader(f, validate_crcs=True, record_size_limit=size)
        count = 0
        try:
            for record in reader.records:
                count += 1
                yield record
        except Exception as exc:  # the mcap package raises many unrelated types on bad data
            # A torn end: reading ran into the end of the file, or a record's length says it
            # goes on past it. Either way, in a file without the closing magic.
            torn = f.tell() >= size or isinstance(exc, RecordLengthLimitExceeded)
            if torn and not complete:
                warnings.warn(f"{path}: truncated after {count} records (its recorder did not "
                              f"finish the file); read up to the last complete chunk",
                              TruncatedRecordingWarning, stacklevel=3)
                return
            raise RecordingError(f"{path}: corrupted near byte {f.tell()} of {size} "
                                 f"({type(exc).__name__}: {exc})") from None
        if not complete:
            warnings.warn(f"{path}: no footer (its recorder did not finish the file)",
                          TruncatedRecordingWarning, stacklevel=3)


def _seconds_to_ns(t: float | None) -> int | None:
    return None if t is None else int(round(t * 1e9))


def read_messages(path: str | os.PathLike, keys: str | Iterable[str] | None = None,
                  start: float | None = None, end: float | None = None,
                  clock: str = "stamp") -> Iterator[Record]:
    """The file's messages in the order they were written (receipt order).

    keys: a key, a Zenoh-style expression (`nav/*/scan`, `nav/**`) or several; None for all.
    start, end: seconds, a half-open range [start, end) on `clock`: `stamp` (sim time, the
    publish_time) or `log` (wall-clock receipt time, seconds since the Unix epoch).
    """
    if clock not in ("stamp", "log"):
        raise ValueError(f"clock must be 'stamp' or 'log', not {clock!r}")
    wanted = key_matcher(keys)
    lo, hi = _seconds_to_ns(start), _seconds_to_ns(end)
    channels: dict[int, Channel] = {}
    schemas: dict[int, str] = {}
    for record in _records(path):
        if isinstance(record, Schema):
            schemas[record.id] = record.name
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, Message):
            channel = channels.get(record.channel_id)
            if channel is None:
                raise RecordingError(f"{os.fspath(path)}: message on channel {record.channel_id} "
                                     f"that was never declared")
            if not wanted(channel.topic):
                continue
            t = record.publish_time if clock == "stamp" else record.log_time
            if (lo is not None and t < lo) or (hi is not None and t >= hi):
                continue
            yield Record(channel.topic, record.log_time, record.publish_time, record.data,
                         record.sequence, schemas.get(channel.schema_id, ""))


def read_metadata(path: str | os.PathLike) -> list[tuple[str, dict]]:
    """The file's metadata records in order, as (name, map); JSON-valued fields are parsed.

    The recorder writes one `wary.recording` record when the file starts and one
    `wary.episode` record per episode start (world, seed, services).
    """
    out = []
    for record in _records(path):
        if isinstance(record, Metadata):
            out.append((record.name, {k: _maybe_json(v) for k, v in record.metadata.items()}))
    return out


def episodes(path: str | os.PathLike) -> list[dict]:
    """The `wary.episode` metadata of a file: world, seed, stamp and services per episode."""
    return [meta for name, meta in read_metadata(path) if name == META_EPISODE]


def _maybe_json(value: str):
    try:
        return json.loads(value)
    except ValueError:
        return value


# The summary the stack launcher writes beside a run's recording (wary/stack/launch.py).
RUN_SUMMARY = "summary.json"


def cut_short(path: str | os.PathLike) -> str | None:
    """What cut short the run that recorded `path`, as the summary.json beside it says
    (`"interrupted": true`, written when SIGINT or SIGTERM stopped the run): "SIGINT",
    "SIGTERM"; None for a whole run, or a file with no run summary beside it."""
    try:
        with open(os.path.join(os.path.dirname(os.fspath(path)), RUN_SUMMARY)) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(summary, dict) or summary.get("interrupted") is not True:
        return None
    return str(summary.get("signal") or "a signal")


def partial_note(path: str | os.PathLike) -> str | None:
    """One line for a tool that reads `path` and should say that it is partial, or None."""
    signal_name = cut_short(path)
    if signal_name is None:
        return None
    return (f"{path} is partial: its run was cut short by {signal_name} "
            f"({os.path.join(os.path.dirname(os.fspath(path)), RUN_SUMMARY)} says \"interrupted\": true)")
