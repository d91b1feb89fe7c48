"""Ctrl-C and SIGTERM of every kind of command (issue 29, item 3; docs/cli.md): real processes
signalled mid-run; the status the shell gives a signalled tool (130 for SIGINT, 143 for
SIGTERM), one last line saying what was kept and where, the run's summary saying
`"interrupted": true`, the recording closed and indexed (read back with the mcap package's
own reader), and what later reads the run saying it is partial.

The expected values are the issue's, not read from the code under test."""
from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from tests.conftest import ROOT
from tests.test_cli_errors import demonstrations

STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}
# Long enough that no run ends before it is signalled: a signal, not the duration, ends it.
LONG_S = "3000"


def start(tmp_path: Path, *argv) -> tuple[subprocess.Popen, Path, Path]:
    """`wary ARGV` as a process of its own; its stdout and stderr go to files."""
    out, err = tmp_path / "stdout.txt", tmp_path / "stderr.txt"
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", *map(str, argv)], cwd=ROOT,
                            stdout=out.open("w"), stderr=err.open("w"))
    return proc, out, err


def wait_for(proc: subprocess.Popen, ready, what: str, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not ready():
        assert proc.poll() is None, f"ended with {proc.returncode} before {what}"
        assert time.monotonic() < end, f"no {what} within {timeout:g} s"
        time.sleep(0.1)


def recording_grew(path: Path):
    """True once the recorder has flushed a chunk of messages into `path`."""
    return lambda: path.exists() and path.stat().st_size > 4096


def interrupt(proc: subprocess.Popen, signum: int, err: Path) -> tuple[int, str]:
    proc.send_signal(signum)
    code = proc.wait(timeout=60)
    return code, err.read_text().strip().splitlines()[-1]


def readable_and_indexed(path: Path) -> int:
    """The messages of an MCAP file that has its summary section (it was closed, not cut)."""
    with path.open("rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None, f"{path} has no summary: not closed"
    return summary.statistics.message_count


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_collect_stopped_by_a_signal_keeps_a_closed_recording_marked_interrupted(tmp_path, signum):
    out = tmp_path / "demos"
    proc, _, err = start(tmp_path, "collect", "--duration", LONG_S, "--spawns", "2", "--out", out)
    wait_for(proc, recording_grew(out / "run-00" / "run.mcap"), "recorded messages")
    code, last = interrupt(proc, signum, err)
    name = signal.Signals(signum).name
    assert code == STATUS[signum] and last.startswith(f"wary collect: interrupted ({name})"), last
    assert str(out) in last
    summary = json.loads((out / "run-00" / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["signal"] == name
    record = json.loads((out / "collect.json").read_text())
    assert record["interrupted"] is True and record["runs"] == []      # no run was whole
    assert readable_and_indexed(out / "run-00" / "run.mcap") > 0
    assert not (out / "run-01").exists()


def cut_run(tmp_path: Path) -> Path:
    """A run folder as the launcher leaves one after Ctrl-C: its recording and a summary.json
    that says "interrupted": true (the issue's words)."""
    recording = demonstrations(tmp_path / "run" / "run.mcap")
    (recording.parent / "summary.json").write_text(json.dumps({"interrupted": True, "signal": "SIGINT"}))
    return recording


@pytest.mark.parametrize("argv", [
    ["train", "REC", "--out", "TMP/model.pt", "--epochs", "1", "--cache", "TMP/cache"],
    ["export", "REC", "--foxglove", "TMP/fox.mcap"],
    ["replay", "REC", "--save", "TMP/run.rrd"],
])
def test_what_reads_an_interrupted_run_says_it_is_partial(tmp_path, argv):
    recording = cut_run(tmp_path)
    before = hashlib.sha256(recording.read_bytes()).hexdigest()
    done = subprocess.run([sys.executable, "-m", "wary.cli",
                           *[str(recording) if a == "REC" else a.replace("TMP", str(tmp_path)) for a in argv]],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    notes = [line for line in done.stderr.splitlines() if line.startswith(f"wary {argv[0]}: note: ")]
    assert len(notes) == 1 and "partial" in notes[0] and "SIGINT" in notes[0] and str(recording) in notes[0], \
        done.stderr
    assert hashlib.sha256(recording.read_bytes()).hexdigest() == before


def test_ctrl_c_of_train_writes_nothing_and_says_so(tmp_path):
    recording = demonstrations(tmp_path / "run.mcap")
    model = tmp_path / "model.pt"
    proc, out, err = start(tmp_path, "train", recording, "--out", model, "--epochs", "1000000",
                           "--cache", tmp_path / "cache")
    wait_for(proc, lambda: "samples from" in out.read_text(), "training")
    code, last = interrupt(proc, signal.SIGINT, err)
    assert code == 130 and last.startswith("wary train: interrupted (SIGINT)") and "nothing written" in last, last
    assert not model.exists()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_stress_stopped_by_a_signal_says_how_to_resume(tmp_path, signum):
    out = tmp_path / "stress"
    proc, _, err = start(tmp_path, "stress", "--quick", "--workers", "1", "--out", out)
    wait_for(proc, lambda: (out / "worlds").exists(), "the runs")
    time.sleep(1.0)
    code, last = interrupt(proc, signum, err)
    name = signal.Signals(signum).name
    assert code == STATUS[signum] and last.startswith(f"wary stress: interrupted ({name})"), last
    assert "journal" in last and "same command resumes" in last
    assert not (out / "results.csv").exists()


def test_ctrl_c_of_dagger_records_the_round_as_interrupted_and_says_how_to_go_on(tmp_path):
    data = demonstrations(tmp_path / "demos" / "run.mcap")
    out = tmp_path / "dagger"
    proc, _, err = start(tmp_path, "dagger", "--data", data, "--model", ROOT / "models" / "seed-phase2.5.pt",
                         "--duration", LONG_S, "--out", out, "--cache", tmp_path / "cache")
    run = out / "round-1" / "run-00"
    wait_for(proc, recording_grew(run / "run.mcap"), "recorded messages")
    code, last = interrupt(proc, signal.SIGINT, err)
    assert code == 130 and last.startswith("wary dagger: interrupted (SIGINT)") and "to go on" in last, last
    assert json.loads((out / "dagger.json").read_text())["interrupted"] is True
    assert json.loads((run / "summary.json").read_text())["interrupted"] is True
    assert readable_and_indexed(run / "run.mcap") > 0
    assert not (out / "round-1" / "model.pt").exists()


def test_ctrl_c_of_soak_records_it_as_interrupted(tmp_path):
    out = tmp_path / "soaks"
    proc, _, err = start(tmp_path, "soak", "--minutes", "60", "--episode", "600", "--robot", "soakint",
                         "--out", out)
    wait_for(proc, lambda: any(out.glob("*/sim.log")), "the first episode")
    time.sleep(2.0)
    code, last = interrupt(proc, signal.SIGINT, err)
    assert code == 130 and last.startswith("wary soak: interrupted (SIGINT)"), last
    [soak] = out.glob("*/soak.json")
    assert json.loads(soak.read_text())["interrupted"] is True and str(soak) in last


def test_sigterm_of_campaign_stops_its_pool_and_says_the_same_command_resumes(tmp_path):
    out = tmp_path / "campaign"
    proc, _, err = start(tmp_path, "campaign", "--worlds", "turtlebot3_world", "--policy", "straight",
                         "--seeds", "0-1", "--duration", LONG_S, "--spawns", "1", "--workers", "1", "--out", out)
    wait_for(proc, lambda: any(recording_grew(p)() for p in out.rglob("run.mcap")), "a run's recorded messages")
    code, last = interrupt(proc, signal.SIGTERM, err)
    assert code == 143 and last.startswith("wary campaign: interrupted (SIGTERM)"), last
    assert "the same command resumes" in last
    assert not (out / "results.csv").exists()


def test_an_interrupted_dagger_names_the_command_that_goes_on_from_its_last_whole_round(tmp_path):
    import argparse

    from wary.dagger import how_to_go_on

    args = argparse.Namespace(data=["data/phase1"], rounds=3)
    record = {"rounds": [{"round": 1, "labels_file": "out/round-1/labels.npz",
                          "model": {"path": "out/round-1/model.pt"}}]}
    said = how_to_go_on(args, Path("out"), record)
    assert "1 whole round(s) of 3" in said
    assert "--data data/phase1 out/round-1/labels.npz --model out/round-1/model.pt --rounds 2" in said
