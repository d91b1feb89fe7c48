"""services/ros2 as a process between a robot that speaks only rmw_zenoh (ros2_peer.py) and
the stack: the real policy, safety and arbiter drive it, one Twist per scan; garbage CDR,
late and unknown commands, and a silent arbiter are answered as its README says."""
import math
import re
import subprocess
import sys
import time

import msgpack
import numpy as np
import pytest
from conftest import ROOT, take
from mcap.reader import make_reader
from ros2_peer import HASHES, RobotPeer, laser_scan_cdr, odometry_cdr
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)
BEAMS_LDS02 = 230
HZ = 5.0


def lds02_ranges(wall_m: float) -> np.ndarray:
    """An LDS-02's open room with a wall `wall_m` ahead (beams within 20 degrees of ahead)."""
    ranges = np.full(BEAMS_LDS02, np.inf, dtype=np.float32)
    deg = np.arange(BEAMS_LDS02) * 360 / BEAMS_LDS02
    ranges[(deg < 20) | (deg > 340)] = wall_m
    return ranges


def command(seq: int, stamp: float, v: float = 0.1, w: float = 0.2) -> dict:
    """A cmd_vel as the arbiter sends it (the contract's fields)."""
    return {"seq": seq, "stamp": stamp, "v": v, "w": w, "alpha": 1.0, "unc_level": "low",
            "risk_level": "low", "reason": "ok", "v_policy": v, "w_policy": w}


def start_bridge(start_service, bus, robot, *args):
    svc = start_service("ros2", *args)
    assert bus.alive(f"nav/{robot}/alive/ros2"), svc.output()
    return svc


def test_a_robot_on_rmw_zenoh_is_driven_by_policy_safety_and_arbiter_one_twist_per_scan(
        bus, robot, start_service):
    services = [start_service("policy"), start_service("safety"), start_service("arbiter")]
    bridge = start_service("ros2", "--max-age", "1.0")   # generous: this machine is shared
    for svc in (*services, bridge):
        assert bus.alive(f"nav/{robot}/alive/{svc.name}", timeout=60), svc.output()
    arbiter_cmds = bus.listen(f"nav/{robot}/cmd_vel")
    scans = bus.listen(f"nav/{robot}/scan")
    peer = RobotPeer(bus.endpoint)
    try:
        assert peer.bridge_tokens(), bridge.output()
        t = 1000.0
        peer.put_odom(odometry_cdr(0.5, -0.25, 0.3, 0.0, 0.0, t))
        # Warm up until the services have found each other: the first Twist back.
        for _ in range(100):
            t += 1 / HZ
            peer.put_scan(laser_scan_cdr(lds02_ranges(1.0), t))
            if peer.take_commands(1, timeout=1 / HZ):
                break
        else:
            raise AssertionError("no Twist came back: " + bridge.output()[-2000:])
        time.sleep(1.0)
        while not peer.commands.empty():
            peer.commands.get()
        while not arbiter_cmds.empty():
            arbiter_cmds.get()
        while not scans.empty():
            scans.get()

        n = 15
        for i in range(n):
            t += 1 / HZ
            peer.put_odom(odometry_cdr(0.5 + 0.01 * i, -0.25, 0.3, 0.05, 0.0, t))
            peer.put_scan(laser_scan_cdr(lds02_ranges(0.4 if i % 2 else 1.5), t))
            time.sleep(1 / HZ)
        got = peer.take_commands(n, timeout=10)
        time.sleep(0.5)
        assert len(got) == n and peer.commands.empty(), f"{len(got)} Twists for {n} scans"

        seen = [take(scans, timeout=5) for _ in range(n)]
        assert all(s is not None for s in seen)
        assert [s["seq"] for s in seen] == list(range(seen[0]["seq"], seen[0]["seq"] + n))
        assert all(len(s["ranges"]) == 360 * 4 for s in seen)
        by_seq = {}
        while len(by_seq) < n:
            cmd = take(arbiter_cmds, timeout=5)
            assert cmd is not None, f"the arbiter sent {len(by_seq)} commands for {n} scans"
            by_seq[cmd["seq"]] = cmd
        expected = [(by_seq[s["seq"]]["v"], by_seq[s["seq"]]["w"]) for s in seen]
        twists = [TS.deserialize_cdr(payload, "geometry_msgs/msg/Twist") for payload, _ in got]
        assert [(tw.linear.x, tw.angular.z) for tw in twists] == expected
        assert all(abs(v) <= 0.22 and abs(w) <= 2.84 for v, w in expected)
        # rmw_zenoh's attachment on each: consecutive sequence numbers, one 16-byte GID.
        atts = [att for _, att in got]
        assert all(a is not None and len(a) == 33 and a[16] == 16 for a in atts)
        seqs = [int.from_bytes(a[:8], "little", signed=True) for a in atts]
        assert seqs == list(range(seqs[0], seqs[0] + n))
        assert len({a[17:] for a in atts}) == 1
    finally:
        peer.close()
    for svc in (*services, bridge):
        assert svc.stop() == 0, svc.output()


GARBAGE = [b"", b"\x00", b"\x00\x01\x00\x00", b"\x00\x01\x00\x00" + b"\xff" * 11, b"not cdr at all",
           bytes(range(200)), msgpack.packb({"seq": 1})]


def test_garbage_cdr_is_rejected_counted_and_the_bridge_stays_up(bus, robot, start_service):
    bridge = start_bridge(start_service, bus, robot)
    scans = bus.listen(f"nav/{robot}/scan")
    odoms = bus.listen(f"nav/{robot}/odom")
    peer = RobotPeer(bus.endpoint)
    try:
        assert peer.bridge_tokens(), bridge.output()
        for g in GARBAGE:
            peer.put_scan(g)
            peer.put_odom(g)
        peer.put_scan(laser_scan_cdr(np.ones(360, dtype=np.float32), 1.0, angle_increment=0.0))
        peer.put_scan(laser_scan_cdr(np.ones(360, dtype=np.float32), 1.0, range_min=5.0, range_max=3.5))
        peer.put_odom(odometry_cdr(math.nan, 0.0, 0.0, 0.0, 0.0, 1.0))
        time.sleep(1.0)
        st = bus.query(f"nav/{robot}/ros2/status")
        assert st is not None and bridge.proc.poll() is None, bridge.output()
        assert st["rejected"] == 2 * len(GARBAGE) + 3 and st["scans"] == 0 and st["odoms"] == 0, st
        assert take(scans, timeout=0.5) is None
        # Still bridging, and the rejects used no seq; and a scan without an attachment is fine.
        peer.put_odom(odometry_cdr(1.0, 2.0, math.pi / 2, 0.1, 0.2, 5.0))
        time.sleep(0.3)
        peer.put_scan(laser_scan_cdr(np.full(360, 2.0, dtype=np.float32), 5.5), attach=False)
        scan = take(scans, timeout=5)
        odom = take(odoms, timeout=5)
        assert scan is not None and scan["seq"] == 0 and scan["stamp"] == 5.5, bridge.output()
        assert odom is not None and odom["seq"] == 0 and (odom["x"], odom["y"], odom["v"], odom["w"]) == (1.0, 2.0, 0.1, 0.2)
        assert odom["yaw"] == pytest.approx(math.pi / 2)
    finally:
        peer.close()
    assert bridge.stop() == 0


def test_nothing_goes_out_when_the_arbiter_is_silent_late_or_answers_a_seq_not_sent(bus, robot, start_service):
    bridge = start_bridge(start_service, bus, robot)     # --max-age 0.25 by default
    scans = bus.listen(f"nav/{robot}/scan")
    peer = RobotPeer(bus.endpoint)
    try:
        assert peer.bridge_tokens(), bridge.output()
        peer.put_scan(laser_scan_cdr(np.full(360, 2.0, dtype=np.float32), 10.0))
        first = take(scans, timeout=5)
        assert first is not None and first["seq"] == 0
        time.sleep(1.0)                                  # the arbiter is silent ...
        assert peer.take_commands(1, timeout=0.5) == []
        bus.put(f"nav/{robot}/cmd_vel", command(0, 10.0))   # ... then 1 s late: stale
        peer.put_scan(laser_scan_cdr(np.full(360, 2.0, dtype=np.float32), 10.2))
        second = take(scans, timeout=5)
        assert second is not None and second["seq"] == 1
        bus.put(f"nav/{robot}/cmd_vel", command(1, 10.2, v=0.12, w=-0.5))   # in time
        bus.put(f"nav/{robot}/cmd_vel", command(1, 10.2, v=0.2, w=0.0))     # answered already
        bus.put(f"nav/{robot}/cmd_vel", command(42, 10.2))                 # never sent
        got = peer.take_commands(3, timeout=2.0)
        assert len(got) == 1, got
        twist = TS.deserialize_cdr(got[0][0], "geometry_msgs/msg/Twist")
        assert (twist.linear.x, twist.angular.z) == (0.12, -0.5)
        st = bus.query(f"nav/{robot}/ros2/status")
        assert (st["stale"], st["unmatched"], st["commands_sent"]) == (1, 2, 1), st
    finally:
        peer.close()
    assert bridge.stop() == 0


def quaternion_yaw(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def test_the_odom_of_each_scan_is_the_robots_odometry_of_that_tick_whichever_came_first(
        bus, robot, start_service, tmp_path):
    """A robot publishes each tick's LaserScan and Odometry (same stamp) and two Odometry in
    between (15 Hz odometry, 5 Hz LiDAR); the Odometry of a tick comes before its scan, just
    after it, or a tick's wait after it. The recording's nav/<r>/odom of each seq must be the
    pose of the ROS 2 Odometry stamped like that seq's scan, decoded here from the
    recording's CDR."""
    recorder = start_service("recorder", "--out", str(tmp_path / "rec"), "--keys", f"nav/{robot}/**",
                             "--keys", "0/**")
    bridge = start_service("ros2", "--odom-wait", "5")     # generous: the machine is shared
    for svc in (recorder, bridge):
        assert bus.alive(f"nav/{robot}/alive/{svc.name}", timeout=60), svc.output()
    peer = RobotPeer(bus.endpoint)
    ticks, t0 = 24, 2000.0
    try:
        assert peer.bridge_tokens(), bridge.output()

        def odometry(t: float) -> None:
            d = t - t0
            peer.put_odom(odometry_cdr(0.5 + 0.1 * d, -0.2 * d, 0.3 + 0.05 * d, 0.1 + d, -0.3 * d, t))

        for k in range(ticks):
            t = t0 + k / HZ
            scan = laser_scan_cdr(lds02_ranges(1.5), t)
            if k % 3 == 0:
                odometry(t)
                peer.put_scan(scan)
            else:
                peer.put_scan(scan)
                if k % 3 == 2:
                    time.sleep(0.5 / HZ)     # its odometry comes well after the scan
                odometry(t)
            for j in (1, 2):
                time.sleep(1 / (3 * HZ))
                odometry(t + j / (3 * HZ))
        time.sleep(0.5)
        st = bus.query(f"nav/{robot}/ros2/status")
        assert st is not None and st["scans"] == ticks and st["odoms"] == 3 * ticks, st
    finally:
        peer.close()
    assert bridge.stop() == 0 and recorder.stop() == 0

    [path] = (tmp_path / "rec").glob("*.mcap")
    scans, odoms, ros_odoms = {}, {}, {}
    with open(path, "rb") as f:
        for _, channel, message in make_reader(f).iter_messages(log_time_order=False):
            if channel.topic == f"nav/{robot}/scan":
                msg = msgpack.unpackb(message.data)
                scans[msg["seq"]] = msg["stamp"]
            elif channel.topic == f"nav/{robot}/odom":
                msg = msgpack.unpackb(message.data)
                assert msg["seq"] not in odoms, "one odom per scan"
                odoms[msg["seq"]] = msg
            elif channel.topic.startswith("0/odom/"):
                ros = TS.deserialize_cdr(message.data, "nav_msgs/msg/Odometry")
                p, tw = ros.pose.pose, ros.twist.twist
                ros_odoms[round(ros.header.stamp.sec + ros.header.stamp.nanosec * 1e-9, 6)] = (
                    p.position.x, p.position.y, quaternion_yaw(p.orientation), tw.linear.x, tw.angular.z)
    assert len(scans) == ticks and sorted(odoms) == sorted(scans) and len(ros_odoms) == 3 * ticks
    for seq, stamp in scans.items():
        o = odoms[seq]
        assert o["stamp"] == stamp
        assert (o["x"], o["y"], o["yaw"], o["v"], o["w"]) == pytest.approx(ros_odoms[round(stamp, 6)]), seq


def test_tokens_domain_topics_and_twist_stamped(bus, robot, start_service):
    bridge = start_bridge(start_service, bus, robot, "--domain", "7", "--cmd-type", "TwistStamped")
    scans = bus.listen(f"nav/{robot}/scan")
    peer = RobotPeer(bus.endpoint, domain=7, cmd_type="geometry_msgs/msg/TwistStamped")
    try:
        tokens = sorted(peer.bridge_tokens())
        assert len(tokens) == 4, tokens
        zid = tokens[0].split("/")[2]
        assert re.fullmatch(r"[0-9a-f]+", zid) and all(t.split("/")[2] == zid for t in tokens)
        head = f"@ros2_lv/7/{zid}/0"
        assert tokens == sorted([
            f"{head}/0/NN/%/%/wary_bridge",
            f"{head}/1/MS/%/%/wary_bridge/%scan/sensor_msgs::msg::dds_::LaserScan_/"
            f"{HASHES['sensor_msgs/msg/LaserScan']}/2::,5:,:,:,,",
            f"{head}/2/MS/%/%/wary_bridge/%odom/nav_msgs::msg::dds_::Odometry_/"
            f"{HASHES['nav_msgs/msg/Odometry']}/::,10:,:,:,,",
            f"{head}/3/MP/%/%/wary_bridge/%cmd_vel/geometry_msgs::msg::dds_::TwistStamped_/"
            f"{HASHES['geometry_msgs/msg/TwistStamped']}/::,10:,:,:,,"])
        peer.put_scan(laser_scan_cdr(np.full(360, 2.0, dtype=np.float32), 1700000000.5))
        scan = take(scans, timeout=5)
        assert scan is not None, bridge.output()
        bus.put(f"nav/{robot}/cmd_vel", command(scan["seq"], scan["stamp"], v=0.05, w=0.1))
        got = peer.take_commands(1, timeout=3)
        assert len(got) == 1
        stamped = TS.deserialize_cdr(got[0][0], "geometry_msgs/msg/TwistStamped")
        assert (stamped.header.stamp.sec, stamped.header.stamp.nanosec) == (1700000000, 500000000)
        assert (stamped.twist.linear.x, stamped.twist.angular.z) == (0.05, 0.1)
    finally:
        peer.close()
    assert bridge.stop() == 0
    # Its tokens go with it: the ROS 2 graph no longer lists the bridge.
    time.sleep(0.5)
    left = [str(r.ok.key_expr) for r in bus.session.liveliness().get("@ros2_lv/**", timeout=1.0) if r.ok]
    assert left == []


def test_bad_options_are_one_line_errors():
    for args, word in ((["--cmd-type", "Twisty"], "--cmd-type"), (["--domain", "300"], "--domain"),
                       (["--scan-topic", "scan"], "--scan-topic"), (["--max-age", "0"], "--max-age"),
                       (["--odom-wait", "nan"], "--odom-wait")):
        p = subprocess.run([sys.executable, "-m", "services.ros2", *args], capture_output=True, text=True,
                           timeout=60, cwd=ROOT)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and word in lines[0], p.stderr
