"""The progress helper (common/progress.py) and the bench's ETA estimate, without a terminal:
what a log file gets, and where the bench's estimate of each section comes from."""
from __future__ import annotations

import io
import json
import time

from common.progress import Progress
from wary.bench.stats import expected_seconds


class Clock:
    """The seconds a Progress reads, moved by the test: ETAs that no load can change."""

    def __init__(self):
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_a_log_gets_no_eta_before_the_first_step_and_resumed_steps_do_not_count():
    log, clock = io.StringIO(), Clock()
    bar = Progress("campaign", 10, "runs", stream=log, every_s=0.0, already=4, clock=clock)
    bar.update(4)
    assert "4/10 runs (40%)" in log.getvalue() and "ETA ?" in log.getvalue()
    clock.now += 2.0
    bar.update(5)
    # One fresh run in 2 s leaves five: an ETA of 10 s, not 5/5 of 2 s.
    last = log.getvalue().splitlines()[-1]
    assert "5/10 runs (50%)" in last and "0:02 elapsed" in last and "ETA 0:10" in last, last
    assert "[" not in last        # no bar in a log


def test_an_estimated_total_is_shown_as_a_percentage_only():
    log = io.StringIO()
    bar = Progress("wary bench", 120.0, stream=log, every_s=0.0, counted=False)
    bar.update(30.0, "[1/2 inference] start")
    assert log.getvalue().startswith("wary bench: 25%, ") and "120" not in log.getvalue()
    assert log.getvalue().rstrip().endswith("[1/2 inference] start")


def test_ticking_redraws_between_steps_with_the_work_done_so_far():
    log = io.StringIO()
    bar = Progress("work", 100.0, stream=log, every_s=0.0)
    bar.update(1.0, "a long step")
    seen = []
    with bar.ticking(lambda: seen.append(1) or 10.0 * len(seen), every_s=0.05):
        hang = time.monotonic() + 60     # what is asserted is the redraws, not their pace
        while len(seen) < 3 and time.monotonic() < hang:
            time.sleep(0.01)
    lines = log.getvalue().splitlines()
    assert len(lines) >= 4 and all(line.endswith("a long step") for line in lines)
    assert "10/100" in lines[1] and f"{10 * len(seen)}/100" in lines[-1]
    count = len(lines)
    time.sleep(0.15)
    assert len(log.getvalue().splitlines()) == count   # the ticker ended with the block


def _result(folder, name, started, quick, sections):
    (folder / name).write_text(json.dumps({"started": started, "quick": quick, "sections": sections}))


def test_the_bench_expects_each_section_to_take_as_long_as_in_its_newest_result_of_the_same_plan(tmp_path):
    _result(tmp_path, "old.json", "2026-01-01T00-00-00", False, {"latency": {"wall_s": 100.0}, "fleet": {"wall_s": 20.0}})
    _result(tmp_path, "new.json", "2026-02-01T00-00-00", False, {"latency": {"wall_s": 140.0},
                                                                  "fleet": {"error": "x", "wall_s": 1.0}})
    _result(tmp_path, "quick.json", "2026-03-01T00-00-00", True, {"latency": {"wall_s": 3.0}})
    (tmp_path / "broken.json").write_text("{not json")
    (tmp_path / "other.json").write_text(json.dumps([1, 2]))
    full = expected_seconds(["latency", "fleet", "training"], tmp_path, quick=False, fallback=60.0)
    # latency from the newer run; fleet from the older (the newer one's failed); training: none has it.
    assert full == {"latency": 140.0, "fleet": 20.0, "training": 60.0}
    assert expected_seconds(["latency"], tmp_path, quick=True, fallback=10.0) == {"latency": 3.0}
    assert expected_seconds(["latency"], tmp_path / "missing", quick=True, fallback=10.0) == {"latency": 10.0}


def test_no_eta_is_extrapolated_from_a_sliver_of_the_work():
    # The bench's bar a moment into its first section: 0.001 of 600 expected seconds done.
    log, clock = io.StringIO(), Clock()
    bar = Progress("wary bench", 600.0, stream=log, every_s=0.0, counted=False, clock=clock)
    bar.update(0.001, "[1/10 floor] start")
    assert "ETA ?" in log.getvalue(), log.getvalue()
    clock.now += 1.0
    bar.update(60.0, "[2/10 inference] start")   # a tenth of it in 1 s: a real estimate
    assert "ETA 0:09" in log.getvalue().splitlines()[-1], log.getvalue()


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_on_an_80_column_terminal_the_bar_gives_way_and_the_eta_shows(monkeypatch):
    monkeypatch.setenv("COLUMNS", "80")
    out, clock = Terminal(), Clock()
    bar = Progress("wary collect", 3, "simulated s", stream=out, clock=clock)
    clock.now += 2.0
    bar.update(1.5, "run 1/1")
    frame = out.getvalue().split("\r\x1b[K")[-1]
    assert len(frame) <= 79 and frame.startswith("[") and "] wary collect: 2/3 simulated s (50%)" in frame, frame
    assert frame.endswith("ETA 0:02  run 1/1"), frame
    monkeypatch.setenv("COLUMNS", "200")     # room enough: the whole 24-cell bar
    bar.update(3)
    assert out.getvalue().split("\r\x1b[K")[-1].startswith("[" + "#" * 24 + "] wary collect: 3/3"), out.getvalue()
