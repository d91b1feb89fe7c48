"""The surviving mutants of wary/bench/mutation.py that no test can tell from the original, each with
the reason: the list the mutation score's denominator leaves out (reviewed by hand, one line each).
"""

# Survivors no test can tell from the original: (target, the mutated line as it reads after
# the mutation, stripped) -> why. Keyed by the line, not cosmic-ray's occurrence number, so
# an entry stays put when other code moves. Mutants inside annotations are equivalent by
# construction (every module here has `from __future__ import annotations`: annotations are
# never evaluated) and are counted so without a run.
_NEVER_READ = "the initial value is overwritten before anything reads it"
_RAMP = ("only decides whether a period may skip the per-substep contact check: the mutant's bound is "
         "larger, so it checks more often, which costs time and changes no result")
_NAMES = "the number of file names tried in one second (999): reaching it needs 999 recordings started in one second"
_COS0 = "differs only where cos (sin) is exactly 0, which no float beam angle gives (cos(pi / 2) is 6e-17)"
_EDGE = "the boundary of a pre-filter whose band already holds the whole margin: a point exactly on it is far"
_SUPERSET = ("keeps every point within 1 m, a superset of the reach (0.6 m at most within the Burger's limits): "
             "the pre-filter only saves time")
_FINER = ("samples the arc more finely (footprint speeds stay under 1 m/s): the same result to the sweep's "
          "documented 0.01 m")
_FIRST = ("the first sample (t = 0) can never violate, its floor being its own gap less the tolerance: "
          "bad[0] >= 1 always, and times[0] is 0")
_LONGER = ("a longer sweep only adds violations past the stopping phase, for which the formula gives k >= 1, "
           "capped to the same 1")
_FLOAT_EDGE = "an exact float equality at a comparison's edge (a gap or phase exactly on it): not reachable by design"
_BEYOND = "v = +-1 m/s is beyond the Burger's 0.22 m/s, to which the arbiter clamps every command first"
EQUIVALENT: dict[tuple[str, str], str] = {
    ("pairing", "_last_stamp: float = 1.0"): _NEVER_READ + " (a period needs the previous seq, set with it)",
    ("pairing", "_last_stamp: float = -1.0"): _NEVER_READ + " (a period needs the previous seq, set with it)",
    ("risk", "risk = float(beam_risk.max()) if beam_risk.size else 1.0"):
        "unreachable: only a scan of 0 beams has no usable beam without being a sensor fault, and the decoder refuses it",
    ("risk", "risk = float(beam_risk.max()) if beam_risk.size else -1.0"):
        "unreachable: only a scan of 0 beams has no usable beam without being a sensor fault, and the decoder refuses it",
    ("recorder", "self.bytes = 1"): _NEVER_READ + " (the constructor's first flush sets it)",
    ("recorder", "self.bytes = -1"): _NEVER_READ + " (the constructor's first flush sets it)",
    ("recorder", "self._dirty = True"): _NEVER_READ + " (the constructor's first flush clears it)",
    ("recorder", "for n in range( 0, 1000):"): "n = 0 names the file as n = 1 does, which then exists: one more try, same name",
    ("recorder", "for n in range(1, 1001):"): _NAMES,
    ("recorder", "for n in range(1, 999):"): _NAMES,
    ("sim-step", "reachable = REACH_SPEED_FACTOR / (tb3.MAX_V + tb3.MAX_W * self._reach) * self.period"): _RAMP,
    ("sim-step", "reachable = REACH_SPEED_FACTOR * (tb3.MAX_V + tb3.MAX_W / self._reach) * self.period"): _RAMP,
    ("sim-step", "reachable = REACH_SPEED_FACTOR * (tb3.MAX_V + tb3.MAX_W * self._reach) / self.period"): _RAMP,
    ("shield", "angular_accel: float = 2 / MAX_ACCEL / WHEEL_SEPARATION   # 12.5 rad/s^2 on the spot"):
        "2 / MAX_ACCEL equals 2 * MAX_ACCEL while MAX_ACCEL is 1.0",
    ("shield", "tx = np.where(c > 0, (x1 - ox) / c, np.where(c <= 0, (x0 - ox) / c, np.inf))"): _COS0,
    ("shield", "tx = np.where(c >= 0, (x1 - ox) / c, np.where(c < 0, (x0 - ox) / c, np.inf))"): _COS0,
    ("shield", "tx = np.where(c > 0, (x1 - ox) / c, np.where(c < 1, (x0 - ox) / c, np.inf))"):
        "the inner choice is read only where c <= 0, where c < 1 and c < 0 differ at c == 0 alone: " + _COS0,
    **{("shield", line): "where at most one of dx, dy is positive, the inside formula max(dx, dy) is that "
                         "one, the outside formula's distance too" for line in (
        "d = np.where((dx > 0) & (dy > 0),", "d = np.where((dx >= 0) | (dy > 0),",
        "d = np.where((dx > 0) | (dy >= 0),", "d = np.where((dx > 1) | (dy > 0),",
        "d = np.where((dx > 0) | (dy > 1),")},
    ("shield", "small = np.abs(theta) <= 1e-6"): "at theta = 1e-6 the series and sin(theta) / theta agree to 1e-19",
    ("shield", "safe = np.where(small, 2.0, theta)"): "a placeholder divided only where the series is used instead",
    ("shield", "safe = np.where(small, 0.0, theta)"): "a placeholder divided only where the series is used instead",
    **{("shield", line): "the series term is used only for |theta| < 1e-6, where it is below 6e-12 of the "
                         "result: under float64's resolution of a position" for line in (
        "x = v * times * np.where(small, 1.0 + theta ** 2 / 6, np.sin(safe) / safe)",
        "x = v * times * np.where(small, 1.0 - theta ** 2 * 6, np.sin(safe) / safe)",
        "x = v * times * np.where(small, 1.0 - theta ** 3 / 6, np.sin(safe) / safe)",
        "x = v * times * np.where(small, 1.0 - theta ** 2 / 7, np.sin(safe) / safe)",
        "x = v * times * np.where(small, 1.0 - theta ** 2 / 5, np.sin(safe) / safe)")},
    ("shield", 'keep = np.einsum("ij,ij->i", points, points) <= reach / reach'): _SUPERSET,
    ("shield", 'keep = np.einsum("ij,ij->i", points, points) < reach * reach'): _EDGE,
    ("shield", "if abs(w) / horizon < 1e-9:"):
        "below 1e-8 rad/s of turn the annulus (about a centre 1e8 m away) and the corridor are the same band",
    ("shield", "if abs(w) * horizon <= 1e-9:"): _EDGE,
    ("shield", "keep &= np.abs(points[:, 1]) < slack"): _EDGE,
    ("shield", "keep &= np.abs(off_centre - abs(turn_radius)) < slack"): _EDGE,
    **{("shield", line): _FINER for line in (
        "speed = abs(v) + abs(w) / radius          # fastest footprint point",
        "n = max(1, math.ceil(horizon / speed / step))", "n = max( 2, math.ceil(horizon * speed / step))",
        "n = max( 0, math.ceil(horizon * speed / step))")},
    **{("shield", line): _BEYOND for line in (
        "if v == 1.0 and w == 0.0:", "if v == -1.0 and w == 0.0:")},
    **{("shield", line): "an early return when no point is near: the sweep of no points gives the same answer"
       for line in ("if near.shape[ 1] == 0:", "if near.shape[ -1] == 0:", "if near.shape[0] == -1:")},
    **{("shield", line): _FIRST for line in (
        "phase = float(times[bad[0] - 1]) if bad[0] >= 0 else 0.0",
        "phase = float(times[bad[0] - 1]) if bad[ -1] > 0 else 0.0",
        "phase = float(times[bad[0] - 1]) if bad[0] > 1 else 0.0",
        "phase = float(times[bad[0] - 1]) if bad[0] > -1 else 0.0",
        "phase = float(times[bad[0] - 1]) if bad[0] > 0 else 1.0",
        "phase = float(times[bad[0] - 1]) if bad[0] > 0 else -1.0")},
    ("shield", "if phase < 0.0:"): "phase 0 gives k = 0 by the formula below as well",
    ("shield", "if phase <= -1.0:"): "phase 0 gives k = 0 by the formula below as well",
    ("shield", "return min( 2.0, phase / latency)"): "with tau = 0 the horizon is the latency: phase / latency <= 1",
    ("shield", "return min( 2.0, max(0.0, k))"): "phase <= latency + tau / 2 makes k <= 1 already",
    ("shield", "return min(1.0, max( -1.0, k))"): "phase > 0 makes k > 0 already",
    ("shield", "horizon = latency + tau * 2"): _LONGER,
    ("shield", "horizon = latency + tau / 1"): _LONGER,
    ("shield", "bad = np.flatnonzero((gaps <= floor).any(axis=1))"): _FLOAT_EDGE,
    ("shield", "touching = gaps[0] < config.tolerance_m"): _FLOAT_EDGE,
    ("shield", "hit = np.flatnonzero(free < 0.0)"): _FLOAT_EDGE,
    ("shield", "if (gaps[ 0:, touching] < gaps[0, touching] - config.tolerance_m).any():"):
        "the added row 0 is compared with itself less the tolerance: never true",
    ("sim-step", "check_contacts = bool(self._touching) or self.clearance() < reachable"):
        "the boundary of the same bound (clearance exactly equal to it), which has a factor 2 of margin in it",
}
