"""common.scan_pairing: a robot's scans resampled to the contract's beams and labelled with
the operator's commands by time. Expected values worked out from the rules in its docstring."""
import math

import numpy as np
import pytest

from common.scan_pairing import IDLE, LABELLED, NO_COMMAND, ClockJumps, LagWindow, clock_jumps, label_scans, resample

OPEN = (0.0, np.inf)   # range limits that leave every positive reading as it is


def test_an_lds02_scan_of_230_beams_is_resampled_to_the_nearest_beam_by_angle():
    inc = 2 * math.pi / 230
    ranges = np.arange(230, dtype=np.float32) + 1.0      # beam j reads j + 1 metres
    out = resample(ranges, 0.0, inc, *OPEN)
    assert out.dtype == np.float32 and out.size == 360
    # Output beam i (at i degrees) takes input beam j (at j * 360/230 degrees) nearest to it:
    # 1 deg is 0.64 beams -> 1; 100 deg is 63.9 -> 64; 359 deg is 229.4 -> 229.
    assert out[0] == 1.0 and out[1] == 2.0 and out[100] == 65.0 and out[359] == 230.0


def test_a_scan_from_minus_pi_is_read_all_round():
    ranges = np.arange(360, dtype=np.float32) + 1.0     # beam j at -180 + j degrees
    out = resample(ranges, -math.pi, math.radians(1), *OPEN)
    assert out[0] == 181.0 and out[90] == 271.0 and out[180] == 1.0 and out[270] == 91.0


def test_an_rplidar_scan_turning_clockwise_is_read_by_angle():
    # RPLIDAR's driver (inverted) starts at +pi and steps by a negative increment.
    ranges = np.arange(720, dtype=np.float32) + 1.0     # beam j at 180 - j/2 degrees
    out = resample(ranges, math.pi, -math.radians(0.5), 0.15, 1000.0)
    assert out[0] == 361.0 and out[90] == 181.0 and out[270] == 541.0


def test_rep117_values_are_kept_and_zero_means_no_reading():
    ranges = np.full(360, np.inf, dtype=np.float32)
    ranges[10], ranges[20], ranges[30], ranges[40] = -np.inf, np.nan, 0.0, 0.5
    out = resample(ranges, 0.0, math.radians(1), *OPEN)
    assert np.isneginf(out[10]) and np.isnan(out[20]) and np.isnan(out[30]) and out[40] == 0.5
    assert np.isposinf(out[0]) and np.isposinf(out[359])


def test_readings_outside_the_scans_limits_become_the_contracts_values():
    # A Hokuyo (0.023..30 m): 0.005 is an error code (NaN), 31 is beyond reach (+inf);
    # the limits themselves are readings.
    def ahead(reading: float) -> float:
        return resample(np.full(1081, reading, np.float32), -math.radians(135), math.radians(0.25),
                        0.023, 30.0)[0]
    assert math.isnan(ahead(0.005)) and math.isnan(ahead(0.0)) and ahead(31.0) == np.inf
    assert ahead(0.023) == np.float32(0.023) and ahead(12.0) == 12.0 and ahead(30.0) == 30.0


def test_angles_a_narrow_lidar_does_not_see_are_nan():
    ranges = np.ones(270, dtype=np.float32)               # -135 .. +134 degrees
    out = resample(ranges, -math.radians(135), math.radians(1), *OPEN)
    # Within one input increment of a beam counts as seen: 135 deg (beam at 134) and 224 deg
    # (-136, beam at -135) are; 136 to 223 are not.
    assert np.all(out[:136] == 1.0) and np.all(np.isnan(out[136:224])) and np.all(out[224:] == 1.0)


def test_each_scan_takes_the_newest_command_within_its_lag_window():
    scan_t = np.array([0.0, 0.2, 0.4, 0.6, 2.0])
    # 10 Hz teleop: command k (its value k) repeated twice, received 0.05 s after each tick.
    cmd_t = np.array([0.05, 0.15, 0.25, 0.35, 0.45, 0.55, 0.65, 0.75])
    cmd_v = np.array([1, 1, 2, 2, 3, 3, 4, 4], float)
    labels = label_scans(scan_t, cmd_t, cmd_v, np.zeros(8), LagWindow(0.0, 0.18), idle_after=1.0)
    # 0.0 + 0.18 -> newest is 0.15 (v 1); 0.38 -> 0.35 (2); 0.58 -> 0.55 (3); 0.78 -> 0.75 (4);
    # at 2.0 nothing was received in 2.0 .. 2.18.
    assert labels.command.tolist() == [1, 3, 5, 7, -1]
    assert labels.reason.tolist() == [LABELLED] * 4 + [NO_COMMAND]
    assert labels.repeats == 4


def test_a_command_older_than_the_window_is_no_label():
    labels = label_scans([1.0], [0.5], [0.1], [0.0], LagWindow(0.0, 0.2), idle_after=1.0)
    assert labels.command.tolist() == [-1] and labels.reason.tolist() == [NO_COMMAND]
    # A window that starts before the scan accepts it.
    labels = label_scans([1.0], [0.9], [0.1], [0.0], LagWindow(-0.2, 0.2), idle_after=1.0)
    assert labels.command.tolist() == [0]


def test_a_long_stretch_of_zero_commands_is_idle_and_a_short_stop_is_kept():
    cmd_t = np.arange(0, 5.0, 0.1)                       # 50 commands at 10 Hz
    cmd_v = np.full(50, 0.1)
    cmd_v[10:13] = 0.0                                   # a 0.3 s stop (panic stop)
    cmd_v[20:45] = 0.0                                   # 2.5 s parked
    scan_t = np.arange(0, 4.8, 0.2)
    labels = label_scans(scan_t, cmd_t, cmd_v, np.zeros(50), LagWindow(0.0, 0.15), idle_after=1.0)
    idle = labels.reason == IDLE
    # Scan at t takes the command at t + 0.1 (index 5 t + 1 rounded down by the window).
    assert idle.sum() == np.sum((labels.command == -1) & idle)
    taken = np.searchsorted(cmd_t, scan_t + 0.15, side="right") - 1
    assert idle.tolist() == ((taken >= 20) & (taken < 45)).tolist()
    assert (labels.reason[(taken >= 10) & (taken < 13)] == LABELLED).all()


def test_lag_window_parses_and_refuses_nonsense():
    assert LagWindow.parse("0,0.18") == LagWindow(0.0, 0.18) and str(LagWindow(0.0, 0.18)) == "0,0.18"
    for bad in ("0.2", "a,b", "0.3,0.1", "0,inf"):
        with pytest.raises(ValueError):
            LagWindow.parse(bad)


def test_a_step_of_the_recorders_clock_drops_the_scans_it_can_have_mislabelled():
    stamp = np.arange(0, 20, 0.2)                        # the robot's clock: steady 5 Hz
    lag = LagWindow(0.0, 0.1)
    ahead = stamp + 0.01
    ahead[50:] += 3.0                                    # the recorder's clock steps 3 s ahead at scan 50
    jumps = clock_jumps(ahead, stamp, lag)
    assert isinstance(jumps, ClockJumps) and jumps.size.tolist() == pytest.approx([3.0])
    assert jumps.at.tolist() == pytest.approx([ahead[50]])
    # Nothing was received in the 3 s before it; of those after, only the first is in the lag.
    assert np.flatnonzero(jumps.dropped).tolist() == [50]
    back = stamp + 0.01
    back[50:] -= 1.5                                     # 1.5 s back: scans 50.. interleave with 43..49
    order = np.argsort(back, kind="stable")
    jumps = clock_jumps(back[order], stamp[order], lag)
    overlap = back[order] >= back[50]                    # from the first scan after the step on
    overlap &= back[order] <= back[49] + lag.latest
    assert jumps.dropped[overlap].all() and jumps.dropped.sum() == overlap.sum()
    steady = clock_jumps(stamp + np.random.default_rng(0).uniform(0, 0.04, 100), stamp, lag)
    assert steady.at.size == 0 and not steady.dropped.any()
