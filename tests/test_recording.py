"""The project's reader of recordings on whole, filtered, truncated and damaged files."""
from __future__ import annotations

import math
import struct
import warnings

import msgpack
import pytest
from mcap.writer import Writer

from common.messages import MessageError
from common.recording import RecordingError, TruncatedRecordingWarning, episodes, key_matcher, read_messages, read_metadata


def scan(seq: int) -> dict:
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
            "range_min": 0.12, "range_max": 3.5, "ranges": struct.pack("<360f", *([1.0 + seq % 7] * 360))}


def cmd_vel(seq: int) -> dict:
    return {"seq": seq, "stamp": seq * 0.2, "v": 0.1, "w": 0.0, "alpha": 1.0, "unc_level": "low",
            "risk_level": "low", "reason": "ok", "v_policy": 0.1, "w_policy": 0.0}


def write_file(path, chunks=4, per_chunk=10, finish=True) -> list[tuple[str, bytes, int]]:
    """A recorder-like file; the (key, payload, log_time) of its messages in order."""
    out = []
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        w.add_metadata("wary.recording", {"robot": "tb3", "keys": "nav/**"})
        w.add_metadata("wary.episode", {"world": "house", "seed": "3", "stamp": "0.0"})
        ch = {k: w.register_channel(k, "msgpack", 0) for k in ("nav/tb3/scan", "nav/tb3/cmd_vel", "nav/model")}
        seq = 0
        for _ in range(chunks):
            for _ in range(per_chunk):
                key = "nav/tb3/scan" if seq % 2 == 0 else "nav/tb3/cmd_vel"
                msg = scan(seq) if seq % 2 == 0 else cmd_vel(seq)
                data, log_time = msgpack.packb(msg), 1_700_000_000_000_000_000 + seq * 10**8
                w.add_message(ch[key], log_time=log_time, data=data, publish_time=round(seq * 0.2 * 1e9))
                out.append((key, data, log_time))
                seq += 1
            w.flush()  # what the recorder's timer does: each round is one complete chunk on disk
        model = msgpack.packb({"model": "m1", "path": "/m.pt", "sha256": "ab", "metrics": {}})
        w.add_message(ch["nav/model"], log_time=out[-1][2] + 1, data=model, publish_time=out[-1][2] + 1)
        out.append(("nav/model", model, out[-1][2] + 1))
        if finish:
            w.finish()
    return out


def test_whole_file_round_trip(tmp_path):
    path = tmp_path / "run.mcap"
    sent = write_file(path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a finished file reads without a warning
        got = list(read_messages(path))
    assert [(r.key, r.data, r.log_time) for r in got] == sent
    assert got[0].decode()["ranges"] == scan(0)["ranges"] and got[0].stamp == 0.0
    assert got[-1].decode()["model"] == "m1"  # nav/model decodes as the contract's MODEL
    assert [r.sequence for r in got] == [0] * len(got)
    assert read_metadata(path)[0] == ("wary.recording", {"robot": "tb3", "keys": "nav/**"})
    assert episodes(path) == [{"world": "house", "seed": 3, "stamp": 0.0}]


def test_filters_by_key_and_time(tmp_path):
    path = tmp_path / "run.mcap"
    sent = write_file(path)
    scans = [s for s in sent if s[0] == "nav/tb3/scan"]
    assert [r.data for r in read_messages(path, keys="nav/tb3/scan")] == [s[1] for s in scans]
    assert [r.data for r in read_messages(path, keys="nav/*/scan")] == [s[1] for s in scans]
    assert len(list(read_messages(path, keys=["nav/*/scan", "nav/model"]))) == len(scans) + 1
    assert len(list(read_messages(path, keys="nav/**"))) == len(sent)
    assert list(read_messages(path, keys="nav/other/**")) == []
    # [2.0, 4.0) of sim time: seq 10..19
    assert [r.decode()["seq"] for r in read_messages(path, keys="nav/tb3/*", start=2.0, end=4.0)] == \
        list(range(10, 20))
    t0 = sent[0][2] / 1e9
    assert [r.decode()["seq"] for r in read_messages(path, start=t0 + 0.5, end=t0 + 1.0, clock="log")] == \
        list(range(5, 10))


def test_key_expressions():
    assert key_matcher("nav/**")("nav") and key_matcher("nav/**")("nav/a/b")
    assert key_matcher("**/scan")("nav/tb3/scan") and not key_matcher("nav/*")("nav/tb3/scan")
    assert key_matcher("nav/tb3/sc*")("nav/tb3/scan") and not key_matcher("nav/tb3/scan")("nav/tb3/scans")


def test_decode_names_the_broken_field(tmp_path):
    path = tmp_path / "run.mcap"
    with open(path, "wb") as f:
        w = Writer(f)
        w.start()
        c = w.register_channel("nav/tb3/odom", "msgpack", 0)
        w.add_message(c, log_time=1, data=msgpack.packb({"seq": 1, "stamp": 0.2}), publish_time=1)
        w.finish()
    [rec] = read_messages(path)
    with pytest.raises(MessageError, match="nav/tb3/odom: field 'x': missing"):
        rec.decode()


def test_truncated_file_reads_every_complete_chunk(tmp_path):
    whole = tmp_path / "whole.mcap"
    sent = write_file(whole, finish=False)  # what a SIGKILLed recorder leaves: no summary, no footer
    data = whole.read_bytes()
    cut = tmp_path / "cut.mcap"
    before = 0
    for size in list(range(8, len(data), 37)) + [len(data)]:
        cut.write_bytes(data[:size])
        with pytest.warns(TruncatedRecordingWarning, match="cut.mcap"):
            got = [(r.key, r.data, r.log_time) for r in read_messages(cut)]
        assert got == sent[:len(got)], f"cut at {size}: not a prefix of what was written"
        assert len(got) >= before
        before = len(got)
    assert before == len(sent) - 1, "the model message was never flushed into a chunk"
    with pytest.warns(TruncatedRecordingWarning):
        assert read_metadata(cut)[1][0] == "wary.episode"


def test_damaged_files_raise_a_clear_error(tmp_path):
    whole = tmp_path / "whole.mcap"
    write_file(whole)
    data = bytearray(whole.read_bytes())
    bad = tmp_path / "bad.mcap"
    # A flipped byte anywhere: either the reader notices (chunks are CRC'd) or the byte was
    # one it does not depend on; never another exception, never a wait.
    errors = 0
    for at in range(8, len(data), 11):
        damaged = bytearray(data)
        damaged[at] ^= 0xFF
        bad.write_bytes(damaged)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", TruncatedRecordingWarning)
                list(read_messages(bad))
        except RecordingError as exc:
            assert str(bad) in str(exc)
            errors += 1
    assert errors > len(data) // 11 // 2
    # A length field blown up to near the file's size: an error, not an allocation or a wait.
    damaged = bytearray(data)
    first_chunk = data.index(b"zstd") - 4 - 8 * 3 - 8 - 9
    damaged[first_chunk + 1:first_chunk + 9] = struct.pack("<Q", len(data) - 100)
    bad.write_bytes(damaged)
    with pytest.raises(RecordingError, match="bad.mcap: corrupted"):
        list(read_messages(bad))
    for content, problem in [(b"", "not an MCAP"), (b"hello world, not mcap", "not an MCAP")]:
        bad.write_bytes(content)
        with pytest.raises(RecordingError, match=f"bad.mcap: {problem}"):
            list(read_messages(bad))
    with pytest.raises(RecordingError, match="missing.mcap: cannot open"):
        list(read_messages(tmp_path / "missing.mcap"))
