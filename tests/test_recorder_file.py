"""The recorder's writer (services/recorder/recorder.py) without Zenoh, read back with the
mcap package's own readers. Expected layout: services/recorder/README.md, "File layout".
"""
from __future__ import annotations

import json
import math
import os
import struct
import time

import msgpack
import pytest
from mcap.exceptions import EndOfFile
from mcap.reader import NonSeekingReader, make_reader

from services.recorder.recorder import Recorder, publish_time

ROBOT = "tb3"


def scan(seq: int) -> bytes:
    return msgpack.packb({"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
                          "range_min": 0.12, "range_max": 3.5, "ranges": struct.pack("<360f", *([1.5] * 360))})


def episode(world="house", seed=7, stamp=0.0) -> bytes:
    return msgpack.packb({"event": "start", "stamp": stamp, "world": world, "seed": seed, "reason": "start"})


def messages(path) -> list:
    with open(path, "rb") as f:
        return [(channel, message) for _, channel, message in make_reader(f).iter_messages(log_time_order=False)]


def metadata(path) -> list[tuple[str, dict]]:
    with open(path, "rb") as f:
        return [(m.name, dict(m.metadata)) for m in make_reader(f).iter_metadata()]


def unfinished(path) -> list:
    """Messages of a file still being written (no summary, no footer), as a crash leaves it."""
    out = []
    with open(path, "rb") as f:
        try:
            for _, channel, message in NonSeekingReader(f).iter_messages(log_time_order=False):
                out.append((channel.topic, message.data))
        except EndOfFile:
            pass
    return out


@pytest.mark.parametrize("payload, expected", [
    ({"stamp": 1.5}, 1_500_000_000), ({"stamp": 2}, 2_000_000_000), ({"stamp": 0.0}, 0),
    ({"stamp": 0.2 * 7}, 1_400_000_000),         # rounded, not truncated (7 * 0.2 is 1.4000000000000001)
    ({"stamp": 1e-10}, 0),
    ({"stamp": -0.1}, 99), ({"stamp": math.nan}, 99), ({"stamp": math.inf}, 99), ({"stamp": True}, 99),
    ({"stamp": "1.0"}, 99), ({}, 99), ([1.0], 99), (None, 99),
])
def test_publish_time_is_the_stamp_in_ns_where_there_is_a_usable_one(payload, expected):
    assert publish_time(payload, 99) == expected


def test_a_finished_file_holds_every_message_byte_for_byte(tmp_path):
    rec = Recorder(str(tmp_path / "runs"), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    t0 = time.time_ns()
    sent = {"nav/tb3/scan": [scan(s) for s in range(5)], "nav/tb3/odom": [b"\xc1 not msgpack", msgpack.packb([1])]}
    for i in range(5):
        rec.record("nav/tb3/scan", sent["nav/tb3/scan"][i], time.monotonic())
    for payload in sent["nav/tb3/odom"]:
        rec.record("nav/tb3/odom", payload, time.monotonic())
    assert rec.record("nav/tb3/episode", episode(), time.monotonic())["world"] == "house"
    t1 = time.time_ns()
    st = rec.status()
    assert (st["written"], st["file_messages"], st["unparsed"], st["files"]) == (8, 8, 2, 1)
    assert rec.last_seq == 4
    rec.close()
    path = st["file"]
    assert os.path.dirname(path) == str(tmp_path / "runs") and path.endswith(".mcap")
    assert rec.status()["bytes"] == os.path.getsize(path)

    got: dict[str, list] = {}
    for channel, message in messages(path):
        assert channel.message_encoding == "msgpack" and channel.schema_id == 0
        got.setdefault(channel.topic, []).append(message)
    assert set(got) == {"nav/tb3/scan", "nav/tb3/odom", "nav/tb3/episode"}
    for key, payloads in sent.items():
        assert [m.data for m in got[key]] == payloads
        assert [m.sequence for m in got[key]] == list(range(1, len(payloads) + 1))
    for m in got["nav/tb3/scan"] + got["nav/tb3/odom"]:
        assert t0 - 10**8 <= m.log_time <= t1 + 10**8, "receipt time, wall clock ns"
    assert [m.publish_time for m in got["nav/tb3/scan"]] == [round(s * 0.2 * 1e9) for s in range(5)]
    assert [m.publish_time for m in got["nav/tb3/odom"]] == [m.log_time for m in got["nav/tb3/odom"]]

    [(first, recording), *rest] = metadata(path)
    assert first == "wary.recording"
    assert (recording["keys"], recording["robot"], recording["library"], recording["pid"]) == \
        ("nav/**", ROBOT, "wary-recorder", str(os.getpid()))
    [(name, ep)] = rest
    assert name == "wary.episode"
    assert (ep["key"], ep["robot"], ep["world"], json.loads(ep["seed"]), json.loads(ep["stamp"])) == \
        ("nav/tb3/episode", "tb3", "house", 7, 0.0)
    assert int(ep["log_time"]) == got["nav/tb3/episode"][0].log_time


def test_a_flush_writes_the_chunk_in_progress_and_only_then_is_it_on_disk(tmp_path):
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    path = rec.file.path
    assert not rec.file.dirty
    rec.flush_if_dirty()                      # nothing new: nothing written
    size = os.path.getsize(path)
    assert rec.status()["bytes"] == size
    for s in range(3):
        rec.record("nav/tb3/scan", scan(s), time.monotonic())
    assert rec.file.dirty and unfinished(path) == [] and os.path.getsize(path) == size
    rec.flush_if_dirty()
    assert not rec.file.dirty
    assert unfinished(path) == [("nav/tb3/scan", scan(s)) for s in range(3)], "a SIGKILL now loses nothing"
    assert rec.status()["bytes"] == os.path.getsize(path) > size
    rec.record("nav/tb3/scan", scan(3), time.monotonic())
    assert len(unfinished(path)) == 3, "what came after the flush is what a crash would lose"
    rec.close()
    assert [m.data for _, m in messages(path)] == [scan(s) for s in range(4)]


def test_rotation_starts_a_file_at_each_episode_start_but_not_an_empty_one(tmp_path):
    # Named, as wary up names its recording: a time-named one would depend on whether the two
    # files began in the same second (a busy machine crossed one; then no _002).
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=True, name="run")
    rec.open()
    rec.record("nav/tb3/episode", episode("house", 1), time.monotonic())    # first message: same file
    rec.record("nav/tb3/scan", scan(0), time.monotonic())
    rec.record("nav/tb3/episode", episode("empty", 2), time.monotonic())    # a new file
    rec.record("nav/tb3/scan", scan(1), time.monotonic())
    rec.record("nav/tb3/episode", msgpack.packb({"event": "end", "stamp": 0.2, "world": "empty", "seed": 2,
                                                 "reason": "duration"}), time.monotonic())
    rec.close()
    assert len(rec.files) == 2 and rec.status()["files"] == 2
    first, second = rec.files
    # The same name again: the second gets _002, so names sort in start order.
    assert [os.path.basename(f) for f in rec.files] == ["run.mcap", "run_002.mcap"]
    assert [m.data for _, m in messages(first)] == [episode("house", 1), scan(0)]
    assert [m.data for _, m in messages(second)][:2] == [episode("empty", 2), scan(1)]
    assert [name for name, _ in metadata(second)] == ["wary.recording", "wary.episode"]
    assert [m.sequence for channel, m in messages(second) if channel.topic == "nav/tb3/episode"] == [1, 2], \
        "each file counts its channels from 1"


def test_without_rotation_one_file_takes_every_episode(tmp_path):
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    for world in ("house", "empty"):
        rec.record("nav/tb3/scan", scan(0), time.monotonic())
        rec.record("nav/tb3/episode", episode(world), time.monotonic())
    rec.close()
    assert len(rec.files) == 1
    assert [ep["world"] for name, ep in metadata(rec.files[0]) if name == "wary.episode"] == ["house", "empty"]


def test_services_metadata_keeps_what_ran_and_drops_the_counters(tmp_path):
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    rec.services("tb3", "start", {"policy": {"service": "policy", "model": "m1", "samples": 20, "received": 5,
                                             "published": 5, "rejected": 0, "last_seq": 4, "ready": True,
                                             "dropped": 0, "pending": 1, "written": 3, "bytes": 9, "unparsed": 0},
                                  "arbiter": {"service": "arbiter", "deadline": 0.1}})
    rec.close()
    [(name, data)] = [m for m in metadata(rec.files[0]) if m[0] == "wary.services"]
    assert (data["robot"], data["reason"]) == ("tb3", "start")
    assert json.loads(data["policy"]) == {"service": "policy", "model": "m1", "samples": 20}
    assert json.loads(data["arbiter"]) == {"service": "arbiter", "deadline": 0.1}
    assert data["policy"] == json.dumps({"model": "m1", "samples": 20, "service": "policy"})


def test_seq_and_unparsed_payloads(tmp_path):
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    rec.record("nav/tb3/x", msgpack.packb({"seq": 9}), time.monotonic())
    rec.record("nav/tb3/x", msgpack.packb({"seq": True}), time.monotonic())     # a bool is no seq
    rec.record("nav/tb3/x", msgpack.packb({"seq": 2.0}), time.monotonic())      # nor a float
    rec.record("nav/tb3/x", msgpack.packb("a string"), time.monotonic())
    rec.record("nav/tb3/episode", msgpack.packb({"event": "end"}), time.monotonic())   # not a start
    assert (rec.last_seq, rec.unparsed, rec.written) == (9, 1, 5)
    rec.close()


def test_an_unusable_out_dir_raises_oserror(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(OSError):
        Recorder(str(blocker / "runs"), "nav/**", ROBOT, rotate_per_episode=False).open()


def test_status_before_the_first_file_and_receipt_times_in_ns(tmp_path):
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    assert rec.status() == {"file": None, "files": 0, "written": 0, "file_messages": 0, "bytes": 0, "unparsed": 0}
    rec.open()
    rec.record("nav/tb3/x", msgpack.packb({1: "int keys are fine", "seq": 3}), 1000.0)
    rec.record("nav/tb3/x", msgpack.packb({}), 1100.0)                  # 100 s later by the same clock
    rec.record("a/episode", episode(), 1100.0)                        # a key without a robot segment
    assert (rec.unparsed, rec.last_seq) == (0, 3)
    rec.close()
    first, second, _ = [m for _, m in messages(rec.files[0])]
    assert second.log_time - first.log_time == 100 * 10**9
    [(_, ep)] = [m for m in metadata(rec.files[0]) if m[0] == "wary.episode"]
    assert (ep["key"], ep["robot"]) == ("a/episode", "")


def test_metadata_alone_is_flushed_too(tmp_path):
    """A status answer may come while nothing else does: it must reach the disk by the next
    flush like a message would."""
    rec = Recorder(str(tmp_path), "nav/**", ROBOT, rotate_per_episode=False)
    rec.open()
    size = os.path.getsize(rec.file.path)
    rec.services("tb3", "start", {"safety": {"service": "safety"}})
    assert rec.file.dirty
    rec.flush_if_dirty()
    assert os.path.getsize(rec.file.path) > size and not rec.file.dirty
    rec.close()
