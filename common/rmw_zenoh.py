"""rmw_zenoh's wire format, as far as wary needs it: pure functions, no Zenoh session.

A ROS 2 graph on rmw_zenoh is a Zenoh network. What a ROS 2 node sees of another comes from
three things, each formed here exactly as rmw_zenoh_cpp forms them (ros2/rmw_zenoh,
rmw_zenoh_cpp/src/detail/liveliness_utils.cpp, attachment_helpers.cpp, qos.cpp,
type_support_common.cpp):

- the data key of a topic, `<domain>/<topic without its outer slashes>/<DDS type name>/<type
  hash>`, e.g. `0/scan/sensor_msgs::msg::dds_::LaserScan_/RIHS01_64c1...`: a publisher puts
  CDR on it and a subscription subscribes to it, so both ends must agree on every segment;
- a liveliness token per entity, `@ros2_lv/<domain>/<zid>/<node id>/<entity id>/<NN|MP|MS>/
  <enclave>/<namespace>/<node>[/<topic>/<DDS type>/<type hash>/<QoS>]` with every '/' inside
  a segment written '%': `ros2 node list` and `ros2 topic list` are built from these;
- an attachment on every sample: the publisher's sequence number and source timestamp
  (int64 each) and its 16-byte GID, in Zenoh's own serialization (the GID a sequence of 16
  u8, so its length 16 comes first as a varint): 33 bytes.

Type hashes are REP 2011's RIHS01, computed from the type description by `rosbags` (its
Jazzy type store) rather than written out here: tests/test_ros2.py holds them against the
values ROS 2 itself reports.
"""
from __future__ import annotations

import re
import struct
from dataclasses import dataclass
from functools import lru_cache

import xxhash

ADMIN_SPACE = "@ros2_lv"
NODE, PUBLISHER, SUBSCRIPTION = "NN", "MP", "MS"
GID_BYTES = 16

# rmw's QoS enums (rmw/types.h) and rmw_zenoh's defaults (qos.cpp: reliable, volatile,
# keep last 42, durations infinite; durability was transient local in its mid-2024 sources),
# against which a token's QoS segment leaves a field empty.
RELIABLE, BEST_EFFORT = 1, 2
VOLATILE = 2                         # (transient local is 1)
KEEP_LAST = 1
LIVELINESS_AUTOMATIC = 1
INFINITE = (9223372036, 854775807)   # RMW_DURATION_INFINITE as (sec, nsec)


@dataclass(frozen=True)
class Qos:
    reliability: int = RELIABLE
    durability: int = VOLATILE
    history: int = KEEP_LAST
    depth: int = 42
    deadline: tuple[int, int] = INFINITE
    lifespan: tuple[int, int] = INFINITE
    liveliness: int = LIVELINESS_AUTOMATIC
    lease: tuple[int, int] = INFINITE


RMW_ZENOH_DEFAULT = Qos()
# What a ROS 2 driver uses: sensor data is best effort (rclcpp's SensorDataQoS, depth 5),
# commands and odometry reliable; all volatile (rclcpp's default depth 10).
SENSOR_QOS = Qos(reliability=BEST_EFFORT, durability=VOLATILE, depth=5)
DEFAULT_QOS = Qos(reliability=RELIABLE, durability=VOLATILE, depth=10)


@lru_cache(maxsize=None)
def typestore():
    """rosbags' Jazzy type store, built on first use: the recorder takes this module's key
    rules for every run and needs the store (0.2 CPU s to build) only for a ROS 2 key."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def dds_type_name(ros_type: str) -> str:
    """`sensor_msgs/msg/LaserScan` -> `sensor_msgs::msg::dds_::LaserScan_`, the name
    rmw_zenoh puts in keys (type_support_common.cpp's _create_type_name)."""
    package, kind, name = ros_type.split("/")
    return f"{package}::{kind}::dds_::{name}_"


@lru_cache(maxsize=None)
def type_hash(ros_type: str) -> str:
    """REP 2011's `RIHS01_<sha256 of the type description>`."""
    return typestore().hash_rihs01(ros_type)


def topic_key(domain: int, topic: str, ros_type: str) -> str:
    return f"{domain}/{topic.strip('/')}/{dds_type_name(ros_type)}/{type_hash(ros_type)}"


def mangle(name: str) -> str:
    return name.replace("/", "%")


def qos_segment(qos: Qos) -> str:
    """The token's QoS segment: `rel:dur:hist,depth:dl_s,dl_ns:ls_s,ls_ns:live,lease_s,lease_ns`
    with each field that equals rmw_zenoh's default left empty (qos_to_keyexpr)."""
    d = RMW_ZENOH_DEFAULT

    def f(value, default) -> str:
        return "" if value == default else str(value)

    return (f"{f(qos.reliability, d.reliability)}:{f(qos.durability, d.durability)}:"
            f"{f(qos.history, d.history)},{f(qos.depth, d.depth)}:"
            f"{f(qos.deadline[0], d.deadline[0])},{f(qos.deadline[1], d.deadline[1])}:"
            f"{f(qos.lifespan[0], d.lifespan[0])},{f(qos.lifespan[1], d.lifespan[1])}:"
            f"{f(qos.liveliness, d.liveliness)},{f(qos.lease[0], d.lease[0])},{f(qos.lease[1], d.lease[1])}")


@dataclass(frozen=True)
class NodeName:
    domain: int
    zid: str            # the session's id as Zenoh writes it (str(ZenohId), zenoh::Id::to_string)
    node_id: int
    name: str
    namespace: str = "/"
    enclave: str = "/"


def token(node: NodeName, entity: str, entity_id: int, topic: str | None = None,
          ros_type: str | None = None, qos: Qos | None = None) -> str:
    """The liveliness token of the node itself (entity NN) or of one of its publishers (MP)
    or subscriptions (MS)."""
    parts = [ADMIN_SPACE, str(node.domain), node.zid, str(node.node_id), str(entity_id), entity,
             mangle(node.enclave), mangle(node.namespace), mangle(node.name)]
    if entity != NODE:
        parts += [mangle(topic), mangle(dds_type_name(ros_type)), mangle(type_hash(ros_type)),
                  qos_segment(qos)]
    return "/".join(parts)


def gid(liveliness_token: str) -> bytes:
    """An entity's GID: XXH3-128 of its token, low 64 bits then high, each little-endian."""
    return xxhash.xxh3_128_intdigest(liveliness_token.encode()).to_bytes(GID_BYTES, "little")


def attachment(sequence_number: int, source_timestamp_ns: int, source_gid: bytes) -> bytes:
    return struct.pack("<qqB", sequence_number, source_timestamp_ns, GID_BYTES) + source_gid



# `<pkg>::<msg|srv|action>::dds_::<Name>_`, the DDS name in a data key's next-to-last segment.
_DDS_NAME = re.compile(r"(\w+)::(msg|srv|action)::dds_::(\w+)_")


def ros_type_of(key: str) -> str | None:
    """The ROS type of an rmw_zenoh data key (`0/scan/sensor_msgs::msg::dds_::LaserScan_/
    RIHS01_...` -> `sensor_msgs/msg/LaserScan`), None for any other key."""
    parts = key.split("/")
    if len(parts) < 4 or not parts[0].isdigit():
        return None
    m = _DDS_NAME.fullmatch(parts[-2])
    return f"{m.group(1)}/{m.group(2)}/{m.group(3)}" if m else None


def message_definition(ros_type: str) -> str | None:
    """The ros2msg text of a type (its fields, then each type it uses), as rosbag2 stores it
    in an MCAP schema; None for a type the Jazzy type store does not know."""
    if ros_type not in typestore().types:
        return None
    return typestore().generate_msgdef(ros_type, ros_version=2)[0]
