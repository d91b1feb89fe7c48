"""The study's statistics and the seed's numbers as data (pure, no runs).

Expected values: the seed paper's tables ("Uncertainty-Aware Imitation
Learning for Safe Indoor Robot Navigation", sections 3 and 5) and Student t
intervals worked by hand (t(0.975, 4) = 2.776)."""
from __future__ import annotations

import math

from wary.study import seed
from wary.study.statistics import direction_verdict, mean_ci, paired, shifted


def test_the_seeds_tables_as_the_paper_prints_them():
    assert seed.seed("1", "training samples") == 1113 and seed.seed("1", "test MSE") == 0.010
    assert seed.seed("3", "mean u", 0) == 0.239 and seed.seed("3", "mean u", 1) == 0.135
    assert seed.seed("3", "% high u (u > 0.15)") == (99.8, 28.6)
    assert seed.seed("3", "final speed (m/s)") == (0.009, 0.045)
    assert seed.seed("4", "training samples") == (1113, 1113, 2100)
    assert [seed.seed("5", w, "mean u") for w in ("empty", "house", "turtlebot3_world")] == [0.073, 0.112, 0.135]
    assert seed.seed("5", "house", "risk") == 0.192
    assert seed.seed("6", "BC + safety", "final speed (m/s)") == 0.080
    assert seed.seed("6", "BC", "mean u") is None
    assert seed.seed("7", "collisions") == 0 and seed.seed("7", "min obstacle distance (m)") == 0.05
    assert seed.DAGGER_SAMPLES == 987
    flat = seed.all_values()
    assert {"table": "5", "row": "empty", "column": "final speed (m/s)", "value": 0.160} in flat


def test_mean_ci_is_the_student_t_interval():
    d = mean_ci([1, 2, 3, 4, 5])
    half = 2.776 * math.sqrt(2.5) / math.sqrt(5)
    assert d["mean"] == 3 and math.isclose(d["lo"], 3 - half, rel_tol=1e-6) and math.isclose(d["hi"], 3 + half, rel_tol=1e-6)
    assert mean_ci([None, 2.0])["lo"] is None and mean_ci([None, 2.0])["n"] == 1


def test_paired_changes_and_verdicts():
    fell = paired([0.24, 0.25, 0.23, 0.26, 0.24], [0.13, 0.15, 0.12, 0.14, 0.13])
    assert math.isclose(fell["mean"], -0.11, abs_tol=1e-12) and fell["up"] == 0
    assert direction_verdict(fell, -1) == "reproduced"
    assert direction_verdict(fell, +1) == "not reproduced"
    mixed = paired([1, 2, 3, 4, 5], [1.5, 1.5, 3.5, 3.5, 5.1])
    assert direction_verdict(mixed, +1) == "undecided"
    # A bound: 95% above 90 only when the whole interval is.
    high = mean_ci([99.0, 98.0, 99.5, 97.0, 99.9])
    assert direction_verdict(shifted(high, 90.0), +1) == "reproduced"
    assert direction_verdict(shifted(mean_ci([10.0, 12.0, 15.0, 20.0, 11.0]), 90.0), +1) == "not reproduced"
