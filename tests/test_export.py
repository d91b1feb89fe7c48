"""`wary export RUN.mcap --foxglove OUT.mcap`: a recording written by the recorder's own
writer, exported, and read back with the mcap package's reader: Foxglove's schemas, the
channels the export's docstring lists, one message per source message, the series values."""
import asyncio
import json
import math
import signal
import socket
import subprocess
import sys
import time

import msgpack
import numpy as np
import pytest
from conftest import ROOT
from mcap.reader import make_reader
from ros2_peer import HASHES, laser_scan_cdr

from navsim.world import obstacle_outlines
from services.recorder.recorder import Recorder

R = "tb3"
TICKS = 10
ROS_SCAN = "0/scan/sensor_msgs::msg::dds_::LaserScan_/" + HASHES["sensor_msgs/msg/LaserScan"]


def pack(msg: dict) -> bytes:
    return msgpack.packb(msg, use_bin_type=True)


def ticks() -> list[tuple[str, dict]]:
    out = [("episode", {"event": "start", "stamp": 0.0, "world": "turtlebot3_world", "seed": 3, "reason": ""})]
    for i in range(TICKS):
        t = 0.2 * i
        ranges = np.full(360, np.inf, dtype="<f4")
        ranges[0] = 0.5 + 0.1 * i
        out += [("scan", {"seq": i, "stamp": t, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
                          "range_min": 0.12, "range_max": 3.5, "ranges": ranges.tobytes()}),
                ("odom", {"seq": i, "stamp": t, "x": -2.0 + 0.02 * i, "y": 0.5, "yaw": 0.1 * i, "v": 0.1,
                          "w": 0.0, "clearance": 0.4}),
                ("policy", {"seq": i, "stamp": t, "v": 0.2, "w": 0.1, "sigma_v": 0.01, "sigma_w": 0.02,
                            "u": 0.05 + 0.01 * i, "samples": 20, "model": "m", "infer_ms": 1.0}),
                ("risk", {"seq": i, "stamp": t, "risk": 0.1 * (i % 3), "level": "low", "min_range": 0.5,
                          "bearing": 0.0, "profile": "footprint"}),
                ("cmd_vel", {"seq": i, "stamp": t, "v": 0.2 * (1 - 0.05 * i), "w": 0.1, "alpha": 1 - 0.05 * i,
                             "unc_level": "low", "risk_level": "low", "reason": "ok", "v_policy": 0.2,
                             "w_policy": 0.1})]
    return out


@pytest.fixture
def recording(tmp_path):
    rec = Recorder(str(tmp_path / "rec"), "nav/**, 0/**", R, rotate_per_episode=False)
    rec.open()
    t = 100.0
    for topic, msg in ticks():
        t += 0.01
        rec.record(f"nav/{R}/{topic}", pack(msg), t)
    rec.record(f"nav/{R}/scan", b"\xc1 not msgpack", t + 0.01)          # left out, said so
    for i in range(3):
        rec.record(ROS_SCAN, laser_scan_cdr(np.ones(230, dtype=np.float32), 5.0 + i), t + 0.02 * (i + 1))
    rec.close()
    return rec.files[0]


def export(*args):
    return subprocess.run([sys.executable, "-m", "wary.cli", "export", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_the_export_has_foxglove_schemas_channels_and_counts(recording, tmp_path):
    out = tmp_path / "fox.mcap"
    done = export(recording, "--foxglove", out)
    assert done.returncode == 0, done.stderr
    assert "1 message broke the contract and was left out" in done.stderr
    with open(out, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        counts = {c.topic: summary.statistics.channel_message_counts[c.id] for c in summary.channels.values()}

        def schema(topic):
            s = summary.schemas[channels[topic].schema_id]
            return s.name, s.encoding, channels[topic].message_encoding

        assert schema(f"/{R}/scan") == ("foxglove.LaserScan", "protobuf", "protobuf")
        assert schema("/tf") == ("foxglove.FrameTransforms", "protobuf", "protobuf")
        for topic in (f"/{R}/robot", f"/{R}/trajectory", "/world/obstacles"):
            assert schema(topic) == ("foxglove.SceneUpdate", "protobuf", "protobuf")
        assert schema(f"/{R}/series") == ("wary.Series", "jsonschema", "json")
        assert schema("/scan") == ("sensor_msgs/msg/LaserScan", "ros2msg", "cdr")
        assert counts[f"/{R}/scan"] == TICKS and counts["/tf"] == TICKS and counts[f"/{R}/series"] == TICKS
        assert counts["/world/obstacles"] == 1 and counts[f"/{R}/robot"] == 1 and counts["/scan"] == 3
        assert counts[f"/{R}/trajectory"] >= 1

        f.seek(0)
        by_topic = {}
        for _, channel, message in make_reader(f).iter_messages():
            by_topic.setdefault(channel.topic, []).append(message)
    # Times are the stamps: tick i at 0.2 i s.
    assert [m.log_time for m in by_topic[f"/{R}/scan"]] == [round(0.2 * i * 1e9) for i in range(TICKS)]
    rows = [json.loads(m.data) for m in by_topic[f"/{R}/series"]]
    assert [r["seq"] for r in rows] == list(range(TICKS))
    for i, row in enumerate(rows):
        assert row["alpha"] == pytest.approx(1 - 0.05 * i) and row["v"] == pytest.approx(0.2 * (1 - 0.05 * i))
        assert row["u"] == pytest.approx(0.05 + 0.01 * i) and row["R"] == pytest.approx(0.1 * (i % 3))
        assert row["w"] == 0.1
    # Every obstacle of the world is in the scene, by its name in the sim's world file.
    scene = by_topic["/world/obstacles"][0].data
    labels = [label for label, _ in obstacle_outlines("turtlebot3_world")]
    assert labels and all(f"obstacle/{label}".encode() in scene for label in labels)
    # The frames the 3D panel needs: world -> tb3/base_link -> tb3/base_scan.
    tf = by_topic["/tf"][0].data
    assert all(name in tf for name in (b"world", b"tb3/base_link", b"tb3/base_scan"))
    # The ROS 2 topic as it was recorded, byte for byte.
    assert by_topic["/scan"][0].data == laser_scan_cdr(np.ones(230, dtype=np.float32), 5.0)


def test_export_errors_are_one_line_and_status_2(recording, tmp_path):
    done = export(tmp_path / "missing.mcap", "--foxglove", tmp_path / "o.mcap")
    assert done.returncode == 2 and done.stderr.strip().count("\n") == 0 and "no such recording" in done.stderr
    existing = tmp_path / "exists.mcap"
    existing.write_bytes(b"keep me")
    done = export(recording, "--foxglove", existing)
    assert done.returncode == 2 and "--overwrite" in done.stderr and existing.read_bytes() == b"keep me"
    assert export(recording, "--foxglove", existing, "--overwrite").returncode == 0
    assert existing.read_bytes()[:8] == b"\x89MCAP0\r\n"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def foxglove_client(url: str, wanted: set[str], timeout: float) -> tuple[set[str], dict]:
    """Foxglove's WebSocket protocol from the client's side: the channels advertised, and the
    first message of /tb3/series once subscribed."""
    import websockets

    channels: dict[str, int] = {}
    async with websockets.connect(url, subprotocols=["foxglove.sdk.v1"]) as ws:
        end = asyncio.get_running_loop().time() + timeout
        subscribed = False
        while asyncio.get_running_loop().time() < end:
            frame = await asyncio.wait_for(ws.recv(), timeout=end - asyncio.get_running_loop().time())
            if isinstance(frame, str):
                op = json.loads(frame)
                if op.get("op") == "advertise":
                    channels.update({c["topic"]: c["id"] for c in op["channels"]})
                if not subscribed and wanted <= set(channels):
                    await ws.send(json.dumps({"op": "subscribe", "subscriptions": [
                        {"id": 1, "channelId": channels["/tb3/series"]}]}))
                    subscribed = True
            elif frame[0] == 0x01 and int.from_bytes(frame[1:5], "little") == 1:
                return set(channels), json.loads(frame[13:])   # op, subscription, log time, payload
    return set(channels), {}


def test_wary_up_serves_the_running_stack_on_foxglove_websocket(tmp_path):
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--duration", "30", "--skip", "trainer,expert",
                             "--foxglove", f"127.0.0.1:{port}", "--out", str(tmp_path)],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = []
    try:
        end = time.time() + 90
        while time.time() < end and not any(f"foxglove: ws://127.0.0.1:{port}" in line for line in seen):
            seen.append(proc.stdout.readline())
        assert any(f"ws://127.0.0.1:{port}" in line for line in seen), "".join(seen)
        wanted = {"/tb3/scan", "/tf", "/tb3/series", "/tb3/robot", "/world/obstacles"}
        channels, row = asyncio.run(foxglove_client(f"ws://127.0.0.1:{port}", wanted, timeout=60))
        assert wanted <= channels, channels
        assert set(row) == {"seq", "stamp", "v", "w", "alpha", "u", "R"} and 0.0 <= row["alpha"] <= 1.0, row
    finally:
        proc.send_signal(signal.SIGINT)
        proc.communicate(timeout=60)
    assert proc.returncode == 130      # stopped by Ctrl-C, as the shell counts it (docs/cli.md)
