"""services/ros2's pure parts: rmw_zenoh's key expressions, tokens and attachments, REP 2011
type hashes and CDR (the LaserScan resampling: test_scan_pairing.py). Expected values are ROS 2's and rmw_zenoh's
(see ros2_peer.py for where each hash comes from), written out as literals."""
import math
import struct

import numpy as np
import pytest
from ros2_peer import HASHES, laser_scan_cdr, odometry_cdr
from rosbags.typesys import Stores, get_typestore

from common import rmw_zenoh as rmw
from common.messages import MessageError
from services.ros2 import convert

TS = get_typestore(Stores.ROS2_JAZZY)


@pytest.mark.parametrize("ros_type", sorted(HASHES))
def test_type_hashes_are_the_ones_ros2_reports(ros_type):
    assert rmw.type_hash(ros_type) == HASHES[ros_type]


def test_the_four_bridged_types_have_their_ros2_hashes_written_out():
    # The same literals again, in full, so a change in ros2_peer.py cannot hide a wrong hash.
    assert rmw.type_hash("sensor_msgs/msg/LaserScan") == \
        "RIHS01_64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828"
    assert rmw.type_hash("nav_msgs/msg/Odometry") == \
        "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"
    assert rmw.type_hash("geometry_msgs/msg/Twist") == \
        "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"
    assert rmw.type_hash("geometry_msgs/msg/TwistStamped") == \
        "RIHS01_5f0fcd4f81d5d06ad9b4c4c63e3ea51b82d6ae4d0558f1d475229b1121db6f64"


def test_data_keys_as_rmw_zenoh_forms_them():
    assert rmw.topic_key(0, "/scan", "sensor_msgs/msg/LaserScan") == \
        "0/scan/sensor_msgs::msg::dds_::LaserScan_/RIHS01_64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828"
    # Inner slashes stay (the key has more segments); the outer ones go; the domain leads.
    assert rmw.topic_key(3, "/tb3_1/cmd_vel", "geometry_msgs/msg/Twist") == \
        "3/tb3_1/cmd_vel/geometry_msgs::msg::dds_::Twist_/RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a"


def test_qos_segment_leaves_rmw_zenohs_defaults_empty():
    # rmw_zenoh's default (qos.cpp): reliable, volatile, keep last 42, durations infinite.
    assert rmw.qos_segment(rmw.Qos()) == "::,:,:,:,,"
    assert rmw.qos_segment(rmw.Qos(reliability=2, depth=5)) == "2::,5:,:,:,,"
    assert rmw.qos_segment(rmw.Qos(durability=1, depth=10, deadline=(1, 500))) == ":1:,10:1,500:,:,,"


def test_liveliness_tokens():
    node = rmw.NodeName(domain=0, zid="abc123", node_id=0, name="wary_bridge")
    assert rmw.token(node, rmw.NODE, 0) == "@ros2_lv/0/abc123/0/0/NN/%/%/wary_bridge"
    assert rmw.token(node, rmw.SUBSCRIPTION, 1, "/scan", "sensor_msgs/msg/LaserScan",
                     rmw.Qos(reliability=2, depth=5)) == (
        "@ros2_lv/0/abc123/0/1/MS/%/%/wary_bridge/%scan/sensor_msgs::msg::dds_::LaserScan_/"
        "RIHS01_64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828/2::,5:,:,:,,")
    ns = rmw.NodeName(domain=7, zid="abc123", node_id=4, name="bridge", namespace="/tb3_1")
    assert rmw.token(ns, rmw.PUBLISHER, 5, "/tb3_1/cmd_vel", "geometry_msgs/msg/Twist", rmw.Qos(depth=10)) == (
        "@ros2_lv/7/abc123/4/5/MP/%/%tb3_1/bridge/%tb3_1%cmd_vel/geometry_msgs::msg::dds_::Twist_/"
        "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a/::,10:,:,:,,")


def test_attachment_is_rmw_zenohs_33_bytes():
    gid = bytes(range(16))
    raw = rmw.attachment(5, 7, gid)
    assert raw.hex() == "0500000000000000" "0700000000000000" "10" "000102030405060708090a0b0c0d0e0f"


def test_gid_is_xxh3_128_of_the_token_low_half_first():
    # XXH3-128 of the empty input is 99aa06d3014798d8 6001c324468d497f (xxHash's reference
    # value, `xxhsum -H2` of an empty file); rmw_zenoh copies low64 then high64, each as the
    # machine (little-endian) stores it.
    assert rmw.gid("").hex() == "7f498d4624c30160" "d8984701d306aa99"
    gid = rmw.gid("@ros2_lv/0/abc123/0/0/NN/%/%/wary_bridge")
    assert len(gid) == 16 and gid != rmw.gid("@ros2_lv/0/abc123/0/0/NN/%/%/another")


def test_laser_scan_cdr_becomes_a_contract_scan():
    payload = laser_scan_cdr(np.full(230, 2.0, dtype=np.float32), t=12.25, range_min=0.16, range_max=8.0)
    msg = convert.decode(payload, convert.LASER_SCAN, "k")
    convert.check_scan(msg, "k")
    scan = convert.contract_scan(msg, 7)
    assert scan["seq"] == 7 and scan["stamp"] == pytest.approx(12.25)
    assert scan["angle_min"] == 0.0 and scan["angle_increment"] == pytest.approx(2 * math.pi / 360)
    assert scan["range_min"] == pytest.approx(0.16) and scan["range_max"] == 8.0
    assert np.all(np.frombuffer(scan["ranges"], "<f4") == 2.0) and len(scan["ranges"]) == 1440


@pytest.mark.parametrize("payload", [b"", b"\x00\x01\x00\x00", b"\x00\x01\x00\x00" + b"\xff" * 7,
                                     b"not cdr at all", bytes(range(256))])
def test_malformed_cdr_is_a_message_error(payload):
    with pytest.raises(MessageError, match="not CDR of sensor_msgs/msg/LaserScan"):
        convert.decode(payload, convert.LASER_SCAN, "0/scan")


@pytest.mark.parametrize("fields, problem", [
    (dict(angle_increment=0.0), "angle_increment"), (dict(angle_increment=math.nan), "angle_increment"),
    (dict(range_min=4.0, range_max=3.5), "range_min"), (dict(angle_min=math.inf), "angle_min")])
def test_a_laser_scan_the_contract_cannot_carry_is_rejected(fields, problem):
    kwargs = dict(ranges=np.ones(360, dtype=np.float32), t=1.0)
    kwargs.update({k: v for k, v in fields.items() if k in ("angle_min", "angle_increment", "range_min", "range_max")})
    msg = convert.decode(laser_scan_cdr(**kwargs), convert.LASER_SCAN, "k")
    with pytest.raises(MessageError, match=problem):
        convert.check_scan(msg, "k")


def test_an_empty_laser_scan_is_rejected():
    msg = convert.decode(laser_scan_cdr(np.zeros(0, dtype=np.float32), t=1.0, angle_increment=0.1),
                         convert.LASER_SCAN, "k")
    with pytest.raises(MessageError, match="0 beams"):
        convert.check_scan(msg, "k")


def test_odometry_becomes_a_contract_odom():
    msg = convert.decode(odometry_cdr(1.5, -2.0, 0.75, 0.2, -0.4, t=3.0), convert.ODOMETRY, "k")
    pose = convert.pose_of(msg, "k")
    assert (pose.x, pose.y, pose.v, pose.w) == (1.5, -2.0, 0.2, -0.4) and pose.yaw == pytest.approx(0.75)
    odom = convert.contract_odom(pose, 4, 3.0)
    # A real robot has no ground-truth clearance: the sim's "nothing in reach" (10 m), flagged.
    assert odom["seq"] == 4 and odom["clearance"] == 10.0 and odom["clearance_known"] is False


def test_commands_encode_as_twist_and_twist_stamped():
    twist = TS.deserialize_cdr(convert.twist_cdr(0.15, -1.25, convert.TWIST, 0.0), "geometry_msgs/msg/Twist")
    assert (twist.linear.x, twist.linear.y, twist.linear.z) == (0.15, 0.0, 0.0)
    assert (twist.angular.x, twist.angular.y, twist.angular.z) == (0.0, 0.0, -1.25)
    stamped = TS.deserialize_cdr(convert.twist_cdr(0.1, 0.5, convert.TWIST_STAMPED, 1700000000.25),
                                 "geometry_msgs/msg/TwistStamped")
    assert (stamped.header.stamp.sec, stamped.header.stamp.nanosec) == (1700000000, 250000000)
    assert stamped.header.frame_id == "base_footprint" and stamped.twist.angular.z == 0.5
    # CDR little-endian encapsulation header, then the six doubles of Twist: 4 + 48 bytes.
    raw = convert.twist_cdr(0.15, -1.25, convert.TWIST, 0.0)
    assert raw[:4] == b"\x00\x01\x00\x00" and len(raw) == 52
    assert struct.unpack_from("<6d", raw, 4) == (0.15, 0.0, 0.0, 0.0, 0.0, -1.25)
