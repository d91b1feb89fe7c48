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
                             "w_policy": 0.1,
                             # The arbiter's recovery marks (services/arbiter/README.md), one tick turning.
                             "recovery": "turn" if i == 1 else "none", "recovery_event": "start" if i == 1 else "none"})]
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


def tick_messages(episode: int, seq: int, skip: set[str]) -> dict[str, dict]:
    """Tick `seq` of `episode` (the sim counts seq from 0 in each): the three messages a
    series row joins, each value telling its episode and tick apart."""
    t = 0.2 * seq
    out = {"policy": {"seq": seq, "stamp": t, "v": 0.2, "w": 0.1, "sigma_v": 0.01, "sigma_w": 0.02,
                      "u": None if (episode, seq) == (0, 7) else 0.001 * seq + episode, "samples": 20,
                      "model": "m", "infer_ms": 1.0},
           "risk": {"seq": seq, "stamp": t, "risk": 0.5 + 0.004 * seq - 0.25 * episode, "level": "medium",
                    "min_range": 0.5, "bearing": 0.0, "profile": "footprint"},
           "cmd_vel": {"seq": seq, "stamp": t, "v": 0.1, "w": -0.1 * episode, "alpha": 0.01 * seq,
                       "unc_level": "low", "risk_level": "medium", "reason": "ok", "v_policy": 0.2,
                       "w_policy": 0.1}}
    return {topic: msg for topic, msg in out.items() if topic not in skip}


def test_every_series_row_has_the_u_and_r_of_its_own_tick_however_late_or_missing(tmp_path):
    """Two episodes (seq from 0 again in the second) in one file, as `wary soak` records
    them; u and R arrive before or after their command, some 40 ticks late, some never, and
    one command never comes. Each row must carry what the file holds for its tick: the
    policy's u and the risk's R of the same seq in the same episode, null where the file has
    none (and u null where the policy sent nil)."""
    ticks = 60
    missing = {3: {"policy"}, 4: {"risk"}, 5: {"policy", "risk"}, 6: {"cmd_vel"}}
    rec = Recorder(str(tmp_path / "rec"), "nav/**", R, rotate_per_episode=False)
    rec.open()
    t, expected = 100.0, []
    for episode in range(2):
        t += 0.01
        rec.record(f"nav/{R}/episode", pack({"event": "start", "stamp": 0.0, "world": "empty", "seed": episode,
                                             "reason": "start"}), t)
        late: list[tuple[int, str, dict]] = []
        for seq in range(ticks):
            msgs = tick_messages(episode, seq, missing.get(seq, set()) if episode == 0 else set())
            if "cmd_vel" in msgs:
                cmd = msgs["cmd_vel"]
                expected.append((seq, cmd["stamp"], cmd["v"], cmd["w"], cmd["alpha"],
                                 msgs["policy"]["u"] if "policy" in msgs else None,
                                 msgs["risk"]["risk"] if "risk" in msgs else None))
            # Receipt order by tick: cmd_vel before both values, between them, after them,
            # and values a tick or 40 ticks after their command.
            order = [["cmd_vel", "policy", "risk"], ["policy", "cmd_vel", "risk"], ["policy", "risk", "cmd_vel"],
                     ["risk", "cmd_vel"], ["cmd_vel"]][seq % 5]
            for topic in order:
                if topic in msgs:
                    t += 0.01
                    rec.record(f"nav/{R}/{topic}", pack(msgs.pop(topic)), t)
            for topic, msg in msgs.items():
                late.append((seq + (40 if seq % 10 == 9 else 1), topic, msg))
            for _, topic, msg in [x for x in late if x[0] == seq]:
                t += 0.01
                rec.record(f"nav/{R}/{topic}", pack(msg), t)
            late = [x for x in late if x[0] != seq]
        for _, topic, msg in late:             # after the episode's last command
            t += 0.01
            rec.record(f"nav/{R}/{topic}", pack(msg), t)
    rec.close()

    out = tmp_path / "fox.mcap"
    done = export(rec.files[0], "--foxglove", out)
    assert done.returncode == 0, done.stderr
    with open(out, "rb") as f:
        rows = [json.loads(m.data) for _, channel, m in make_reader(f).iter_messages()
                if channel.topic == f"/{R}/series"]
    got = [(r["seq"], r["stamp"], r["v"], r["w"], r["alpha"], r["u"], r["R"]) for r in rows]
    assert len(got) == 2 * ticks - 1
    assert sorted(got, key=str) == sorted(expected, key=str)


def test_the_live_view_waits_a_few_ticks_for_a_late_value_then_goes_on_without_it():
    """`wary up --foxglove` cannot wait for the end of the run: a row waits for its u and R
    until the robot's messages are LIVE_SERIES_WAIT_TICKS past its seq."""
    from wary.export import LIVE_SERIES_WAIT_TICKS, SeriesJoin

    join, rows = SeriesJoin(LIVE_SERIES_WAIT_TICKS), []
    late_policy = tick_messages(1, 0, set())["policy"]
    for seq in range(LIVE_SERIES_WAIT_TICKS + 3):
        msgs = tick_messages(1, seq, {"policy"} if seq in (0, 1) else set())
        for topic in ("cmd_vel", "risk", "policy"):
            if topic in msgs:
                rows += join.add(topic, msgs[topic])
        if seq == 2:
            rows += join.add("policy", late_policy)       # two ticks late: still joined
    by_seq = {r["seq"]: r for r in rows}
    assert by_seq[0]["u"] == late_policy["u"] and by_seq[0]["R"] is not None
    assert by_seq[1]["u"] is None and by_seq[1]["R"] is not None      # never came: not waited for
    assert sorted(by_seq) == list(range(LIVE_SERIES_WAIT_TICKS + 3))
    assert join.flush() == []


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


def test_the_rosbag2_export_reads_back_with_rosbags_every_message_values_equal(recording, tmp_path):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_typestore

    humble = get_typestore(Stores.ROS2_HUMBLE)
    out = tmp_path / "bag"
    done = export(recording, "--rosbag2", out)
    assert done.returncode == 0, done.stderr
    assert "1 message(s) broke the contract and were left out" in done.stderr
    sent = {}
    for topic, msg in ticks():
        sent.setdefault(topic, []).append(msg)
    got: dict[str, list] = {}
    with Reader(out) as bag:
        assert bag.ros_distro is None or isinstance(bag.ros_distro, str)
        types = {c.topic: c.msgtype for c in bag.connections}
        for connection, t, data in bag.messages():
            got.setdefault(connection.topic, []).append((t, humble.deserialize_cdr(data, connection.msgtype)))
    assert types == {"/scan": "sensor_msgs/msg/LaserScan", "/odom": "nav_msgs/msg/Odometry",
                     "/tf": "tf2_msgs/msg/TFMessage", "/tf_static": "tf2_msgs/msg/TFMessage",
                     "/cmd_vel": "geometry_msgs/msg/Twist", "/wary/decision": "diagnostic_msgs/msg/DiagnosticArray",
                     "/wary/u": "std_msgs/msg/Float64", "/wary/risk": "std_msgs/msg/Float64"}
    assert {k: len(v) for k, v in got.items()} == {**{k: TICKS for k in types}, "/tf_static": 1}
    stamp_ns = lambda m: int(round(m["stamp"] * 1e9))  # noqa: E731
    for s, (t, scan) in zip(sent["scan"], got["/scan"]):
        assert t == stamp_ns(s) and scan.header.stamp.sec * 10**9 + scan.header.stamp.nanosec == t
        assert scan.ranges.tobytes() == s["ranges"] and scan.header.frame_id == "base_scan"
        for field in ("angle_min", "angle_increment", "range_min", "range_max"):   # float32 in LaserScan
            assert getattr(scan, field) == np.float32(s[field])
    for o, (t, odom), (_, tf) in zip(sent["odom"], got["/odom"], got["/tf"]):
        p, q = odom.pose.pose.position, odom.pose.pose.orientation
        assert t == stamp_ns(o) and (p.x, p.y, odom.twist.twist.linear.x, odom.twist.twist.angular.z) == \
            (o["x"], o["y"], o["v"], o["w"])
        assert math.atan2(2 * q.w * q.z, 1 - 2 * q.z * q.z) == pytest.approx(o["yaw"], abs=1e-12)
        frame = tf.transforms[0]
        assert (frame.header.frame_id, frame.child_frame_id) == ("odom", "base_footprint")
        assert (frame.transform.translation.x, frame.transform.translation.y) == (o["x"], o["y"])
    for c, (t, twist), (_, decision) in zip(sent["cmd_vel"], got["/cmd_vel"], got["/wary/decision"]):
        assert t == stamp_ns(c) and (twist.linear.x, twist.angular.z) == (c["v"], c["w"])
        values = {kv.key: kv.value for kv in decision.status[0].values}
        assert float(values["alpha"]) == c["alpha"] and values["reason"] == c["reason"] == decision.status[0].message
        assert (values["unc_level"], values["risk_level"], float(values["v_policy"])) == \
            (c["unc_level"], c["risk_level"], c["v_policy"])
        assert (values["recovery"], values["recovery_event"]) == (c["recovery"], c["recovery_event"])
    assert [m.data for _, m in got["/wary/u"]] == [p["u"] for p in sent["policy"]]
    assert [m.data for _, m in got["/wary/risk"]] == [r["risk"] for r in sent["risk"]]
    again = export(recording, "--rosbag2", out)
    assert again.returncode == 2 and again.stderr.strip().splitlines()[-1] == \
        f"wary export: error: --rosbag2 {out} exists and is not empty: give --overwrite to replace it"


def test_the_rosbag2_export_names_its_storage_file_as_rosbag2_does(recording, tmp_path):
    import yaml
    from rosbags.rosbag2 import Reader

    out = tmp_path / "nested" / "run_bag"      # its parent folder is made (docs/cli.md)
    for argv in ((), ("--overwrite",)):     # a first export, then one replacing it
        done = export(recording, "--rosbag2", out, *argv)
        assert done.returncode == 0, done.stderr
        # ros2 bag record's layout: DIR/metadata.yaml and DIR/DIR_0.mcap, nothing hidden beside it.
        assert sorted(p.name for p in out.iterdir()) == ["metadata.yaml", "run_bag_0.mcap"]
        assert sorted(p.name for p in out.parent.iterdir()) == ["run_bag"]
        info = yaml.safe_load((out / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
        assert info["relative_file_paths"] == ["run_bag_0.mcap"]
        assert [f["path"] for f in info["files"]] == ["run_bag_0.mcap"]
        with Reader(out) as bag:
            assert bag.message_count == sum(1 for _ in bag.messages()) > 0
