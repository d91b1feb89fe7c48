"""`wary replay`: a recording into a rerun file (read back with rerun's own reader), and back
onto a real Zenoh bus."""
from __future__ import annotations

import math
import signal
import struct
import subprocess
import sys
import time

import msgpack
import pytest

from common.recording import read_messages
from services.recorder.recorder import RunFile
from tests.conftest import ROOT

N = 25  # control ticks in the synthetic run
ROBOT = "tb3"


def write_run(path, n=N) -> dict[str, int]:
    """A run as the recorder writes it (its own writer), every contract topic; counts per topic."""
    f = RunFile(str(path), {"robot": ROBOT})
    counts: dict[str, int] = {}
    log_time = 1_700_000_000_000_000_000

    def put(topic, msg):
        nonlocal log_time
        log_time += 10_000_000
        key = "nav/model" if topic == "model" else f"nav/{ROBOT}/{topic}"
        stamp = msg.get("stamp")
        f.write(key, log_time, round(stamp * 1e9) if stamp is not None else log_time, msgpack.packb(msg))
        counts[topic] = counts.get(topic, 0) + 1

    put("episode", {"event": "start", "stamp": 0.0, "world": "turtlebot3_world", "seed": 1, "reason": ""})
    for seq in range(n):
        stamp = seq * 0.2
        ranges = [0.2 + 0.01 * (i % 300) for i in range(360)]
        ranges[5], ranges[6] = math.inf, math.nan
        put("scan", {"seq": seq, "stamp": stamp, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
                     "range_min": 0.12, "range_max": 3.5, "ranges": struct.pack("<360f", *ranges)})
        put("odom", {"seq": seq, "stamp": stamp, "x": -1.5 + 0.04 * seq, "y": 0.0, "yaw": 0.1 * seq,
                     "v": 0.2, "w": 0.5, "clearance": 0.3})
        put("policy", {"seq": seq, "stamp": stamp, "v": 0.2, "w": 0.5, "sigma_v": 0.05, "sigma_w": 0.1,
                       "u": math.hypot(0.05, 0.1), "samples": 20, "model": "m", "infer_ms": 3.0})
        put("risk", {"seq": seq, "stamp": stamp, "risk": 0.1, "level": "low", "min_range": 0.2,
                     "bearing": 0.0, "profile": "paper"})
        put("expert", {"seq": seq, "stamp": stamp, "v": 0.18, "w": 0.4})
        reason = "stale" if seq == 7 else "ok"
        put("cmd_vel", {"seq": seq, "stamp": stamp, "v": 0.0 if reason == "stale" else 0.16,
                        "w": 0.0 if reason == "stale" else 0.4, "alpha": 0.0 if reason == "stale" else 0.8,
                        "unc_level": "medium", "risk_level": "low", "reason": reason,
                        "v_policy": 0.2, "w_policy": 0.5})
        if seq == 12:
            put("collision", {"seq": seq, "stamp": stamp, "x": -1.0, "y": 0.0, "other": "pillar"})
    put("model", {"model": "m2", "path": "/tmp/m2.pt", "sha256": "00", "metrics": {}})
    put("episode", {"event": "end", "stamp": (n - 1) * 0.2, "world": "turtlebot3_world", "seed": 1,
                    "reason": "duration"})
    f.close()
    return counts


def rrd_rows(path) -> dict[str, int]:
    """Rows per entity on the sim_time timeline (static rows, blueprint and properties left out)."""
    from rerun.chunk import RrdReader
    rows: dict[str, int] = {}
    for chunk in RrdReader(str(path)).stream().to_chunks():
        if "sim_time" not in chunk.to_record_batch().schema.names:
            continue
        rows[chunk.entity_path] = rows.get(chunk.entity_path, 0) + chunk.num_rows
    return rows


def wary(*args, timeout=120):
    return subprocess.run([sys.executable, "-m", "wary.cli", "replay", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def test_replay_to_rrd_entities_and_rows(tmp_path):
    run = tmp_path / "run.mcap"
    counts = write_run(run)
    proc = wary(str(run))
    assert proc.returncode == 0, proc.stderr
    rrd = tmp_path / "run.rrd"  # the default: beside the input, same stem
    assert f"wrote {rrd}" in proc.stderr
    rows = rrd_rows(rrd)
    r = ROBOT
    assert rows[f"/world/{r}/scan"] == counts["scan"]  # every scan drawn at its odom's pose
    assert rows[f"/world/{r}/robot"] == counts["odom"]
    assert rows[f"/world/{r}/collisions"] == counts["collision"] + 1  # cleared at the episode start
    for series, topic in [("v/{r}/policy", "policy"), ("v/{r}/final", "cmd_vel"), ("v/{r}/expert", "expert"),
                          ("w/{r}/final", "cmd_vel"), ("u/{r}/u", "policy"), ("u/{r}/high", "policy"),
                          ("sigma/{r}/sigma_v", "policy"), ("risk/{r}/R", "risk"),
                          ("alpha/{r}/alpha", "cmd_vel")]:
        assert rows["/plots/" + series.format(r=r)] == counts[topic], series
    # episode start and end, one collision, one stale command, the model
    assert rows["/events"] == 2 + 1 + 1 + 1
    assert rows["/world/obstacles"] == 1


def test_replay_filters_and_clear_errors(tmp_path):
    run = tmp_path / "run.mcap"
    counts = write_run(run)
    out = tmp_path / "only.rrd"
    proc = wary(str(run), "--save", str(out), "--keys", f"nav/{ROBOT}/cmd_vel", "--start", "1.0")
    assert proc.returncode == 0, proc.stderr
    rows = rrd_rows(out)
    assert rows[f"/plots/alpha/{ROBOT}/alpha"] == counts["cmd_vel"] - 5
    assert not any(path.startswith("/world") for path in rows)
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"definitely not mcap")
    proc = wary(str(bad))
    assert proc.returncode == 2 and f"{bad}: not an MCAP file" in proc.stderr


def test_truncated_recording_replays_with_a_warning(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    data = run.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[:len(data) * 2 // 3])
    proc = wary(str(cut))
    assert proc.returncode == 0 and "warning:" in proc.stderr and "truncated" in proc.stderr, proc.stderr
    assert proc.stderr.count("warning:") == 1, proc.stderr     # the file is read three times, warned once


def test_a_recording_cut_before_its_first_chunk_is_an_error_and_leaves_no_file(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(run.read_bytes()[:1024])
    proc = wary(str(cut))
    errors = [line for line in proc.stderr.splitlines() if line.startswith("wary replay: error:")]
    assert proc.returncode == 1 and len(errors) == 1 and "cut before its first complete chunk" in errors[0], proc.stderr
    assert proc.stderr.count("warning:") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cut.mcap", "run.mcap"], "no .rrd, empty or not"


def test_into_stack_republishes_in_order_byte_exact(bus, tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    scans = bus.listen(f"nav/{ROBOT}/scan")
    odoms = bus.listen(f"nav/{ROBOT}/odom")
    proc = wary(str(run), "--into-stack", "--keys", f"nav/{ROBOT}/scan", "--speed", "20",
                "--connect", bus.endpoint)
    assert proc.returncode == 0, proc.stderr
    want = [r.data for r in read_messages(run, keys=f"nav/{ROBOT}/scan")]
    got = []
    while len(got) < len(want):
        try:
            got.append(scans.get(timeout=5)[2])
        except Exception:
            break
    assert got == want
    assert odoms.empty(), "only the keys asked for"


def test_into_stack_lockstep_waits_for_each_answer(bus, tmp_path):
    """--speed 0: the next scan only after the answer to the previous one (here: this test)."""
    run = tmp_path / "run.mcap"
    write_run(run, n=8)
    scans = bus.listen(f"nav/{ROBOT}/scan")
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "replay", str(run), "--into-stack",
                             "--speed", "0", "--answer", "risk", "--answer-timeout", "30",
                             "--connect", bus.endpoint], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    seen = []
    for _ in range(8):
        _, msg, _ = scans.get(timeout=30)
        seen.append(msg["seq"])
        time.sleep(0.05)
        assert scans.empty(), "no scan before the previous one was answered"
        bus.put(f"nav/{ROBOT}/risk", {"seq": msg["seq"], "stamp": msg["stamp"]})
    assert proc.wait(timeout=30) == 0, proc.stderr.read()
    assert seen == list(range(8))
    assert "not answered" not in proc.stderr.read()


# -- replay never destroys a file -----------------------------------------------------------

def test_an_output_that_is_the_input_is_refused_and_the_recording_kept(tmp_path):
    run = tmp_path / "copy.mcap"
    write_run(run)
    before = run.read_bytes()
    proc = wary(str(run), "--save", str(run))
    assert proc.returncode != 0 and "would overwrite the recording" in proc.stderr, proc.stderr
    assert run.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["copy.mcap"]


def test_replaying_an_rrd_leaves_it_as_it_was(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    assert wary(str(run)).returncode == 0
    rrd = tmp_path / "run.rrd"
    before = rrd.read_bytes()
    proc = wary(str(rrd))        # its default output, run.rrd, is the input itself
    assert proc.returncode != 0 and len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    assert rrd.read_bytes() == before


def test_a_failed_replay_leaves_no_file_and_an_existing_output_untouched(tmp_path):
    bad = tmp_path / "bad.mcap"
    bad.write_bytes(b"not an mcap file at all" * 100)
    proc = wary(str(bad))
    assert proc.returncode != 0 and str(bad) in proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.mcap"], "no .rrd, no temporary file"
    kept = tmp_path / "kept.rrd"
    kept.write_bytes(b"an earlier replay")
    assert wary(str(bad), "--save", str(kept)).returncode != 0
    assert kept.read_bytes() == b"an earlier replay"


def test_spawn_without_a_display_says_so_in_one_line_at_once(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    env = {k: v for k, v in __import__("os").environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    t0 = time.monotonic()
    proc = subprocess.run([sys.executable, "-m", "wary.cli", "replay", str(run), "--spawn"], cwd=ROOT,
                          capture_output=True, text=True, timeout=60, env=env)
    assert proc.returncode != 0 and time.monotonic() - t0 < 30
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "no display" in lines[0] and "--serve-web" in lines[0], proc.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.mcap"]


# -- the web viewer listens on loopback unless asked ------------------------------------------

def _listening_on(port: int) -> set[str]:
    """The addresses (hex, as /proc/net/tcp writes them) with a socket listening on `port`."""
    found = set()
    for line in open("/proc/net/tcp").read().splitlines()[1:]:
        local, state = line.split()[1], line.split()[3]
        if state == "0A" and int(local.split(":")[1], 16) == port:
            found.add(local.split(":")[0])
    return found


# The viewer's ports are fixed (9090, 9876): its tests share one worker, one at a time.
@pytest.mark.xdist_group("rerun_web_ports")
@pytest.mark.parametrize("bind, address", [(None, "0100007F"), ("0.0.0.0", "00000000")])
def test_the_web_viewer_binds_loopback_unless_asked(tmp_path, bind, address):
    run = tmp_path / "run.mcap"
    write_run(run)
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "replay", str(run), "--serve-web",
                             *(["--bind", bind] if bind else [])], cwd=ROOT, stderr=subprocess.PIPE, text=True)
    try:
        said = ""
        while "web viewer:" not in said and proc.poll() is None:
            said += proc.stderr.readline()
        assert "http://127.0.0.1:9090/" in said, said
        # The page (9090) and the data (9876), the ports the README gives.
        assert _listening_on(9090) == {address} and _listening_on(9876) == {address}
    finally:
        proc.send_signal(signal.SIGINT)
        # Ctrl-C is how serving ends, and its status is 130 as for every command (docs/cli.md).
        assert proc.wait(30) == 130
    assert proc.stderr.read().strip().splitlines()[-1] == "wary replay: interrupted (SIGINT): the web viewer was stopped"
    end = time.time() + 5
    while time.time() < end and (_listening_on(9090) or _listening_on(9876)):
        time.sleep(0.1)
    assert not _listening_on(9090) and not _listening_on(9876), "the viewer ends with the replay"


@pytest.mark.xdist_group("rerun_web_ports")
def test_the_web_viewer_ends_when_the_replay_is_killed(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run)
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "replay", str(run), "--serve-web"], cwd=ROOT,
                            stderr=subprocess.PIPE, text=True)
    try:
        said = ""
        while "web viewer:" not in said and proc.poll() is None:
            said += proc.stderr.readline()
        assert _listening_on(9090) and _listening_on(9876), said
    finally:
        proc.kill()     # no Ctrl-C, no close(): the viewer must not be left serving
        proc.wait()
    end = time.time() + 10
    while time.time() < end and (_listening_on(9090) or _listening_on(9876)):
        time.sleep(0.1)
    assert not _listening_on(9090) and not _listening_on(9876), "the viewer outlived a SIGKILLed replay"
