"""wary.summary: the run figures from a stream of decoded messages."""
import re

import pytest

from wary.summary import RunSummary


def feed(summary, ticks):
    for seq, (x, v_policy, alpha, u, reason) in enumerate(ticks):
        t = seq * 0.2
        summary.add("scan", {"seq": seq}, t)
        summary.add("odom", {"stamp": t, "x": x, "y": 0.0, "v": v_policy * alpha}, t)
        summary.add("policy", {"v": v_policy, "u": u}, t + 0.001)
        summary.add("risk", {"risk": 0.5 if reason == "ok" else 0.0}, t + 0.001)
        summary.add("cmd_vel", {"seq": seq, "v": v_policy * alpha, "reason": reason}, t + 0.004)


def test_figures_of_a_known_run():
    s = RunSummary()
    feed(s, [(0.0, 0.2, 1.0, 0.05, "ok"), (0.1, 0.2, 0.5, 0.20, "ok"), (0.3, 0.2, 0.0, None, "stale")])
    s.add("collision", {"seq": 2, "other": "wall"}, 0.5)
    f = s.figures()
    assert f["ticks"] == 3 and f["collisions"] == 1
    assert f["distance_m"] == pytest.approx(0.3) and f["sim_time_s"] == pytest.approx(0.4)
    assert f["mean_policy_speed"] == pytest.approx(0.2)
    assert f["mean_final_speed"] == pytest.approx(0.1)
    assert f["speed_reduction_pct"] == pytest.approx(50.0)
    assert (f["u_min"], f["u_max"]) == (0.05, 0.20)          # nil u (deterministic) left out
    assert f["u_high_pct"] == pytest.approx(50.0)
    assert f["on_time_pct"] == pytest.approx(100 * 2 / 3) and f["stops"] == {"stale": 1, "invalid": 0}
    assert f["latency_p50_ms"] == pytest.approx(4.0)
    assert "collisions" in s.table() and "n/a" not in s.table()


def test_lockstep_summary_leaves_latency_out():
    s = RunSummary(measure_latency=False)
    feed(s, [(0.0, 0.2, 1.0, 0.05, "ok")])
    assert "latency_p50_ms" not in s.figures()


def test_an_empty_run_still_tabulates():
    assert "n/a" in RunSummary().table()


def test_the_speed_given_up_to_the_shield():
    # Matrix commands alpha * v_policy: 1.0 * 0.2 and 0.5 * 0.2 = 0.2 + 0.1 asked; the shield
    # let 0.2 and 0.05 through (one command changed): (0.3 - 0.25) / 0.3 of the speed given up.
    s = RunSummary(measure_latency=False)
    for seq, (alpha, v, shield) in enumerate([(1.0, 0.2, "none"), (0.5, 0.05, "slow")]):
        s.add("cmd_vel", {"seq": seq, "v": v, "alpha": alpha, "v_policy": 0.2, "reason": "ok",
                          "shield": shield}, seq * 0.2)
    s.add("cmd_vel", {"seq": 2, "v": 0.0, "alpha": 0.0, "v_policy": 0.2, "reason": "stale", "shield": "none"}, 0.4)
    f = s.figures()
    assert f["shield_pct"] == pytest.approx(50.0)            # of the two ok commands
    assert f["shield_speed_given_up_pct"] == pytest.approx(100 * 0.05 / 0.3)
    assert "speed given up to the shield" in s.table()
    # A version-1 arbiter's commands carry no shield field: nothing is claimed about it.
    plain = RunSummary()
    feed(plain, [(0.0, 0.2, 1.0, 0.05, "ok")])
    assert "shield_pct" not in plain.figures()


def test_a_tick_is_unfamiliar_when_the_last_five_seconds_of_familiarity_average_below_one_half():
    # docs/driver.md: the window is 50 scans (10 s at 5 Hz), the line one half. 50 familiar
    # scans, then 50 unfamiliar ones: the window's mean falls below 0.5 on the 26th unfamiliar
    # scan (24 of 50 familiar left), so 25 of the 100 ticks are unfamiliar.
    s = RunSummary(measure_latency=False)
    for seq in range(100):
        s.add("policy", {"v": 0.2, "u": 0.05, "familiarity": 1.0 if seq < 50 else 0.0}, seq * 0.2)
    f = s.figures()
    assert f["unfamiliar_pct"] == pytest.approx(25.0)
    assert "ticks in unfamiliar surroundings" in s.table()
    # A policy that publishes no familiarity (u mc) claims nothing.
    plain = RunSummary()
    feed(plain, [(0.0, 0.2, 1.0, 0.05, "ok")])
    assert "unfamiliar_pct" not in plain.figures()


def recovery_run(marks):
    """A run of commands, one per 0.2 s, each (recovery, recovery_event, v, shield)."""
    s = RunSummary(measure_latency=False)
    for seq, (phase, event, v, shield) in enumerate(marks):
        s.add("cmd_vel", {"seq": seq, "stamp": seq * 0.2, "v": v, "alpha": 1.0, "v_policy": 0.2, "reason": "ok",
                          "shield": shield, "recovery": phase, "recovery_event": event}, seq * 0.2)
    return s


HELD = ("none", "none", 0.0, "stop")


def test_the_recoveries_and_their_time():
    # Held 3 ticks; a recovery of 5 commands (backing up, turning) from 0.6 s, handed back at
    # 1.6 s; held again; a second recovery from 2.6 s the run ends in (last command at 3.0 s).
    s = recovery_run([HELD] * 3 + [("backup", "start", -0.1, "none")] + [("backup", "none", -0.1, "none")]
                     + [("turn", "none", 0.0, "none")] * 3 + [("none", "end", 0.2, "none")]
                     + [HELD] * 4 + [("turn", "start", 0.0, "stop")] + [("turn", "none", 0.0, "none")] * 2)
    f = s.figures()
    assert f["recoveries"] == 2 and f["gave_up_at_s"] is None
    assert f["recovery_s"] == pytest.approx((1.6 - 0.6) + (3.0 - 2.6))
    assert re.search(r"recoveries from stuck \(time\)\s+2 \(1.4 s\)$", s.table(), re.M)
    assert "gave up" not in s.table()
    # The shield's figures are the matrix's commands' only: 8 of them, 7 stopped (HELD), one
    # the shield left alone (the end's 0.2 m/s).
    assert f["shield_pct"] == pytest.approx(100 * 7 / 8)


def test_giving_up_is_said_with_its_time():
    s = recovery_run([HELD] * 2 + [("turn", "start", 0.0, "stop"), ("none", "end", 0.0, "stop")]
                     + [HELD] + [("gave_up", "give_up", 0.0, "none")] + [("gave_up", "none", 0.0, "none")] * 3)
    f = s.figures()
    assert (f["recoveries"], f["recovery_s"], f["gave_up_at_s"]) == (1, pytest.approx(0.2), pytest.approx(1.0))
    assert re.search(r"gave up stuck, stopped at\s+sim 1.0 s$", s.table())


def test_an_arbiter_without_recovery_claims_nothing_about_it():
    s = RunSummary(measure_latency=False)
    s.add("cmd_vel", {"seq": 0, "stamp": 0.0, "v": 0.0, "alpha": 1.0, "v_policy": 0.2, "reason": "ok",
                      "shield": "stop"}, 0.0)
    assert "recoveries" not in s.figures() and "recover" not in s.table()
