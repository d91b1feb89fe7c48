"""common.messages: every contract message encodes, decodes, and rejects with a clear error."""
import math

import msgpack
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from common import messages as m


def scan_msg(n=360, **over):
    msg = {"seq": 1, "stamp": 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / n,
           "range_min": 0.12, "range_max": 3.5, "ranges": m.pack_ranges(np.full(n, 1.0))}
    msg.update(over)
    return msg


def test_scan_round_trip_keeps_beams_and_unknown_fields():
    raw = m.SCAN.encode(scan_msg(extra="kept"))
    back = m.SCAN.decode(raw, "nav/r/scan")
    assert back["extra"] == "kept"
    assert m.scan_ranges(back).shape == (360,)
    assert np.all(m.scan_ranges(back) == 1.0)


@pytest.mark.parametrize("payload, field, problem", [
    (b"\xc1", None, "not msgpack"),
    (msgpack.packb([1, 2]), None, "not a map"),
    (msgpack.packb({"seq": 1}), "stamp", "missing"),
    (msgpack.packb({**scan_msg(), "seq": "x"}), "seq", "expected int"),
    (msgpack.packb({**scan_msg(), "seq": True}), "seq", "expected int"),
    (msgpack.packb({**scan_msg(), "seq": -1}), "seq", "below"),
    (msgpack.packb({**scan_msg(), "stamp": math.nan}), "stamp", "non-finite"),
    (msgpack.packb({**scan_msg(), "ranges": b"abc"}), "ranges", "whole number"),
    (msgpack.packb({**scan_msg(), "ranges": b""}), "ranges", "whole number"),
    (msgpack.packb({**scan_msg(), "range_min": 4.0}), "range_min", "range_min < range_max"),
    (msgpack.packb({**scan_msg(), "angle_increment": 0.0}), "angle_increment", "zero"),
])
def test_scan_rejections_name_key_field_and_problem(payload, field, problem):
    with pytest.raises(m.MessageError) as err:
        m.SCAN.decode(payload, "nav/r/scan")
    assert err.value.key == "nav/r/scan"
    assert err.value.field == field
    assert problem in str(err.value)


def test_policy_u_may_be_nil_but_not_nan():
    msg = {"seq": 0, "stamp": 0.0, "v": 0.1, "w": 0.0, "sigma_v": 0.0, "sigma_w": 0.0, "u": None,
           "samples": 1, "model": "x", "infer_ms": 0.1}
    assert m.POLICY.decode(m.POLICY.encode(msg))["u"] is None
    with pytest.raises(m.MessageError, match="'u'"):
        m.POLICY.encode({**msg, "u": math.nan})


def test_levels_and_reasons_are_closed_sets():
    risk = {"seq": 0, "stamp": 0.0, "risk": 0.5, "level": "medium", "min_range": math.inf,
            "bearing": 0.0, "profile": "paper"}
    assert m.RISK.decode(m.RISK.encode(risk))["min_range"] == math.inf   # no return at all
    with pytest.raises(m.MessageError, match="not one of"):
        m.RISK.encode({**risk, "level": "extreme"})


def test_encode_turns_numpy_scalars_into_numbers_and_refuses_arrays():
    msg = {"seq": np.int64(3), "stamp": np.float32(0.5), "v": np.float64(0.1), "w": 0.0}
    assert m.EXPERT.decode(m.EXPERT.encode(msg))["seq"] == 3
    with pytest.raises(TypeError, match="tobytes"):
        m.EXPERT.encode({**msg, "v": np.zeros(2)})


def test_message_for_key():
    assert m.message_for_key("nav/tb3/cmd_vel") is m.CMD_VEL
    assert m.message_for_key("nav/model") is m.MODEL
    assert m.message_for_key("nav/tb3/sim/status") is None


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=2000))
def test_arbitrary_bytes_decode_or_raise_message_error(raw):
    for message in m.BY_TOPIC.values():
        try:
            message.decode(raw, "nav/r/x")
        except m.MessageError:
            pass


values = st.one_of(st.none(), st.booleans(), st.integers(-2**63, 2**64 - 1), st.floats(),
                   st.text(max_size=5), st.binary(max_size=16))


@settings(max_examples=300, deadline=None)
@given(st.dictionaries(st.sampled_from(["seq", "stamp", "v", "w", "u", "ranges", "level", "x"]), values))
def test_maps_of_wrong_types_decode_or_raise_message_error(d):
    raw = msgpack.packb(d)
    for message in m.BY_TOPIC.values():
        try:
            message.decode(raw, "nav/r/x")
        except m.MessageError:
            pass


def test_decode_contract_by_key():
    raw = m.EXPERT.encode({"seq": 1, "stamp": 0.2, "v": 0.1, "w": 0.0})
    assert m.decode_contract("nav/r/expert", raw)["v"] == 0.1
    assert m.decode_contract("nav/r/sim/status", raw) is None
    with pytest.raises(m.MessageError, match="nav/r/scan"):
        m.decode_contract("nav/r/scan", raw)
