"""Every command's terminal path: what a person sees at a terminal (isatty() true), run under
a pseudo-terminal. The rest of the suite pipes output, which takes the other branch."""
from __future__ import annotations

import json
import sys

import pytest

from tests.conftest import in_terminal
from tests.test_trainer import toy
from wary.cli import COMMANDS


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_command_s_help_in_a_terminal(command):
    code, out = in_terminal([sys.executable, "-m", "wary.cli", command, "--help"])
    assert code == 0 and f"wary {command}" in out and "Traceback" not in out, out[-2000:]


def test_train_in_a_terminal_shows_a_progress_bar_and_writes_the_model(tmp_path):
    data = tmp_path / "toy.npz"
    toy(64).save(data)
    model = tmp_path / "m.pt"
    code, out = in_terminal([sys.executable, "-m", "wary.cli", "train", str(data), "--out", str(model),
                             "--epochs", "3", "--cache", str(tmp_path / "cache")])
    assert code == 0 and "Traceback" not in out, out[-3000:]
    assert "3/3" in out and "epoch" in out      # the bar reached its end
    assert model.is_file() and f"wrote {model}" in out


def test_bench_in_a_terminal_rewrites_one_status_line(tmp_path):
    out_file = tmp_path / "b.json"
    code, out = in_terminal([sys.executable, "-m", "wary.cli", "bench", "--quick", "--only", "inference",
                             "--out", str(out_file)], timeout=300)
    assert code == 0 and "Traceback" not in out, out[-3000:]
    assert "\r\x1b[K[" in out and "[1/1 inference]" in out and "ETA" in out   # one bar, rewritten in place
    assert "mc_t20_ms" in json.loads(out_file.read_text())["sections"]["inference"]["figures"]


def test_up_in_a_terminal_rewrites_its_status_line_in_place(tmp_path):
    config = tmp_path / "expert.yaml"
    config.write_text("sim: {drive: expert}\n")
    # In real time (not lockstep): a lockstep run of 3 s can end inside one status period.
    code, out = in_terminal([sys.executable, "-m", "wary.cli", "up", "--out", str(tmp_path / "runs"),
                             "--duration", "3", "--robot", "upterm", "--only", "expert,sim", "--config", str(config)],
                            timeout=180)
    assert code == 0 and "Traceback" not in out, out[-3000:]
    # Rewritten in place (erase the line, write it again), not a line per update.
    assert out.count("\r\x1b[Kwary    | sim ") >= 2, out[-3000:]
    assert "wary up: run summary" in out and "real-time factor" in out


def test_collect_in_a_terminal_shows_a_bar_with_an_eta(tmp_path):
    code, out = in_terminal([sys.executable, "-m", "wary.cli", "collect", "--duration", "3", "--robot", "colterm",
                             "--out", str(tmp_path / "demo")], timeout=180)
    assert code == 0 and "Traceback" not in out, out[-3000:]
    assert "\r\x1b[K[" in out and "ETA" in out and "3/3 simulated s (100%)" in out, out[-3000:]
