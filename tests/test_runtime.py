"""common.runtime's inbox and common.bus's configuration, without a network."""
import json
import threading
import time

import pytest

from common.bus import LOOPBACK_LISTEN, endpoints, zenoh_config
from common.runtime import Inbox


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
