"""`wary up --ros2 --connect ENDPOINT`: the stack without the sim, joined to a ROS 2 graph's
router, drives a robot that speaks only rmw_zenoh (ros2_peer.py); the recording holds the
stack's keys as msgpack and the ROS 2 topics as CDR with their ros2msg schemas."""
import json
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import zenoh
from conftest import ROOT
from mcap.reader import make_reader
from ros2_peer import HASHES, RobotPeer, laser_scan_cdr, odometry_cdr
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)
SCAN_KEY = "0/scan/sensor_msgs::msg::dds_::LaserScan_/" + HASHES["sensor_msgs/msg/LaserScan"]
CMD_KEY = "0/cmd_vel/geometry_msgs::msg::dds_::Twist_/" + HASHES["geometry_msgs/msg/Twist"]


def rmw_zenohd(tmp_path):
    """A stand-in for `ros2 run rmw_zenoh_cpp rmw_zenohd`: a Zenoh router."""
    endpoint = f"unixsock-stream/{tmp_path}/rmw_zenohd.sock"
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf), endpoint


def test_wary_up_ros2_drives_the_robot_and_records_both_worlds(tmp_path):
    router, endpoint = rmw_zenohd(tmp_path)
    peer = RobotPeer(endpoint)
    robot = "rosup"
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--ros2", "--connect", endpoint,
                             "--duration", "0", "--skip", "expert,trainer", "--robot", robot,
                             "--runs", str(tmp_path / "runs")],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out: list[str] = []
    threading.Thread(target=lambda: out.extend(proc.stdout), daemon=True).start()
    sent = 0
    try:
        assert peer.bridge_tokens(timeout=90), "".join(out)
        t = 50.0
        peer.put_odom(odometry_cdr(0.0, 0.0, 0.0, 0.0, 0.0, t))
        twists = []
        end = time.time() + 60
        while len(twists) < 10 and time.time() < end:
            t += 0.2
            peer.put_scan(laser_scan_cdr(np.full(230, 1.5, dtype=np.float32), t))
            sent += 1
            twists += peer.take_commands(1, timeout=0.2)
        assert len(twists) >= 10, "".join(out[-40:])
        for payload, attachment in twists:
            twist = TS.deserialize_cdr(payload, "geometry_msgs/msg/Twist")
            assert abs(twist.linear.x) <= 0.22 and len(attachment) == 33
        time.sleep(0.5)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        peer.close()
        router.close()
    assert proc.returncode == 130, "".join(out[-40:])     # Ctrl-C, as the shell counts it (docs/cli.md)

    [run_dir] = list((tmp_path / "runs").iterdir())
    with open(run_dir / "run.mcap", "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        channels = {c.topic: c for c in summary.channels.values()}
        counts = summary.statistics.channel_message_counts
        assert channels[f"nav/{robot}/scan"].message_encoding == "msgpack"
        assert channels[f"nav/{robot}/cmd_vel"].message_encoding == "msgpack"
        for key, ros_type in ((SCAN_KEY, "sensor_msgs/msg/LaserScan"), (CMD_KEY, "geometry_msgs/msg/Twist")):
            ch = channels[key]
            schema = summary.schemas[ch.schema_id]
            assert ch.message_encoding == "cdr" and schema.encoding == "ros2msg" and schema.name == ros_type
        assert b"float32[] ranges" in summary.schemas[channels[SCAN_KEY].schema_id].data
        assert counts[channels[SCAN_KEY].id] == sent
        assert counts[channels[f"nav/{robot}/scan"].id] == sent
        assert counts[channels[CMD_KEY].id] >= len(twists)
        f.seek(0)
        first = next(make_reader(f).iter_messages(topics=[SCAN_KEY]))[2]
        scan = TS.deserialize_cdr(first.data, "sensor_msgs/msg/LaserScan")
        assert len(scan.ranges) == 230 and scan.ranges[0] == np.float32(1.5)
    config = json.loads((run_dir / "config.json").read_text())
    assert [c for c in config["services"] if "services.sim" in " ".join(c)] == []


def up_ros2(tmp_path, connect: str, *more: str) -> subprocess.CompletedProcess:
    """`wary up --ros2 --connect CONNECT` into tmp_path/runs, its temporary files in tmp_path/tmp."""
    (tmp_path / "tmp").mkdir(exist_ok=True)
    return subprocess.run([sys.executable, "-m", "wary.cli", "up", "--ros2", "--connect", connect, *more,
                           "--out", str(tmp_path / "runs")], cwd=ROOT, capture_output=True, text=True, timeout=120,
                          env={**os.environ, "TMPDIR": str(tmp_path / "tmp")})


def assert_nothing_left(tmp_path, p) -> None:
    """A start that failed: no run folder (not even runs/), no temporary folder."""
    assert not (tmp_path / "runs").exists(), sorted(map(str, (tmp_path / "runs").rglob("*")))
    assert list((tmp_path / "tmp").iterdir()) == [], p.stderr


@pytest.mark.parametrize("connect, says", [
    ("garbage", "--connect 'garbage': not an endpoint; write <protocol>/<address>"),
    ("tcp/127.0.0.1", "--connect 'tcp/127.0.0.1': a tcp endpoint's address is HOST:PORT"),
    ("tcp/127.0.0.1:99999", "with a port 1-65535"),
])
def test_wary_up_ros2_with_a_bad_endpoint_is_one_line_and_status_2(tmp_path, connect, says):
    p = up_ros2(tmp_path, connect)
    assert p.returncode == 2 and p.stderr.splitlines() == [p.stderr.strip()] and says in p.stderr, p.stderr
    assert_nothing_left(tmp_path, p)


def test_wary_up_ros2_without_a_router_is_one_line_and_status_1_at_once(tmp_path):
    # docs/cli.md: a stack that cannot be reached is status 1; nothing there is found at once.
    t0 = time.monotonic()
    p = up_ros2(tmp_path, f"unixsock-stream/{tmp_path}/nothing.sock")
    assert p.returncode == 1 and p.stderr.splitlines() == [p.stderr.strip()], p.stderr
    assert time.monotonic() - t0 < 4.0     # not Zenoh's 5 s connect timeout
    assert "no ROS 2 router" in p.stderr and "rmw_zenohd" in p.stderr and "no such socket file" in p.stderr
    assert ".rs" not in p.stderr, p.stderr
    assert_nothing_left(tmp_path, p)
    p = subprocess.run([sys.executable, "-m", "wary.cli", "up", "--connect", "tcp/localhost:7447",
                        "--runs", str(tmp_path / "runs")], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert p.returncode == 2 and "go with --ros2" in p.stderr, p.stderr


def test_wary_up_ros2_at_a_listener_that_is_not_zenoh_is_one_line_status_1_and_leaves_nothing(tmp_path):
    sock = tmp_path / "not_zenoh.sock"
    listener = socket.socket(socket.AF_UNIX)
    listener.bind(str(sock))
    listener.listen(8)     # takes connections and never speaks Zenoh
    try:
        p = up_ros2(tmp_path, f"unixsock-stream/{sock}")
    finally:
        listener.close()
    assert p.returncode == 1 and p.stderr.splitlines() == [p.stderr.strip()], p.stderr
    assert "no ROS 2 router" in p.stderr and "something listens there" in p.stderr and ".rs" not in p.stderr
    assert_nothing_left(tmp_path, p)


def test_ctrl_c_while_wary_up_ros2_waits_for_its_router_leaves_nothing(tmp_path):
    sock = tmp_path / "not_zenoh.sock"
    listener = socket.socket(socket.AF_UNIX)
    listener.bind(str(sock))
    listener.listen(8)
    (tmp_path / "tmp").mkdir()
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--ros2", "--connect", f"unixsock-stream/{sock}",
                             "--out", str(tmp_path / "runs")], cwd=ROOT, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "TMPDIR": str(tmp_path / "tmp")})
    try:
        end = time.monotonic() + 60      # until its run folder is there: it waits on the router
        while not (tmp_path / "runs").exists() and time.monotonic() < end and proc.poll() is None:
            time.sleep(0.05)
        time.sleep(1.0)                  # inside Zenoh's 5 s of trying
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        listener.close()
    assert proc.returncode == 130, err       # docs/cli.md: Ctrl-C
    assert err.strip().splitlines()[-1] == "wary up: interrupted (SIGINT): nothing had started; no run folder kept", err
    assert_nothing_left(tmp_path, proc)
