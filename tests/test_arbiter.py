"""The arbiter's decision (decision.py) and seq pairing (pairing.py), without Zenoh."""
import dataclasses
import json
import math

import numpy as np
import pytest

from common.contract import MODES
from services.arbiter.decision import DecisionMatrix, MatrixError, apply_shield, command_for, load_matrix, matrix_from_map
from services.arbiter.pairing import Pairing

# The seed's decision matrix and thresholds (the seed paper's Table, README.md and
# CONTRACT.md), written out here rather than read from the module under test: rows u
# low/medium/high, columns risk low/medium/high.
SEED_MATRIX = ((1.0, 0.8, 0.5),
               (0.6, 0.4, 0.2),
               (0.3, 0.2, 0.0))
U_MEDIUM, U_HIGH = 0.10, 0.15
RISK_MEDIUM, RISK_HIGH = 0.50, 0.85
MAX_V, MAX_W = 0.22, 2.84        # TurtleBot3 Burger, ROBOTIS e-Manual

SEED = DecisionMatrix()
U = {"low": 0.05, "medium": 0.12, "high": 0.20}
R = {"low": 0.0, "medium": 0.5, "high": 1.0}
CELLS = [(ul, rl) for ul in U for rl in R]
LEVELS = ["low", "medium", "high"]


def policy(seq=1, v=0.2, w=1.0, u=0.05, stamp=None):
    return {"seq": seq, "stamp": seq * 0.2 if stamp is None else stamp, "v": v, "w": w,
            "sigma_v": u or 0.0, "sigma_w": 0.0, "u": u, "samples": 20, "model": "t", "infer_ms": 1.0}


def risk(seq=1, r=0.0, stamp=None):
    return {"seq": seq, "stamp": seq * 0.2 if stamp is None else stamp, "risk": r, "level": "low",
            "min_range": 1.0, "bearing": 0.0, "profile": "paper"}


def decide(mode="full", u=0.05, r=0.0, v=0.2, w=1.0, matrix=SEED):
    return command_for(mode, matrix, 0.2, policy(v=v, w=w, u=u), risk(r=r))


# -- decision matrix -----------------------------------------------------------------------

@pytest.mark.parametrize("ul, rl", CELLS)
def test_every_cell_of_the_seed_matrix(ul, rl):
    alpha = SEED_MATRIX[LEVELS.index(ul)][LEVELS.index(rl)]
    cmd = decide(u=U[ul], r=R[rl])
    assert (cmd.alpha, cmd.unc_level, cmd.risk_level, cmd.reason) == (alpha, ul, rl, "ok")
    assert cmd.v == pytest.approx(0.2 * alpha) and cmd.w == pytest.approx(1.0 * alpha)
    assert (cmd.v_policy, cmd.w_policy) == (0.2, 1.0)


@pytest.mark.parametrize("u, level", [(0.0, "low"), (0.0999, "low"), (0.10, "medium"),
                                      (0.1499, "medium"), (0.15, "high"), (5.0, "high")])
def test_uncertainty_threshold_edges(u, level):
    assert decide(u=u).unc_level == level


@pytest.mark.parametrize("r, level", [(0.0, "low"), (0.4999, "low"), (0.50, "medium"),
                                      (0.8499, "medium"), (0.85, "high"), (1.0, "high"), (7.0, "high")])
def test_risk_threshold_edges(r, level):
    assert decide(r=r).risk_level == level


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("ul, rl", CELLS)
def test_modes_change_only_alpha(mode, ul, rl):
    row, col = LEVELS.index(ul), LEVELS.index(rl)
    alpha = {"full": SEED_MATRIX[row][col], "uncertainty": SEED_MATRIX[row][0],
             "safety": SEED_MATRIX[0][col], "passthrough": 1.0}[mode]
    cmd = decide(mode, u=U[ul], r=R[rl])
    assert cmd.alpha == alpha and cmd.reason == "ok" and cmd.risk_level == rl
    assert cmd.unc_level == (ul if mode in ("full", "uncertainty") else "none")
    assert cmd.v == pytest.approx(0.2 * alpha) and cmd.w == pytest.approx(alpha)


def test_the_default_matrix_is_the_seeds_and_cannot_be_changed_in_place():
    m = DecisionMatrix()
    assert (m.unc_medium, m.unc_high, m.risk_medium, m.risk_high) == (U_MEDIUM, U_HIGH, RISK_MEDIUM, RISK_HIGH)
    assert m.factors == SEED_MATRIX
    # One matrix object serves every tick: nothing may alter it, nor a command once made.
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.unc_high = 0.5
    with pytest.raises(dataclasses.FrozenInstanceError):
        decide().v = 1.0


def test_command_is_clamped_to_the_burger_limits():
    cmd = decide(mode="passthrough", v=5.0, w=-9.0)
    assert (cmd.v, cmd.w, cmd.v_policy, cmd.w_policy) == (MAX_V, -MAX_W, 5.0, -9.0)
    cmd = decide(mode="passthrough", v=-0.3, w=3.0)
    assert (cmd.v, cmd.w) == (-MAX_V, MAX_W)
    # Inside the limits nothing is clamped, to the last bit.
    cmd = decide(mode="passthrough", v=0.2199, w=-2.8399)
    assert (cmd.v, cmd.w) == (0.2199, -2.8399)


@pytest.mark.parametrize("mode", MODES)
def test_missing_inputs_are_a_stale_stop_in_every_mode(mode):
    for p, r in [(None, risk()), (policy(), None), (None, None)]:
        cmd = command_for(mode, SEED, 0.2, p, r)
        assert (cmd.v, cmd.w, cmd.alpha, cmd.reason) == (0.0, 0.0, 0.0, "stale")
    only_policy = command_for(mode, SEED, 0.2, policy(v=0.1, w=0.3), None)
    assert (only_policy.v_policy, only_policy.w_policy, only_policy.risk_level) == (0.1, 0.3, "high")
    only_risk = command_for(mode, SEED, 0.2, None, risk(r=0.5))
    assert (only_risk.v_policy, only_risk.w_policy, only_risk.unc_level, only_risk.risk_level) == \
        (0.0, 0.0, "none", "medium")


@pytest.mark.parametrize("mode, reason", [("full", "invalid"), ("uncertainty", "invalid"),
                                          ("safety", "ok"), ("passthrough", "ok")])
def test_nil_uncertainty_is_invalid_only_where_it_is_used(mode, reason):
    cmd = decide(mode, u=None)
    assert cmd.reason == reason and cmd.unc_level == "none"
    if reason == "invalid":
        assert (cmd.v, cmd.w, cmd.alpha) == (0.0, 0.0, 0.0)


def test_inputs_stamped_for_another_scan_are_invalid():
    assert command_for("full", SEED, 0.2, policy(stamp=9.0), risk()).reason == "invalid"
    assert command_for("full", SEED, 0.2, policy(), risk(stamp=0.0)).reason == "invalid"
    # ...but float rounding between senders is the same scan, and so is exactly 1 ms off
    # (README: "differs from the scan's by more than 1 ms").
    assert command_for("full", SEED, 7 * 0.2, policy(stamp=1.4), risk(stamp=1.4)).reason == "ok"
    assert command_for("full", SEED, 0.0, policy(stamp=0.001), risk(stamp=0.0)).reason == "ok"
    assert command_for("full", SEED, 0.0, policy(stamp=0.0), risk(stamp=0.001)).reason == "ok"
    assert command_for("full", SEED, 0.0, policy(stamp=0.0011), risk(stamp=0.0)).reason == "invalid"


def shield_scan(ranges):
    return {"seq": 1, "stamp": 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / len(ranges),
            "range_min": 0.12, "range_max": 3.5, "ranges": np.asarray(ranges, "<f4").tobytes()}


def test_the_shield_passes_a_clear_scan_and_only_slows_at_a_wall():
    cmd = decide(v=0.2, w=0.0)
    clear = apply_shield(cmd, shield_scan(np.full(360, np.inf)))
    assert clear == cmd and (clear.shield, clear.ttc) == ("none", math.inf)
    # A wall 0.09 m ahead of the LiDAR is 0.02 m past the hull's front (0.07 m): 0.2 m/s
    # cannot stop in time. The shield slows or stops; alpha and the policy's mean stay.
    c = np.cos(np.arange(360) * 2 * math.pi / 360)
    with np.errstate(divide="ignore"):
        wall = np.where(c > 1e-9, 0.09 / c, np.inf)
    wall[wall > 3.5] = np.inf
    shielded = apply_shield(cmd, shield_scan(wall))
    assert shielded.shield in ("slow", "stop") and 0.0 <= shielded.v < 0.05
    assert (shielded.alpha, shielded.v_policy, shielded.w_policy, shielded.reason) == (1.0, 0.2, 0.0, "ok")
    assert 0.0 < shielded.ttc < 0.2
    # Off (the seed's arbiter): the command stays, and its ttc still says where it leads.
    seed_arbiter = apply_shield(cmd, shield_scan(wall), enforce=False)
    assert (seed_arbiter.v, seed_arbiter.w, seed_arbiter.shield) == (0.2, 0.0, "none")
    assert seed_arbiter.ttc == pytest.approx(0.02 / 0.2, abs=0.02)
    # The scan's own beam layout counts: the same wall, beam 0 pointing backwards, is behind.
    behind = apply_shield(cmd, {**shield_scan(wall), "angle_min": math.pi})
    assert (behind.v, behind.shield) == (0.2, "none")


# -- matrix files -----------------------------------------------------------------------

CUSTOM = {"uncertainty": {"medium": 0.2, "high": 0.3}, "risk": {"medium": 0.3, "high": 0.6},
          "factors": [[0.9, 0.7, 0.4], [0.5, 0.3, 0.1], [0.2, 0.1, 0.0]]}


def test_json_and_yaml_matrix_files(tmp_path):
    (tmp_path / "m.json").write_text(json.dumps(CUSTOM))
    (tmp_path / "m.yaml").write_text("uncertainty: {medium: 0.2, high: 0.3}\nrisk: {medium: 0.3, high: 0.6}\n"
                                     "factors:\n  - [0.9, 0.7, 0.4]\n  - [0.5, 0.3, 0.1]\n  - [0.2, 0.1, 0]\n")
    for name in ("m.json", "m.yaml"):
        m = load_matrix(tmp_path / name)
        assert (m.unc_medium, m.unc_high, m.risk_medium, m.risk_high) == (0.2, 0.3, 0.3, 0.6)
        assert m.factors[1] == (0.5, 0.3, 0.1)
        cmd = decide(u=0.25, r=0.35, matrix=m)
        assert (cmd.unc_level, cmd.risk_level, cmd.alpha) == ("medium", "medium", 0.3)


def test_missing_keys_keep_the_seeds_values():
    m = matrix_from_map({"risk": {"high": 0.9}})
    assert (m.risk_medium, m.risk_high, m.unc_medium, m.factors) == (0.5, 0.9, 0.10, SEED_MATRIX)
    m = matrix_from_map({"uncertainty": {"medium": 0.05}, "risk": {"medium": 0.3}})
    assert (m.unc_medium, m.unc_high, m.risk_medium, m.risk_high) == (0.05, 0.15, 0.3, 0.85)
    assert matrix_from_map({}) == SEED


def test_equal_neighbours_and_the_edges_of_the_ranges_are_accepted():
    # Never rising is the rule: equal factors are fine (an all-ones matrix is passthrough).
    flat = matrix_from_map({"factors": [[1, 1, 1], [1, 1, 1], [0, 0, 0]]})
    assert flat.factors == ((1.0, 1.0, 1.0), (1.0, 1.0, 1.0), (0.0, 0.0, 0.0))
    assert matrix_from_map({"risk": {"medium": 0.5, "high": 1.0}}).risk_high == 1.0
    assert matrix_from_map({"uncertainty": {"medium": 2.0, "high": 9.5}}).unc_high == 9.5


@pytest.mark.parametrize("data, says", [
    ([], "expected a map"),
    ({"factor": SEED_MATRIX}, "unknown key(s) factor"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.2]]}, "3 rows of 3"),
    ({"factors": [[1, 0.8, 0.5, 0.1], [0.6, 0.4, 0.2], [0.3, 0.2, 0]]}, "3 rows of 3"),
    ({"factors": "1 0.8 0.5"}, "3 rows of 3"),
    ({"factors": [[1.2, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, 0]]}, "factors[0][0] = 1.2 is outside [0, 1]"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, -0.1]]}, "outside [0, 1]"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, "x"], [0.3, 0.2, 0]]}, "factors[1][2] must be a finite number"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, math.nan], [0.3, 0.2, 0]]}, "finite number"),
    ({"factors": [[1, 0.8, 0.9], [0.6, 0.4, 0.2], [0.3, 0.2, 0]]}, "must not rise with risk"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.6], [0.3, 0.2, 0]]},
     "factors[1][2] = 0.6 is above factors[1][1]: alpha must not rise with risk"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.2], [0.7, 0.2, 0]]},
     "factors[2][0] = 0.7 is above factors[1][0]: alpha must not rise with uncertainty"),
    ({"factors": [[1, 0.8, 0.5], [0.6, 0.4, 0.2], [0.3, 0.2, 0.25]]}, "factors[2][2] = 0.25 is above factors[2][1]"),
    ({"uncertainty": {"medium": 0.1, "high": 0.1}}, "out of order: need 0 < medium < high, got medium 0.1, high 0.1"),
    ({"uncertainty": {"medium": 0.15, "high": 0.10}}, "uncertainty thresholds out of order"),
    ({"uncertainty": {"medium": 0.2}}, "out of order"),
    ({"uncertainty": {"medium": 0.0, "high": 0.1}}, "out of order"),
    ({"risk": {"medium": 0.5, "high": 1.5}}, "risk thresholds out of order: need 0 < medium < high <= 1"),
    ({"risk": {"medium": True, "high": 0.9}}, "risk.medium must be a finite number"),
    ({"risk": {"low": 0.1}}, "risk must be a map with medium and high"),
    ({"risk": 0.5}, "risk must be a map"),
])
def test_bad_matrices_are_refused_with_a_reason(data, says):
    with pytest.raises(MatrixError) as exc:
        matrix_from_map(data)
    assert says in str(exc.value) and "\n" not in str(exc.value)


def test_bad_matrix_files_name_the_file(tmp_path):
    bad_yaml = tmp_path / "bad.yaml"
    bad_yaml.write_text("factors: [[1, 0.8\n")
    bad_json = tmp_path / "bad.json"
    bad_json.write_text("{factors: }")
    # The parser's own first line says what it found (PyYAML's, pinned).
    bad_matrix = tmp_path / "rising.yaml"
    bad_matrix.write_text("factors: [[1, 0.8, 0.9], [0.6, 0.4, 0.2], [0.3, 0.2, 0]]\n")
    for path, says in [(bad_yaml, "not valid YAML (while parsing a flow sequence, line 2: expected ',' or ']'"),
                       (bad_json, "not valid JSON"),
                       (bad_matrix, "factors[0][2] = 0.9 is above factors[0][1]"),
                       (tmp_path / "missing.yaml", "cannot read")]:
        with pytest.raises(MatrixError) as exc:
            load_matrix(path)
        assert str(exc.value).startswith(str(path)) and says in str(exc.value)
        assert "\n" not in str(exc.value)


# -- pairing ----------------------------------------------------------------------------

def test_a_tick_closes_as_soon_as_both_inputs_are_there():
    p = Pairing(0.1)
    assert p.scan(1, 0.2, t=10.0) == [] and p.next_deadline() == pytest.approx(10.1)
    assert p.policy(policy(1)) == []
    [tick] = p.risk(risk(1))
    assert (tick.seq, tick.stamp, tick.complete) == (1, 0.2, True)
    assert p.open_ticks == 0 and p.next_deadline() is None


def test_inputs_before_their_scan_are_kept():
    p = Pairing(0.1)
    assert p.risk(risk(4)) == [] and p.policy(policy(4)) == [] and p.early_inputs == 2
    [tick] = p.scan(4, 0.8, t=0.0)
    assert tick.complete and tick.policy["seq"] == 4 and p.early_inputs == 0


def test_the_deadline_closes_an_incomplete_tick():
    p = Pairing(0.3)
    p.scan(1, 0.2, t=5.0)
    p.risk(risk(1))
    assert p.expire(5.29) == []
    [tick] = p.expire(5.3)
    assert tick.seq == 1 and tick.policy is None and tick.risk is not None
    # A policy that comes after the stop is late, not a second command.
    assert p.policy(policy(1)) == [] and p.late == 1 and p.early_inputs == 0


def test_a_new_episode_forgets_closed_seqs_so_early_inputs_of_a_restarted_sim_count():
    p = Pairing(0.1)
    p.scan(0, 0.0, t=1.0)
    p.expire(1.1)                        # the old episode's tick 0 closes as stale
    p.new_episode()
    assert p.policy(policy(0, stamp=0.0)) == [] and p.risk(risk(0, stamp=0.0)) == []
    assert p.late == 0 and p.early_inputs == 2
    [tick] = p.scan(0, 0.0, t=2.0)
    assert tick.complete


def test_seqs_going_back_are_a_restart_even_without_its_episode_event():
    p = Pairing(0.1)
    for seq in range(5):
        p.scan(seq, seq * 0.2, t=seq)
        p.expire(seq + 0.5)              # every tick of the first run closes
    p.scan(0, 0.0, t=10.0)               # the restarted sim's scan 0: its inputs may come late
    assert p.policy(policy(1, stamp=0.2)) == [] and p.risk(risk(1, stamp=0.2)) == []
    assert p.late == 0, "inputs of the new run's seq 1 are early, not late answers to the old one"
    [tick] = p.scan(1, 0.2, t=10.2)
    assert tick.complete


def test_a_restarts_first_inputs_that_beat_its_episode_start_and_its_scan_are_its_own():
    """wary soak, both cores busy: a new sim's scan 0 reached the arbiter after the policy's and
    safety's answers to it (each comes over its own link) and before its episode start; taken
    for late answers to the old episode's tick 0, they were dropped, and tick 0 was a stale stop."""
    p = Pairing(0.5)
    for seq in range(5):
        p.scan(seq, seq * 0.2, t=seq)
        p.expire(seq + 1.0)              # every tick of the old episode closes
    assert p.policy(policy(0, stamp=0.0)) == [] and p.risk(risk(0, stamp=0.0)) == []
    assert p.late == 2                   # as far as the arbiter can tell yet
    [tick] = p.scan(0, 0.0, t=10.0)      # seqs going back: a restart, and these were its
    assert tick.complete and tick.policy["seq"] == 0 and p.late == 0


def test_an_old_episodes_late_answer_never_becomes_a_restarts_command():
    p = Pairing(0.5)
    p.scan(0, 0.0, t=0.0)
    p.expire(1.0)
    p.policy(policy(0, stamp=0.0))       # a late answer to tick 0 of this episode
    p.risk(risk(0, stamp=0.0))
    for seq in range(1, 5):              # the episode goes on
        p.scan(seq, seq * 0.2, t=seq)
        p.expire(seq + 1.0)
    assert p.scan(0, 0.0, t=10.0) == [] and p.open_ticks == 1   # the restart's tick 0 waits
    [tick] = p.expire(10.5)
    assert tick.policy is None and tick.risk is None and p.late == 2


def test_held_late_inputs_are_bounded():
    p = Pairing(0.1, early_capacity=4)
    for seq in range(100):
        p.scan(seq, seq * 0.2, t=0.0)
    p.expire(1.0)
    for seq in range(100):
        p.policy(policy(seq))
    assert p.late == 100 and sum(len(h) for h in p._held.values()) == 4


def test_expiry_closes_in_scan_order():
    p = Pairing(0.1)
    for seq in range(3):
        p.scan(seq, seq * 0.2, t=seq * 0.05)
    assert [t.seq for t in p.expire(0.2)] == [0, 1, 2]


def test_inputs_without_a_scan_never_make_a_tick_and_are_bounded():
    p = Pairing(0.1, early_capacity=8)
    for seq in range(100):
        assert p.policy(policy(seq)) == [] and p.risk(risk(seq)) == []
    assert p.early_inputs == 16 and p.dropped_seqs == 2 * (100 - 8)
    assert p.expire(math.inf) == []
    # The newest survive: a scan for one of them is answered at once.
    [tick] = p.scan(99, 99 * 0.2, t=0.0)
    assert tick.complete
    assert p.scan(0, 0.0, t=0.0) == [] and p.open_ticks == 1


def test_open_ticks_are_bounded_and_the_oldest_closes_stale():
    p = Pairing(10.0, tick_capacity=4)
    closed = [t.seq for seq in range(10) for t in p.scan(seq, seq * 0.2, t=float(seq))]
    assert closed == [0, 1, 2, 3, 4, 5] and p.open_ticks == 4
    assert [t.seq for t in p.expire(math.inf)] == [6, 7, 8, 9]


def test_closed_seqs_are_remembered_only_so_long():
    p = Pairing(0.1, closed_memory=4)
    for seq in range(6):
        p.scan(seq, seq * 0.2, t=0.0)
    p.expire(1.0)
    p.policy(policy(5))
    assert p.late == 1
    p.policy(policy(0))   # forgotten: kept as early instead, bounded like any early input
    assert p.late == 1 and p.early_inputs == 1


def test_duplicate_and_repeated_scans():
    p = Pairing(0.1)
    p.scan(1, 0.2, t=0.0)
    assert p.scan(1, 0.2, t=0.01) == [] and p.duplicate_scans == 1 and p.open_ticks == 1
    p.expire(1.0)
    # The same seq after its tick closed is a new scan (a restarted sim counts from 0 again).
    assert p.scan(1, 0.2, t=2.0) == [] and p.open_ticks == 1
    p.policy(policy(1))
    assert len(p.risk(risk(1))) == 1


def test_the_bounds_are_the_readmes():
    """services/arbiter/README.md, Bounds: 32 early inputs each, 32 open ticks, 256 closed seqs."""
    p = Pairing(0.1)
    assert (p.early_capacity, p.tick_capacity, p.closed_memory) == (32, 32, 256)
    for seq in range(40):
        p.policy(policy(seq))
    assert p.early_inputs == 32 and p.dropped_seqs == 8
    for seq in range(100, 140):
        p.scan(seq, seq * 0.2, t=0.0)
    assert p.open_ticks == 32


def test_a_resent_early_input_counts_as_the_newest():
    p = Pairing(0.1, early_capacity=3)
    for seq in (1, 2, 3):
        p.policy(policy(seq))
    p.policy(policy(1, v=0.05))          # seq 1 again: it replaces the old one, as the newest
    p.policy(policy(4))                  # the buffer is over: the oldest, seq 2, goes
    assert p.dropped_seqs == 1 and p.early_inputs == 3
    p.risk(risk(1))
    [tick] = p.scan(1, 0.2, t=0.0)
    assert tick.complete and tick.policy["v"] == 0.05
    p.risk(risk(2))
    assert p.scan(2, 0.4, t=0.0) == [], "seq 2's policy was the one evicted"


def test_the_closed_memory_keeps_exactly_its_size():
    p = Pairing(0.1, closed_memory=4)
    for seq in range(6):
        p.scan(seq, seq * 0.2, t=0.0)
    p.expire(1.0)                        # closes 0..5: 2, 3, 4, 5 remembered
    p.policy(policy(2))
    assert p.late == 1, "the oldest remembered seq still counts as late"
    p.policy(policy(1))
    assert p.late == 1 and p.early_inputs == 1


def test_the_period_is_the_stamp_step_between_consecutive_scans_only():
    p = Pairing(10.0)
    p.scan(3, 0.6, t=0.0)
    p.scan(4, 1.0, t=0.0)
    p.scan(6, 1.2, t=0.0)                # seq 5 never came: no period to go by
    ticks = {t.seq: t for t in p.expire(math.inf)}
    assert ticks[3].period is None and ticks[4].period == pytest.approx(0.4) and ticks[6].period is None
    assert ticks[4].deadline == 10.0 and ticks[4].scan is None


def test_only_a_lower_seq_is_a_restart_not_the_same_one_again():
    p = Pairing(0.1)
    for seq in (1, 2):
        p.scan(seq, seq * 0.2, t=0.0)
    p.expire(1.0)
    p.scan(2, 0.4, t=2.0)                # seq 2 again (a repeated scan): closed seqs are kept
    p.policy(policy(1))
    assert p.late == 1 and p.early_inputs == 0


def test_next_deadline_and_the_counts_follow_the_open_ticks():
    p = Pairing(0.25)
    assert p.next_deadline() is None and p.open_ticks == 0 and p.early_inputs == 0
    p.scan(1, 0.2, t=1.0)
    p.scan(2, 0.4, t=1.5)
    assert p.next_deadline() == 1.25 and p.open_ticks == 2
    p.risk(risk(7))
    p.policy(policy(8))
    assert p.early_inputs == 2
    [tick] = p.expire(1.3)
    assert tick.seq == 1 and p.next_deadline() == 1.75
