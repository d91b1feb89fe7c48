"""Contract tests of the recorder: a real process on a private Zenoh bus, real MCAP files."""
from __future__ import annotations

import math
import os
import signal
import struct
import subprocess
import sys
import time

import msgpack
import pytest
import zenoh
from mcap.reader import make_reader

from common.recording import META_EPISODE, TruncatedRecordingWarning, read_messages, read_metadata
from tests.conftest import ROOT


def scan(seq: int) -> dict:
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
            "range_min": 0.12, "range_max": 3.5, "ranges": struct.pack("<360f", *([1.5] * 360))}


def odom(seq: int) -> dict:
    return {"seq": seq, "stamp": seq * 0.2, "x": 0.01 * seq, "y": 0.0, "yaw": 0.0, "v": 0.1, "w": 0.0,
            "clearance": 0.5}


def start_recorder(start_service, bus, robot, out, *args):
    rec = start_service("recorder", "--out", str(out), "--keys", f"nav/{robot}/**", *args)
    assert bus.alive(f"nav/{robot}/alive/recorder"), rec.output()
    return rec


def status(bus, robot) -> dict | None:
    """The recorder's status map: the first answer, not waiting for the query to be closed."""
    for reply in bus.session.get(f"nav/{robot}/recorder/status", timeout=3.0,
                                 consolidation=zenoh.ConsolidationMode.NONE):
        if reply.ok is not None:
            return msgpack.unpackb(reply.ok.payload.to_bytes())
    return None


def wait_written(bus, robot, n, timeout=30.0) -> dict:
    """The recorder's status once it has written n messages (or the last one seen)."""
    end = time.time() + timeout
    st = None
    while time.time() < end:
        st = status(bus, robot)
        if st and st.get("written", 0) >= n:
            break
        time.sleep(0.1)
    return st


def mcap_files(out) -> list[str]:
    return sorted(os.path.join(out, f) for f in os.listdir(out) if f.endswith(".mcap"))


def test_burst_of_interleaved_keys_is_stored_byte_exact(bus, robot, start_service, tmp_path):
    out = tmp_path / "rec"
    rec = start_recorder(start_service, bus, robot, out)
    keys = [f"nav/{robot}/scan", f"nav/{robot}/odom", f"nav/{robot}/policy", f"nav/{robot}/cmd_vel"]
    sent: dict[str, list[bytes]] = {k: [] for k in keys}
    t0 = time.time_ns()
    for i in range(10_000):
        key = keys[i % 4]
        msg = scan(i) if key.endswith("scan") else odom(i) if key.endswith("odom") else \
            {"seq": i, "stamp": i * 0.2, "v": 0.1}
        payload = msgpack.packb(msg)
        bus.put(key, payload)
        sent[key].append(payload)
    # What the recorder stores without judging it: a payload that is not msgpack at all.
    bus.put(f"nav/{robot}/odom", b"\xc1 not msgpack")
    sent[f"nav/{robot}/odom"].append(b"\xc1 not msgpack")
    st = wait_written(bus, robot, 10_001)
    t1 = time.time_ns()
    assert st["written"] == 10_001 and st["unparsed"] == 1 and st["dropped"] == 0, st
    print(f"burst: 10,001 messages stored in {(t1 - t0) / 1e9:.2f} s "
          f"({10_001 / ((t1 - t0) / 1e9):.0f} msg/s, sender included)")
    assert rec.stop() == 0, rec.log.read_text()

    [path] = mcap_files(out)
    assert os.path.basename(path)[:4].isdigit() and st["file"] == path
    got: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f)  # the standard (seeking) reader: needs the summary and footer
        for schema, channel, message in reader.iter_messages(log_time_order=False):
            assert schema is None and channel.schema_id == 0 and channel.message_encoding == "msgpack"
            got.setdefault(channel.topic, []).append(message)
        assert reader.get_summary().statistics.message_count == 10_001
    assert set(got) == set(keys)
    for key in keys:
        assert [m.data for m in got[key]] == sent[key], key
        assert [m.sequence for m in got[key]] == list(range(1, len(sent[key]) + 1))
        assert all(t0 <= m.log_time <= t1 for m in got[key])
        for m in got[key]:
            try:
                stamp = msgpack.unpackb(m.data)["stamp"]
            except Exception:
                assert m.publish_time == m.log_time  # no stamp: receipt time stands in
            else:
                assert m.publish_time == round(stamp * 1e9)


def test_a_stamp_no_mcap_time_can_hold_is_recorded_at_its_receipt_and_the_recorder_goes_on(
        bus, robot, start_service, tmp_path):
    """A hostile stamp (1e300 s: x 1e9 is inf; 2.0^70 s: past uint64 ns) once raised
    OverflowError in the recorder's loop, which catches only OSError: one message would end
    the recording with a traceback."""
    out = tmp_path / "rec"
    rec = start_recorder(start_service, bus, robot, out)
    hostile = [msgpack.packb({"seq": 1, "stamp": 1e300}), msgpack.packb({"seq": 2, "stamp": 2.0 ** 70})]
    for payload in hostile:
        bus.put(f"nav/{robot}/odom", payload)
    bus.put(f"nav/{robot}/odom", msgpack.packb(odom(3)))
    st = wait_written(bus, robot, 3)
    assert st is not None and st["written"] == 3, rec.output()
    assert rec.stop() == 0, rec.output()
    [path] = mcap_files(out)
    with open(path, "rb") as f:
        messages = [m for _, _, m in make_reader(f).iter_messages(log_time_order=False)]
    assert [m.data for m in messages[:2]] == hostile
    assert all(m.publish_time == m.log_time for m in messages[:2])
    assert messages[2].publish_time == round(3 * 0.2 * 1e9)


def test_episode_metadata_and_rotation(bus, robot, start_service, tmp_path):
    out = tmp_path / "rec"
    rec = start_recorder(start_service, bus, robot, out, "--rotate-per-episode")
    n = 0
    for _ep, (world, seed) in enumerate([("house", 7), ("empty", 8)]):
        bus.put(f"nav/{robot}/episode", {"event": "start", "stamp": 0.0, "world": world, "seed": seed,
                                         "reason": ""})
        for seq in range(5):
            bus.put(f"nav/{robot}/scan", scan(seq))
        bus.put(f"nav/{robot}/episode", {"event": "end", "stamp": 1.0, "world": world, "seed": seed,
                                         "reason": "duration"})
        n += 7
        wait_written(bus, robot, n)
    assert rec.stop() == 0, rec.log.read_text()

    files = mcap_files(out)
    assert len(files) == 2, files
    for path, (world, seed) in zip(files, [("house", 7), ("empty", 8)]):
        meta = read_metadata(path)
        names = [name for name, _ in meta]
        assert names[0] == "wary.recording"
        [episode] = [m for name, m in meta if name == META_EPISODE]
        assert episode["world"] == world and episode["seed"] == seed
        records = list(read_messages(path))
        assert records[0].decode()["event"] == "start" and len(records) == 7
    # The recorder's own status queryable answers its status query of the stack.
    services = [m for path in files for name, m in read_metadata(path) if name == "wary.services"]
    assert any(m.get("recorder", {}).get("service") == "recorder" for m in services), services


def test_sigkill_loses_at_most_the_last_half_second(bus, robot, start_service, tmp_path):
    """README: the chunk in progress is written every 0.5 s (the default, as the stack runs
    it), so a SIGKILL loses at most the last 0.5 s, plus what was still queued. The bound
    below is 0.5 s plus 0.25 s for delivery and a flush a scheduler slice late on a loaded
    2-core machine; tests/test_defaults.py measures the flush period itself."""
    out = tmp_path / "rec"
    rec = start_recorder(start_service, bus, robot, out)
    sent_at = []
    t_end = time.monotonic() + 3.0
    seq = 0
    while time.monotonic() < t_end:
        bus.put(f"nav/{robot}/scan", scan(seq))
        sent_at.append(time.monotonic())
        seq += 1
        time.sleep(0.01)
    rec.proc.send_signal(signal.SIGKILL)
    killed_at = time.monotonic()
    rec.proc.wait()

    [path] = mcap_files(out)
    with pytest.warns(TruncatedRecordingWarning):
        seqs = [r.decode()["seq"] for r in read_messages(path)]
    assert seqs == list(range(len(seqs))), "what was stored is a prefix of what was sent"
    lost = len(sent_at) - len(seqs)
    lost_s = killed_at - sent_at[len(seqs)] if lost else 0.0
    print(f"SIGKILL at {len(sent_at) / 3.0:.0f} msg/s: {lost} of {len(sent_at)} lost, "
          f"the last {lost_s:.2f} s")
    assert len(seqs) > 0 and lost_s <= 0.5 + 0.25


def test_unwritable_out_is_a_clear_error(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    proc = subprocess.run([sys.executable, "-m", "services.recorder", "--out", str(blocker / "rec")],
                          cwd=ROOT, capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert "cannot write recordings to" in proc.stderr and str(blocker / "rec") in proc.stderr
