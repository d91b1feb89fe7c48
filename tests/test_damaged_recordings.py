"""A recording that is damaged, as every command that reads one meets it (docs/cli.md): an
empty or bit-flipped MCAP is a file the command names that cannot be used, one line and
status 2 from `replay`, `train` and `export` alike; a cut one (its recorder killed) is read
up to its last complete chunk with one warning line of the command's own, not Python's
`file:line` and a line of code."""
from __future__ import annotations

import subprocess
import sys

import pytest

from tests.conftest import ROOT
from tests.test_replay import write_run


def wary(*argv, cwd=ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wary.cli", *map(str, argv)], cwd=cwd, capture_output=True,
                          text=True, timeout=300)


def commands(recording, tmp_path) -> dict[str, list]:
    """Each command that reads `recording`, writing only under tmp_path."""
    return {"replay": ["replay", recording, "--save", tmp_path / "out.rrd"],
            "train": ["train", recording, "--out", tmp_path / "out.pt", "--epochs", "1", "--cache", tmp_path / "cache"],
            "export": ["export", recording, "--foxglove", tmp_path / "out_fox.mcap"],
            "export --rosbag2": ["export", recording, "--rosbag2", tmp_path / "out_bag"]}


def damaged(tmp_path, how: str):
    run = tmp_path / "run.mcap"
    write_run(run, n=60)
    data = bytearray(run.read_bytes())
    if how == "empty":
        data = bytearray()
    elif how == "bit-flipped":
        for i in range(200, len(data) - 200, 499):   # inside the chunks, past the magic and header
            data[i] ^= 0x10
    else:
        data = data[:len(data) * 2 // 3]
    bad = tmp_path / f"{how}.mcap"
    bad.write_bytes(bytes(data))
    run.unlink()
    return bad


@pytest.mark.parametrize("how, says", [("empty", "not an MCAP file"), ("bit-flipped", "corrupted near byte")])
@pytest.mark.parametrize("command", ["replay", "train", "export", "export --rosbag2"])
def test_an_empty_or_bit_flipped_recording_is_one_line_and_status_2(tmp_path, how, says, command):
    bad = damaged(tmp_path, how)
    done = wary(*commands(bad, tmp_path)[command])
    prog = "wary " + command.split()[0]
    assert done.returncode == 2, (done.returncode, done.stderr)
    lines = done.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"{prog}: error: {bad}: ") and says in lines[0], done.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "cache") == [bad.name], "nothing written"


@pytest.mark.parametrize("command", ["train", "export", "export --rosbag2"])
def test_a_cut_recording_is_read_with_one_warning_line_of_the_commands_own(tmp_path, command):
    cut = damaged(tmp_path, "cut")
    done = wary(*commands(cut, tmp_path)[command])
    prog = "wary " + command.split()[0]
    assert done.returncode == 0, done.stderr
    warned = [line for line in done.stderr.splitlines() if "truncated" in line or "Warning" in line]
    assert len(warned) == 1 and warned[0].startswith(f"{prog}: warning: {cut}: truncated after "), done.stderr
    assert ".py:" not in done.stderr and "read_messages(" not in done.stderr, done.stderr
