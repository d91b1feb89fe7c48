"""common.runtime's inbox and declared inputs and outputs, and common.bus's configuration."""
import json
import threading
import time

import msgpack
import pytest
import zenoh

from common.bus import LOOPBACK_LISTEN, endpoints, zenoh_config
from common.messages import RISK, SCAN, MessageError
from common.runtime import FIFO, Inbox, Input, Node, Output, ServiceRuntime


def test_inbox_delivers_in_arrival_order_across_inputs():
    box = Inbox()
    box.add_input("a", 10, "drop_oldest")
    box.add_input("b", 10, "drop_oldest")
    for i, name in enumerate("abba"):
        box.put(name, name, bytes([i]))
    assert [box.get(0).payload for _ in range(4)] == [b"\x00", b"\x01", b"\x02", b"\x03"]
    assert box.get(0.01) is None


def test_ring_input_drops_oldest_and_counts():
    box = Inbox()
    box.add_input("scan", 3, "drop_oldest")
    for i in range(5):
        box.put("scan", "k", bytes([i]))
    assert box.dropped == 2
    assert [box.get(0).payload for _ in range(3)] == [b"\x02", b"\x03", b"\x04"]


def test_fifo_input_blocks_the_producer_instead_of_dropping():
    box = Inbox()
    box.add_input("rec", 2, "block")
    box.put("rec", "k", b"0")
    box.put("rec", "k", b"1")
    done = threading.Event()
    producer = threading.Thread(target=lambda: (box.put("rec", "k", b"2"), done.set()))
    producer.start()
    assert not done.wait(0.3)            # full: the third put waits for room
    assert box.get(0).payload == b"0"
    assert done.wait(5)
    assert [box.get(0).payload for _ in range(2)] == [b"1", b"2"]
    assert box.dropped == 0


def test_close_wakes_a_waiting_worker():
    box = Inbox()
    box.add_input("a", 1, "drop_oldest")
    threading.Timer(0.2, box.close).start()
    t = time.monotonic()
    assert box.get(None) is None
    assert time.monotonic() - t < 5


def test_unknown_overflow_policy_is_refused():
    with pytest.raises(ValueError, match="overflow"):
        Inbox().add_input("a", 1, "drop_newest")


def test_endpoints_from_options_or_environment(monkeypatch):
    monkeypatch.setenv("NAV_CONNECT", "tcp/127.0.0.1:1, unixsock-stream/x")
    assert endpoints(None, "NAV_CONNECT") == ["tcp/127.0.0.1:1", "unixsock-stream/x"]
    assert endpoints(["tcp/a:1,tcp/b:2", "tcp/c:3"], "NAV_CONNECT") == ["tcp/a:1", "tcp/b:2", "tcp/c:3"]


def test_config_is_peer_without_multicast_and_listens_on_loopback_by_default():
    conf = zenoh_config(["tcp/127.0.0.1:7447"], [], scout=False)
    assert json.loads(conf.get_json("mode")) == "peer"
    assert json.loads(conf.get_json("listen/endpoints")) == [LOOPBACK_LISTEN]
    assert json.loads(conf.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7447"]
    assert json.loads(conf.get_json("scouting/multicast/enabled")) is False
    assert json.loads(zenoh_config([], ["tcp/127.0.0.1:9"], scout=True).get_json("scouting/multicast/enabled"))


def _peer(endpoint: str) -> zenoh.Session:
    return zenoh.open(zenoh_config([endpoint], []))


SCAN_OK = {"seq": 3, "stamp": 0.6, "angle_min": 0.0, "angle_increment": 0.1, "range_min": 0.12,
           "range_max": 3.5, "ranges": b"\x00\x00\x80\x3f" * 4}


def test_declared_inputs_reach_the_worker_decoded_and_malformed_ones_are_rejected(bus):
    node = Node("probe", inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=16),
                                 "raw": Input("nav/{robot}/raw", None, capacity=4, overflow=FIFO)},
                outputs={"risk": Output("nav/{robot}/risk", RISK)})
    with _peer(bus.endpoint) as session, ServiceRuntime(node, "r1", session) as rt:
        assert bus_linked(bus, "nav/r1/scan") and bus_linked(bus, "nav/r1/raw")
        for payload in (b"\xc1", msgpack.packb({"seq": 1}), msgpack.packb(SCAN_OK)):
            bus.put("nav/r1/scan", payload)
        bus.put("nav/r1/raw", b"\xc1")
        got = {s.input: s for s in (rt.next_sample(2.0), rt.next_sample(2.0)) if s is not None}
        assert set(got) == {"scan", "raw"}
        assert got["scan"].msg["seq"] == 3 and got["scan"].msg["ranges"] == SCAN_OK["ranges"]
        assert got["raw"].msg is None and got["raw"].payload == b"\xc1"   # a raw input is kept as it came
        st = rt.status()
        assert (st["received"], st["rejected"]) == (4, 2)


def test_publishers_exist_only_for_declared_outputs_and_refuse_what_breaks_the_contract(bus):
    node = Node("probe", outputs={"risk": Output("nav/{robot}/risk", RISK)})
    with _peer(bus.endpoint) as session, ServiceRuntime(node, "r2", session) as rt:
        risk = rt.publisher("risk")
        assert risk.key == "nav/r2/risk" and rt.publisher("risk", "r9").key == "nav/r9/risk"
        with pytest.raises(KeyError):
            rt.publisher("cmd_vel")
        with pytest.raises(MessageError):
            risk.put({"seq": 1, "stamp": 0.2, "risk": 0.5, "level": "severe", "min_range": 1.0,
                      "bearing": 0.0, "profile": "paper"})
        assert rt.published == 0


def test_a_node_picks_among_its_declared_inputs_by_name():
    node = Node("sim", inputs={"cmd_vel": Input("nav/{robot}/cmd_vel", None, 16),
                               "expert": Input("nav/{robot}/expert", None, 16)})
    assert list(node.only("expert").inputs) == ["expert"]
    assert node.with_key("expert", "nav/a/expert").inputs["expert"].key == "nav/a/expert"
    with pytest.raises(KeyError, match="no input joystick"):
        node.only("joystick")


def bus_linked(bus, key: str, timeout: float = 5.0) -> bool:
    """True once the test bus's publisher on `key` matches the runtime's subscriber."""
    pub = bus._pubs.setdefault(key, bus.session.declare_publisher(
        key, congestion_control=zenoh.CongestionControl.BLOCK))
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if pub.matching_status.matching:
            return True
        time.sleep(0.02)
    return False
