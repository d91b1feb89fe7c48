"""Safety's risk maths (services/safety/risk.py): every band, both profiles, REP 117 beams."""
import dataclasses
import math

import numpy as np
import pytest

from common.robot import HULL_HALF, RANGE_MIN, hull_distance
from services.safety.risk import PROFILES, RiskProfile, is_sensor_fault, level_of, risk_from_scan

PAPER, FOOTPRINT = PROFILES["paper"], PROFILES["footprint"]
N = 360
INC = 2 * math.pi / N


def beams(n=N, fill=math.inf, **at):
    r = np.full(n, fill, dtype=np.float64)
    for i, v in at.items():
        r[int(i[1:])] = v
    return r


def risk(ranges, profile=PAPER, angle_min=0.0, inc=None):
    return risk_from_scan(ranges, angle_min, INC if inc is None else inc, profile)


@pytest.mark.parametrize("dist, want", [(0.0, 1.0), (0.049, 1.0), (0.05, 0.5), (0.099, 0.5),
                                        (0.10, 0.1), (0.199, 0.1), (0.20, 0.0), (3.0, 0.0)])
def test_paper_bands_on_the_measured_range(dist, want):
    r = risk(beams(b90=dist, fill=3.4))
    assert r.risk == want
    assert r.min_range == pytest.approx(dist) and r.bearing == pytest.approx(90 * INC)


@pytest.mark.parametrize("value, level", [(1.0, "high"), (0.85, "high"), (0.8499, "medium"),
                                          (0.5, "medium"), (0.4999, "low"), (0.1, "low"), (0.0, "low")])
def test_levels(value, level):
    assert level_of(value) == level


@pytest.mark.parametrize("angle, want", [(0.0, HULL_HALF), (math.pi / 2, HULL_HALF), (math.pi, HULL_HALF),
                                         (-math.pi / 2, HULL_HALF), (math.pi / 4, HULL_HALF * math.sqrt(2)),
                                         (3 * math.pi / 4, HULL_HALF * math.sqrt(2)),
                                         (0.3, HULL_HALF / math.cos(0.3)), (1.2, HULL_HALF / math.sin(1.2))])
def test_hull_distance_is_the_square_hull_edge_along_the_beam(angle, want):
    assert hull_distance(np.array([angle]))[0] == pytest.approx(want)


@pytest.mark.parametrize("beam, dist, want", [
    (0, 0.15, 0.5),      # straight ahead: 0.08 m clear
    (0, 0.13, 0.5),      # 0.06 m clear
    (45, RANGE_MIN, 1.0),  # the hull corner: 0.12 - 0.099 = 0.021 m clear
    (90, 0.25, 0.1),     # 0.18 m clear
    (180, 0.30, 0.0),    # 0.23 m clear
])
def test_footprint_bands_on_clearance_beyond_the_hull(beam, dist, want):
    r = risk(beams(**{f"b{beam}": dist}), FOOTPRINT)
    assert r.risk == want
    assert r.min_range == pytest.approx(dist), "min_range is the range as measured, not the clearance"


def test_footprint_bands_all_fire_above_the_lds01_range_min():
    """Every band value is reachable from ranges the LDS-01 can report (>= 0.12 m)."""
    reached = set()
    for beam in range(0, 91, 5):
        for dist in np.arange(RANGE_MIN, 0.4, 0.005):
            reached.add(risk(beams(**{f"b{beam}": dist}), FOOTPRINT).risk)
    assert reached == {0.0, 0.1, 0.5, 1.0}
    # ...while the paper's two upper bands cannot fire from any reportable range.
    assert risk(beams(b0=RANGE_MIN)).risk == 0.1


def test_neg_inf_is_contact_in_both_profiles():
    for profile in (PAPER, FOOTPRINT):
        r = risk(beams(b10=-math.inf, fill=3.4), profile)
        assert (r.risk, r.level, r.min_range) == (1.0, "high", 0.0)
        assert r.bearing == pytest.approx(10 * INC)


def test_all_pos_inf_is_open_space():
    for profile in (PAPER, FOOTPRINT):
        r = risk(beams(), profile, angle_min=-1.0)
        assert (r.risk, r.level, r.min_range, r.bearing, r.sensor_fault) == (0.0, "low", math.inf, -1.0, False)


def test_finite_values_below_range_min_are_taken_as_measured():
    assert risk(beams(b3=0.03)).risk == 1.0


@pytest.mark.parametrize("n", [360, 100, 720, 10])
def test_nan_fault_threshold_is_more_than_ten_percent(n):
    at_limit = beams(n, fill=3.4)
    at_limit[: n // 10] = math.nan
    r = risk(at_limit, inc=2 * math.pi / n)
    assert (r.risk, r.sensor_fault, r.nan_beams) == (0.0, False, n // 10)
    above = at_limit.copy()
    above[n // 10] = math.nan
    r = risk(above, inc=2 * math.pi / n)
    assert (r.risk, r.level, r.sensor_fault) == (1.0, "high", True)
    assert r.min_range == pytest.approx(3.4), "a fault still reports the closest valid beam"


def test_sensor_fault_counts_in_integers():
    assert not is_sensor_fault(36, 360) and is_sensor_fault(37, 360)
    assert not is_sensor_fault(1, 10) and is_sensor_fault(2, 10)
    assert not is_sensor_fault(0, 1) and is_sensor_fault(1, 1)


def test_a_few_nan_beams_are_ignored():
    ranges = beams(b5=0.07, fill=3.4)
    ranges[100:110] = math.nan
    r = risk(ranges)
    assert (r.risk, r.min_range, r.nan_beams) == (0.5, pytest.approx(0.07), 10)


def test_all_nan_is_a_fault_reported_as_contact():
    r = risk(beams(fill=math.nan), FOOTPRINT, angle_min=0.5)
    assert (r.risk, r.level, r.min_range, r.bearing, r.sensor_fault) == (1.0, "high", 0.0, 0.5, True)


def test_other_beam_counts_use_the_scans_own_angles():
    n = 720
    inc = 2 * math.pi / n
    # Beam 270 of a scan starting at -pi points at -pi/4: a hull corner.
    r = risk(beams(n, b270=RANGE_MIN), FOOTPRINT, angle_min=-math.pi, inc=inc)
    assert r.risk == 1.0 and r.bearing == pytest.approx(-math.pi / 4)
    # Beam 360 of the same scan points straight ahead: 0.05 m more clearance than the corner.
    r = risk(beams(n, b360=0.13), FOOTPRINT, angle_min=-math.pi, inc=inc)
    assert r.risk == 0.5 and r.bearing == pytest.approx(0.0)


def test_float32_scans_as_sent_on_the_bus():
    r = risk(beams(b90=0.07, fill=3.4).astype("<f4"))
    assert r.risk == 0.5 and isinstance(r.risk, float) and isinstance(r.min_range, float)


def test_ties_report_the_first_closest_beam():
    r = risk(beams(b20=0.5, b200=0.5))
    assert r.bearing == pytest.approx(20 * INC)


@pytest.mark.parametrize("bands", [(), ((0.1, 0.5), (0.05, 1.0)), ((0.0, 1.0),), ((0.05, 1.5),),
                                   ((0.05, 0.5), (0.1, 1.0)), ((-0.1, 1.0), (0.1, 0.5)),
                                   ((0.05, 1.0), (0.1, -0.5))])
def test_profiles_refuse_bands_that_are_not_nearest_highest(bands):
    with pytest.raises(ValueError):
        RiskProfile("bad", bands, from_hull=False, summary="")


def test_a_band_of_zero_risk_and_the_limits_are_valid_profiles():
    p = RiskProfile("edges", ((0.05, 1.0), (0.3, 0.0)), from_hull=False, summary="")
    assert risk(beams(b0=0.2, fill=3.4), p).risk == 0.0 and risk(beams(b0=0.04, fill=3.4), p).risk == 1.0


def test_profiles_and_results_cannot_be_changed_in_place():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER.from_hull = True
    with pytest.raises(dataclasses.FrozenInstanceError):
        risk(beams()).risk = 1.0


def test_the_seeds_bands_and_levels_as_written_in_the_paper():
    # Risk 1.0 below 0.05 m, 0.5 below 0.10 m, 0.1 below 0.20 m; high >= 0.85, medium >= 0.50.
    assert PAPER.bands == FOOTPRINT.bands == ((0.05, 1.0), (0.10, 0.5), (0.20, 0.1))
    assert (PAPER.from_hull, FOOTPRINT.from_hull) == (False, True)


@pytest.mark.parametrize("n, nan, fault", [(1000, 100, False), (1000, 101, True)])
def test_the_fault_rule_in_integers_at_other_beam_counts(n, nan, fault):
    ranges = beams(n, fill=3.4)
    ranges[:nan] = math.nan
    assert risk(ranges, inc=2 * math.pi / n).sensor_fault == fault
