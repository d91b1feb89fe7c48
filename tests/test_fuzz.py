"""Property-based fuzzing of every decode path: each input is decoded or rejected with a
MessageError (or the service's own error type), never a crash or a hang.

tests/test_messages.py already fuzzes `Message.decode` with arbitrary bytes and maps of
wrong types; this file adds NaN/inf in every numeric field of every message, wrong beam
counts and huge arrays, and the services' own paths behind their decoders (safety's risk,
the expert's controller, the policy's checks and network, the arbiter's pairing and matrix,
the sim's drive commands, the recorder's stamps, the recording reader), then a live burst
into running services after which a real scan is still answered.
"""
from __future__ import annotations

import collections
import math
import time

import msgpack
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from common import messages as m
from common.contract import MODES
from common.recording import decode as recording_decode
from common.runtime import Sample
from navsim.core import Simulation
from services.arbiter.decision import DecisionMatrix, MatrixError, command_for, matrix_from_map
from services.arbiter.pairing import Pairing
from services.expert.controller import command_from_scan
from services.recorder.recorder import publish_time
from services.safety.risk import PROFILES, risk_from_scan
from tests.conftest import Bus, ServiceProcess, take

# One worker runs the whole module (pytest-xdist, --dist loadgroup): its services are started
# once, by the module's fixtures. Extreme finite inputs make numpy warn about overflow on the
# way to a valid answer; the answer is what is checked.
pytestmark = [pytest.mark.xdist_group("fuzz"), pytest.mark.filterwarnings("ignore::RuntimeWarning")]
# Scans of up to 2000 beams can exhaust hypothesis's buffer, which it counts as filtering.
SLOW_OK = [HealthCheck.too_slow, HealthCheck.filter_too_much, HealthCheck.data_too_large,
           HealthCheck.function_scoped_fixture]
FUZZ = settings(max_examples=200, deadline=None, suppress_health_check=SLOW_OK)

# One valid example of each message; the fuzzers break one field at a time.
VALID = {
    "scan": {"seq": 1, "stamp": 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
             "range_min": 0.12, "range_max": 3.5, "ranges": np.full(360, 2.0, "<f4").tobytes()},
    "odom": {"seq": 1, "stamp": 0.2, "x": 0.0, "y": 0.0, "yaw": 0.0, "v": 0.0, "w": 0.0, "clearance": 1.0},
    "policy": {"seq": 1, "stamp": 0.2, "v": 0.1, "w": 0.0, "sigma_v": 0.01, "sigma_w": 0.01, "u": 0.014,
               "samples": 20, "model": "m", "infer_ms": 1.0, "u_mc": 0.014, "novelty": 0.5, "sensor": 0.1,
               "collapsed": False, "uncertainty": "mc"},
    "risk": {"seq": 1, "stamp": 0.2, "risk": 0.0, "level": "low", "min_range": 2.0, "bearing": 0.0,
             "profile": "paper"},
    "cmd_vel": {"seq": 1, "stamp": 0.2, "v": 0.1, "w": 0.0, "alpha": 1.0, "unc_level": "low",
                "risk_level": "low", "reason": "ok", "v_policy": 0.1, "w_policy": 0.0,
                "shield": "none", "ttc": math.inf, "recovery": "none", "recovery_event": "none"},
    "expert": {"seq": 1, "stamp": 0.2, "v": 0.1, "w": 0.0},
    "collision": {"seq": 1, "stamp": 0.2, "x": 0.0, "y": 0.0, "other": "wall"},
    "episode": {"event": "start", "stamp": 0.0, "world": "empty", "seed": 0, "reason": "start"},
    "model": {"model": "m", "path": "/x.pt", "sha256": "0" * 64, "metrics": {}},
}
NUMERIC = [(topic, f.name) for topic, msg in m.BY_TOPIC.items() for f in msg.fields
           if f.kind in (m.INT, m.FLOAT)]


def test_every_topic_has_a_valid_example():
    assert set(VALID) == set(m.BY_TOPIC)
    for topic, msg in VALID.items():
        m.BY_TOPIC[topic].decode(msgpack.packb(msg))


@pytest.mark.parametrize("topic,field", NUMERIC, ids=[f"{t}.{f}" for t, f in NUMERIC])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, 2**64 - 1, -2**63, 1e308])
def test_non_finite_and_extreme_numbers_in_every_field(topic, field, bad):
    spec = next(f for f in m.BY_TOPIC[topic].fields if f.name == field)
    payload = msgpack.packb({**VALID[topic], field: bad})
    non_finite = isinstance(bad, float) and not math.isfinite(bad)
    try:
        m.BY_TOPIC[topic].decode(payload, f"nav/r/{topic}")
    except m.MessageError as exc:
        assert exc.field is not None and field in str(exc)
        return
    # Accepted: only where the contract allows it.
    assert not (non_finite and spec.finite) and not (spec.kind == m.INT and isinstance(bad, float))


def test_huge_payloads_are_rejected_at_once():
    t0 = time.monotonic()
    for payload in [msgpack.packb({**VALID["scan"], "ranges": b"\0" * 4 * (m.MAX_BEAMS + 1)}),
                    msgpack.packb({**VALID["scan"], "seq": list(range(1_000_000))}),
                    msgpack.packb({str(i): i for i in range(200_000)}),
                    b"\xdd\xff\xff\xff\xff",          # an array header claiming 4 G elements
                    b"\xdf\xff\xff\xff\xff"]:         # a map header claiming 4 G entries
        with pytest.raises(m.MessageError):
            m.SCAN.decode(payload, "nav/r/scan")
    assert time.monotonic() - t0 < 30, "rejecting must not take ages (a hang, not a latency bound)"


floats = st.floats(allow_nan=True, allow_infinity=True, width=32)
beams = st.integers(1, 2000).flatmap(lambda n: st.lists(floats, min_size=n, max_size=n))
angles = st.floats(allow_nan=False, allow_infinity=False)


@st.composite
def scans(draw):
    """Scans with any beam count, any float32 values, any finite angles (most pass the decoder)."""
    range_min = draw(st.floats(0, 1e6, allow_nan=False))
    return {"seq": draw(st.integers(0, 2**63)), "stamp": draw(st.floats(0, 1e12)),
            "angle_min": draw(angles), "angle_increment": draw(angles.filter(lambda a: a != 0)),
            "range_min": range_min, "range_max": range_min + draw(st.floats(1e-6, 1e6)),
            "ranges": np.array(draw(beams), "<f4").tobytes()}


def decoded(scan: dict) -> dict:
    """The scan as a service's decoder hands it on; an example the decoder rejects is done."""
    try:
        return m.SCAN.decode(msgpack.packb(scan), "nav/r/scan")
    except m.MessageError:
        assume(False)


@FUZZ
@given(scans(), st.sampled_from(sorted(PROFILES)))
def test_safety_answers_every_decodable_scan_with_a_valid_risk(scan, profile):
    msg = decoded(scan)
    r = risk_from_scan(m.scan_ranges(msg), msg["angle_min"], msg["angle_increment"], PROFILES[profile])
    # What the service would publish must pass the contract, or the worker would die on encode.
    m.RISK.encode({"seq": msg["seq"], "stamp": msg["stamp"], "risk": r.risk, "level": r.level,
                   "min_range": r.min_range, "bearing": r.bearing, "profile": profile})
    assert 0.0 <= r.risk <= 1.0


@FUZZ
@given(scans())
def test_expert_answers_every_decodable_scan_with_a_finite_command(scan):
    msg = decoded(scan)
    v, w = command_from_scan(m.scan_ranges(msg), msg["angle_min"], msg["angle_increment"],
                             msg["range_min"], msg["range_max"])
    m.EXPERT.encode({"seq": msg["seq"], "stamp": msg["stamp"], "v": v, "w": w})
    # The Burger's limits (0.22 m/s, 2.84 rad/s), and the expert never reverses (its README).
    assert 0.0 <= v <= 0.22 and abs(w) <= 2.84, (v, w)


class _Runtime:
    """What Policy.answer needs of the service runtime: somewhere to count rejections."""

    def __init__(self):
        self.rejected = []

    def reject(self, error) -> None:
        self.rejected.append(str(error))


@pytest.fixture(scope="module")
def policy():
    from navpolicy.modelcard import DEFAULT_MODEL
    from navpolicy.modelfile import load_model
    from services.policy.config import PolicyConfig
    from services.policy.service import Policy
    # The stack's estimator, so the novelty and sensor paths are fuzzed too.
    return Policy(PolicyConfig(samples=4, seed=0, uncertainty="combined"), load_model(str(DEFAULT_MODEL)), None)


@settings(max_examples=100, deadline=None, suppress_health_check=SLOW_OK)
@given(scans(), st.booleans())
def test_policy_answers_or_rejects_every_decodable_scan(policy, scan, full_turn):
    if full_turn:   # the geometry the model takes, so the network itself is fuzzed too
        n = len(scan["ranges"]) // 4
        scan = {**scan, "angle_min": 0.0, "angle_increment": 2 * math.pi / n}
    payload = msgpack.packb(scan)
    try:
        msg = m.SCAN.decode(payload, "nav/r/scan")
    except m.MessageError:
        return   # the runtime rejects it before the policy sees it
    rt = _Runtime()
    out = policy.answer(policy.usable([Sample("scan", "nav/r/scan", payload, 0.0, msg)], rt), rt)
    if not out:
        assert len(rt.rejected) == 1 and rt.rejected[0].startswith("nav/r/scan")
    else:
        [(key, msg)] = out
        m.POLICY.encode(msg)


def _maps(topic):
    """Decodable messages of a topic with each numeric field drawn over its whole range."""
    msg = m.BY_TOPIC[topic]
    fields = {}
    for f in msg.fields:
        if f.kind == m.FLOAT:
            fields[f.name] = st.floats(min_value=f.min_value, allow_nan=False, allow_infinity=not f.finite)
        elif f.kind == m.INT:
            fields[f.name] = st.integers(int(f.min_value or 0), 2**63)
        else:
            fields[f.name] = st.just(VALID[topic][f.name])
    if any(f.name == "u" for f in msg.fields):
        fields["u"] = st.one_of(st.none(), fields["u"])
    return st.fixed_dictionaries(fields).filter(lambda d: _decodes(msg, d))


def _decodes(msg, d) -> bool:
    try:
        msg.decode(msgpack.packb(d))
        return True
    except m.MessageError:
        return False


@FUZZ
@given(st.lists(st.tuples(st.sampled_from(["scan", "policy", "risk", "expire"]),
                          st.integers(0, 40), st.floats(0, 1e9, allow_nan=False)), max_size=60),
       _maps("policy"), _maps("risk"), st.sampled_from(MODES))
def test_arbiter_pairing_and_decision_never_publish_a_bad_command(events, policy, risk, mode):
    pairing, now, published = Pairing(0.1), 0.0, []
    for kind, seq, stamp in events:
        now += 0.05
        if kind == "scan":
            ticks = pairing.scan(seq, stamp, now)
        elif kind == "expire":
            ticks = pairing.expire(now)
        else:
            msg = {**(policy if kind == "policy" else risk), "seq": seq, "stamp": stamp}
            ticks = getattr(pairing, kind)(msg)
        for tick in ticks:
            cmd = command_for(mode, DecisionMatrix(), tick.stamp, tick.policy, tick.risk)
            m.CMD_VEL.encode({"seq": tick.seq, "stamp": tick.stamp, **vars(cmd)})
            published.append(tick.seq)
            # A tick closed without its policy or its risk is a stale stop, whatever came.
            if tick.policy is None or tick.risk is None:
                assert (cmd.reason, cmd.v, cmd.w, cmd.alpha) == ("stale", 0.0, 0.0, 0.0), (tick, cmd)
            elif cmd.reason != "ok":
                assert (cmd.v, cmd.w, cmd.alpha) == (0.0, 0.0, 0.0), cmd
            else:
                assert abs(cmd.v) <= 0.22 and abs(cmd.w) <= 2.84, cmd
    # A seq scanned again after its tick closed is a new scan (a restarted sim counts from 0).
    scanned = collections.Counter(seq for kind, seq, _ in events if kind == "scan")
    assert all(n <= scanned[seq] for seq, n in collections.Counter(published).items()), \
        "a command only for a scan, at most one per scan"
    assert pairing.open_ticks <= pairing.tick_capacity, "state stays bounded"
    assert pairing.early_inputs <= 2 * pairing.early_capacity


json_values = st.recursive(st.none() | st.booleans() | st.floats() | st.integers(-2**63, 2**64 - 1)
                           | st.text(max_size=8),
                           lambda inner: st.lists(inner, max_size=4)
                           | st.dictionaries(st.text(max_size=12), inner, max_size=4), max_leaves=20)


@FUZZ
@given(st.one_of(json_values, st.fixed_dictionaries(
    {}, optional={"uncertainty": json_values, "risk": json_values, "factors": json_values})))
def test_decision_matrix_files_are_loaded_or_refused_with_a_reason(data):
    try:
        matrix = matrix_from_map(data)
    except MatrixError as exc:
        assert str(exc)
        return
    assert all(0.0 <= x <= 1.0 for row in matrix.factors for x in row)


@pytest.fixture(scope="module")
def sim():
    return Simulation("empty")


@settings(max_examples=100, deadline=None, suppress_health_check=SLOW_OK)
@given(st.sampled_from(["cmd_vel", "expert"]), st.one_of(_maps("cmd_vel"), st.binary(max_size=64)))
def test_sim_drives_with_every_decodable_command(sim, drive, cmd):
    payload = cmd if isinstance(cmd, bytes) else msgpack.packb(
        {**VALID[drive], **{k: cmd[k] for k in ("seq", "stamp", "v", "w")}})
    try:
        msg = m.BY_TOPIC[drive].decode(payload, f"nav/r/{drive}")
    except m.MessageError:
        return
    sim.step(float(msg["v"]), float(msg["w"]))
    assert all(math.isfinite(x) for x in sim.pose())


@FUZZ
@given(st.one_of(json_values, st.dictionaries(st.just("stamp"), json_values)), st.integers(0, 2**63))
def test_recorder_publish_time_is_an_int_for_any_payload(payload, log_time):
    t = publish_time(payload, log_time)
    assert isinstance(t, int) and 0 <= t < 2 ** 64      # MCAP's publish_time: uint64 ns


def test_a_stamp_beyond_mcaps_range_gives_the_log_time():
    """Hypothesis found {'stamp': 1.8e299}: stamp x 1e9 is inf, and int(inf) raised in the
    recorder's writer. Past 2^64 ns (~584 years) MCAP cannot hold the time either."""
    assert publish_time({"stamp": 1.797693134862316e+299}, 7) == 7
    assert publish_time({"stamp": 2 ** 70}, 7) == 7
    assert publish_time({"stamp": 585 * 365.25 * 86400}, 7) == 7
    assert publish_time({"stamp": 1.5}, 7) == 1_500_000_000


@FUZZ
@given(st.sampled_from(["nav/r/scan", "nav/r/odom", "nav/model", "nav/r/sim/status", "other"]),
       st.binary(max_size=200))
def test_recording_decode_takes_any_stored_payload(key, data):
    try:
        recording_decode(key, data)
    except m.MessageError:
        pass


# -- a live burst ---------------------------------------------------------------------------

@pytest.fixture(scope="module")
def live(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fuzz")
    bus = Bus(tmp)
    robot = f"fz{time.time_ns() % 10**8}"
    procs = [ServiceProcess(n, [], bus, robot, tmp / f"{n}.log") for n in ("safety", "arbiter", "policy", "expert")]
    try:
        for p in procs:
            assert bus.alive(f"nav/{robot}/alive/{p.name}", timeout=60), p.output()
        yield bus, robot, procs
    finally:
        for p in procs:
            p.stop()
        bus.close()


payloads = st.one_of(st.binary(max_size=300), json_values.map(msgpack.packb),
                     st.sampled_from(list(VALID)).flatmap(
                         lambda t: st.builds(lambda k, v: msgpack.packb({**VALID[t], k: v}),
                                             st.sampled_from(sorted(VALID[t])), json_values)))


def test_live_services_take_a_burst_of_fuzzed_payloads_and_still_answer_a_real_scan(live):
    bus, robot, procs = live

    @settings(max_examples=60, deadline=None, suppress_health_check=SLOW_OK)
    @given(st.lists(payloads, min_size=1, max_size=10))
    def burst(payloads_):
        for payload in payloads_:
            for topic in ("scan", "policy", "risk", "model"):
                bus.put("nav/model" if topic == "model" else f"nav/{robot}/{topic}", payload)
        dead = [p.name for p in procs if p.proc.poll() is not None]
        assert not dead, f"{dead} died in the burst"

    burst()
    outs = {t: bus.listen(f"nav/{robot}/{t}") for t in ("risk", "policy", "expert", "cmd_vel")}
    # Seqs far from any fuzzed one the arbiter may remember; a new scan every few seconds in
    # case the first went out before the test's new subscribers were known to the services.
    answered: set[str] = set()
    for seq in range(10**9, 10**9 + 10):
        bus.put(f"nav/{robot}/scan", msgpack.packb({**VALID["scan"], "seq": seq}))
        for topic, q in outs.items():
            if topic not in answered and take(q, lambda msg: msg.get("seq", -1) >= 10**9, timeout=3):
                answered.add(topic)
        if len(answered) == len(outs):
            break
    assert answered == set(outs)
    for p in procs:
        assert p.proc.poll() is None, p.output()[-2000:]
        st_ = bus.query(f"nav/{robot}/{p.name}/status")
        assert st_["rejected"] > 0, st_
