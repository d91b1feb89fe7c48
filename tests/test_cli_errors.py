"""The CLI's one error convention and its checks before any work (issue 29, items 1, 2, 4, 5;
docs/cli.md): usage errors exit 2, failures 1, each one line `wary <command>: error: ...`;
no command writes over its inputs; every output place is checked first; a bad endpoint is
one line, with what was tried, within a few seconds.

The expected statuses and words are the issue's, not read from the code under test."""
from __future__ import annotations

import hashlib
import math
import os
import socket
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from common.messages import EPISODE, EXPERT, SCAN, pack_ranges
from services.recorder.recorder import RunFile, publish_time
from tests.conftest import ROOT
from wary import cli

USAGE, FAILURE = 2, 1


def demonstrations(path, ticks: int = 40):
    """A recording of `ticks` scans, each with the expert's label of its seq (robot tb3)."""
    import msgpack

    path.parent.mkdir(parents=True, exist_ok=True)
    f = RunFile(str(path), {"test": "cli-errors"})

    def put(topic, payload, t):
        f.write(f"nav/tb3/{topic}", int(t * 1e9), publish_time(msgpack.unpackb(payload), int(t * 1e9)), payload)

    put("episode", EPISODE.encode({"event": "start", "stamp": 0.0, "world": "empty", "seed": 0,
                                   "reason": "start"}), 0.0)
    rng = np.random.default_rng(0)
    for seq in range(ticks):
        stamp = 0.2 * seq
        ranges = rng.uniform(0.2, 3.0, 360).astype(np.float32)
        put("scan", SCAN.encode({"seq": seq, "stamp": stamp, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
                                 "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(ranges)}), stamp)
        put("expert", EXPERT.encode({"seq": seq, "stamp": stamp, "v": 0.2, "w": float(ranges[0] - 1.5)}), stamp + 0.01)
    f.close()
    return path


def sha256(path) -> str:
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def wary(capsys, *argv: str) -> tuple[int, list[str]]:
    """`wary ARGV` in this process: its exit status and its stderr's lines."""
    code = cli.main([str(a) for a in argv])
    return code, capsys.readouterr().err.strip().splitlines()


def one_error_line(lines: list[str], command: str) -> str:
    assert len(lines) == 1 and lines[0].startswith(f"wary {command}: error: "), lines
    assert "Traceback" not in lines[0]
    return lines[0]


# -- item 1: no command writes over one of its inputs ------------------------------------------

@pytest.mark.parametrize("how", ["same path", "symbolic link", "hard link", "folder holding it"])
def test_train_refuses_to_write_its_model_over_its_input_recording(tmp_path, capsys, how):
    recording = demonstrations(tmp_path / "demos" / "run.mcap")
    before = sha256(recording)
    out = {"same path": recording, "symbolic link": tmp_path / "link.mcap", "hard link": tmp_path / "hard.mcap",
           "folder holding it": tmp_path / "demos"}[how]
    if how == "symbolic link":
        out.symlink_to(recording)
    elif how == "hard link":
        os.link(recording, out)
    inputs = [tmp_path / "demos"] if how == "folder holding it" else [recording]
    code, lines = wary(capsys, "train", *inputs, "--out", out)
    line = one_error_line(lines, "train")
    assert code == USAGE and str(out) in line and "run.mcap" in line, line
    assert sha256(recording) == before


def test_dagger_and_export_refuse_to_write_over_their_inputs(tmp_path, capsys):
    recording = demonstrations(tmp_path / "demos" / "run.mcap")
    before = sha256(recording)
    code, lines = wary(capsys, "dagger", "--data", recording, "--final", recording, "--out", tmp_path / "d")
    assert code == USAGE and "--final" in one_error_line(lines, "dagger")
    labels = tmp_path / "earlier" / "round-1" / "labels.npz"      # a round folder dagger --out replaces
    labels.parent.mkdir(parents=True)
    labels.write_bytes(b"labels of an earlier dagger")
    code, lines = wary(capsys, "dagger", "--data", recording, labels, "--out", tmp_path / "earlier")
    assert code == USAGE and "labels.npz" in one_error_line(lines, "dagger")
    assert labels.read_bytes() == b"labels of an earlier dagger"
    os.link(recording, tmp_path / "hard.mcap")
    code, lines = wary(capsys, "export", recording, "--foxglove", tmp_path / "hard.mcap", "--overwrite")
    assert code == USAGE and "hard.mcap" in one_error_line(lines, "export")
    assert sha256(recording) == before and not (tmp_path / "d").exists()


# -- item 2: every output place is checked before the run ----------------------------------------

@pytest.mark.parametrize("argv", [
    ["collect", "--duration", "1", "--out", "FILE/d"],
    ["up", "--duration", "1", "--out", "FILE/r"],
    ["up", "--duration", "1", "--runs", "FILE/r"],        # the deprecated name, checked the same
    ["soak", "--minutes", "1", "--out", "FILE/r"],
    ["train", "REC", "--out", "FILE/m.pt"],
    ["dagger", "--data", "REC", "--out", "FILE/d"],
    ["stress", "--quick", "--out", "FILE/s"],
    ["campaign", "--out", "FILE/c"],
    ["reproduce", "--quick", "--out", "FILE/r"],
    ["export", "REC", "--foxglove", "FILE/x.mcap"],
    ["replay", "REC", "--save", "FILE/x.rrd"],
])
def test_an_output_place_under_a_regular_file_is_one_line_and_status_2(tmp_path, capsys, argv):
    afile = tmp_path / "afile"
    afile.write_text("a file, not a folder\n")
    recording = demonstrations(tmp_path / "rec.mcap")
    before = {p.name for p in tmp_path.iterdir()}
    code, lines = wary(capsys, *[str(recording) if a == "REC" else a.replace("FILE", str(afile)) for a in argv])
    lines = [line for line in lines if "is deprecated, write --out" not in line]
    line = one_error_line(lines, argv[0])
    assert code == USAGE and str(afile) in line and "is a file" in line, line
    assert {p.name for p in tmp_path.iterdir()} == before and afile.read_text() == "a file, not a folder\n"


def test_an_output_folder_that_is_a_file_and_a_model_file_that_is_a_folder(tmp_path, capsys):
    recording = demonstrations(tmp_path / "rec.mcap")
    (tmp_path / "afile").write_text("x")
    code, lines = wary(capsys, "collect", "--duration", "1", "--out", tmp_path / "afile")
    assert code == USAGE and "not a folder" in one_error_line(lines, "collect")
    (tmp_path / "models").mkdir()
    code, lines = wary(capsys, "train", recording, "--out", tmp_path / "models")
    assert code == USAGE and "not a file" in one_error_line(lines, "train")


def test_a_run_larger_than_the_free_space_is_refused_before_it_starts(tmp_path, capsys):
    code, lines = wary(capsys, "collect", "--duration", "1e12", "--out", tmp_path / "big")
    line = one_error_line(lines, "collect")
    assert code == USAGE and "MiB" in line and "free" in line and not (tmp_path / "big").exists(), line


def test_an_output_place_that_is_not_writable_is_refused():
    """As a user without root (root writes anywhere: then the command runs as `nobody`)."""
    import tempfile

    with tempfile.TemporaryDirectory() as place:
        os.chmod(place, 0o755)
        locked = os.path.join(place, "locked")
        os.mkdir(locked, 0o555)
        as_user = ["setpriv", "--reuid=65534", "--regid=65534", "--clear-groups"] if os.geteuid() == 0 else []
        done = subprocess.run([*as_user, sys.executable, "-m", "wary.cli", "collect", "--duration", "1",
                               "--out", os.path.join(locked, "d")], cwd=ROOT, capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == USAGE, done.stderr
        assert "not writable" in one_error_line(done.stderr.strip().splitlines(), "collect")
        assert os.listdir(locked) == []


def test_runs_is_a_deprecated_name_of_out(capsys):
    args = cli.build_parser("soak").parse_args(["soak", "--minutes", "1", "--runs", "somewhere"])
    assert args.out == "somewhere"
    assert "--runs is deprecated, write --out" in capsys.readouterr().err


# -- item 4: one error convention ------------------------------------------------------------------

def test_an_argparse_error_is_one_line_with_status_2(capsys):
    code, lines = wary(capsys, "train")
    assert code == USAGE and "wary train --help" in one_error_line(lines, "train")


def test_an_unexpected_failure_is_one_line_and_debug_shows_the_traceback(capsys, monkeypatch):
    from wary import status as status_command

    def broken(args):
        raise ZeroDivisionError("something deep inside")

    monkeypatch.setattr(status_command, "run", broken)
    code, lines = wary(capsys, "status")
    assert code == FAILURE and "something deep inside" in one_error_line(lines, "status")
    code, lines = wary(capsys, "--debug", "status")
    assert code == FAILURE and any(line.startswith("Traceback") for line in lines)
    assert lines[-1].startswith("wary status: error: ")


# -- item 5: bad endpoints and a missing router ------------------------------------------------------

def joined(endpoint: str, command: str = "topics") -> tuple[int, list[str], float]:
    """`wary COMMAND` with NAV_CONNECT=endpoint, as a process: status, stderr lines, seconds."""
    t0 = time.monotonic()
    done = subprocess.run([sys.executable, "-m", "wary.cli", command], cwd=ROOT, capture_output=True, text=True,
                          timeout=60, env={**os.environ, "NAV_CONNECT": endpoint})
    return done.returncode, done.stderr.strip().splitlines(), time.monotonic() - t0


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("endpoint, status, says", [
    ("garbage", USAGE, "not an endpoint"),
    ("tcp/127.0.0.1:99999", USAGE, "port 1-65535"),
    ("tcp/127.0.0.1:PORT", FAILURE, "nothing listens on port PORT"),
    ("unixsock-stream//nonexistent/zenoh.sock", FAILURE, "no such socket file"),
])
def test_a_bad_endpoint_is_one_line_naming_what_was_tried_at_once(endpoint, status, says):
    port = str(free_port())
    endpoint, says = endpoint.replace("PORT", port), says.replace("PORT", port)
    code, lines, seconds = joined(endpoint)
    line = one_error_line(lines, "topics")
    assert code == status and endpoint in line and says in line, line
    assert seconds < 10, seconds       # the interpreter's start-up and the imports, no waiting


def test_a_refused_tls_handshake_is_one_line_within_a_few_seconds():
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(8)
    listener.settimeout(0.2)
    stop = threading.Event()

    def refuse():       # answers every connection with bytes that are no TLS
        while not stop.is_set():
            try:
                conn, _ = listener.accept()
            except OSError:
                continue
            conn.sendall(b"HTTP/1.0 400 Bad Request\r\n\r\n")
            conn.close()

    threading.Thread(target=refuse, daemon=True).start()
    try:
        endpoint = f"tls/127.0.0.1:{listener.getsockname()[1]}"
        code, lines, seconds = joined(endpoint, "status")
    finally:
        stop.set()
        listener.close()
    line = one_error_line(lines, "status")
    assert code == FAILURE and endpoint in line and "TLS handshake" in line, line
    assert seconds < 15, seconds


def test_a_listen_endpoint_may_ask_for_any_free_port_a_connect_endpoint_may_not():
    from common.bus import check_endpoint
    check_endpoint("tcp/127.0.0.1:0", "--listen", listen=True)      # compose's health checks listen so
    with pytest.raises(SystemExit, match="port 1-65535"):
        check_endpoint("tcp/127.0.0.1:0", "--connect")
