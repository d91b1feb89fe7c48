"""`docker compose up`, for real (issue 20): the image built, the stack in containers.

The stack is compose.yaml with compose.local.yaml on top (the base image made by
scripts/prepare-docker.sh, the router from the project's own image), exactly as the README's
Docker section runs it where no registry can be reached, plus a file of this test's own that
moves the recorder's and trainer's volumes into a scratch directory and publishes no host port.
One stack, in the order of a user's session:

1. `docker compose build`, then `docker compose up -d --wait`: every healthcheck turns healthy;
2. the robot drives: 30 s of scans with a command for each, none a stale stop;
3. `docker compose up -d --no-deps policy` with another model file: the old policy stops,
   the arbiter's stale stops halt the robot, the new model's commands drive it again, and no
   other container was recreated or restarted (docs/reliability.md, the policy swap);
4. `docker compose down`: the recorder closes its MCAP, which the mcap reader reads whole.

Without a Docker engine and its compose plugin the test fails naming the script that
provides them: it is never skipped.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import warnings
from pathlib import Path

import pytest

from common.recording import TruncatedRecordingWarning, read_messages

# One worker runs the whole module (pytest-xdist, --dist loadgroup):
# the compose stack is brought up once, by the module's fixture.
pytestmark = pytest.mark.xdist_group("compose_up")

ROOT = Path(__file__).resolve().parents[1]
SERVICES = ("policy", "safety", "arbiter", "expert", "recorder", "trainer", "sim")
ROBOT = "tb3"
# The sim's rate in compose.yaml (README: wall-clock at 5 Hz).
SCAN_HZ = 5.0
DRIVE_S = 30.0
SWAP_MODEL = "compose-swap"
BASE_IMAGE = "wary-base:bookworm"   # compose.local.yaml's
# The loaded two-core machine: building, then seven containers importing torch and MuJoCo.
BUILD_TIMEOUT_S = 420
UP_TIMEOUT_S = 240


def _say(line: str) -> None:
    print(f"test_compose_up: {line}", file=sys.stderr, flush=True)


def _docker_ready() -> str | None:
    """Why the stack cannot be built and run here, or None when it can."""
    if shutil.which("docker") is None:
        return "no docker command"
    for argv in (["docker", "info"], ["docker", "compose", "version"], ["docker", "image", "inspect", BASE_IMAGE]):
        r = subprocess.run(argv, capture_output=True, text=True)
        if r.returncode != 0:
            return f"`{' '.join(argv)}` failed: {(r.stderr or r.stdout).strip().splitlines()[-1:]}"
    if not list((ROOT / "wheels").glob("torch-2.13.0+cpu-*.whl")):
        return "no torch CPU wheel in wheels/ (the build would download PyPI's CUDA torch)"
    return None


def _ca_bundle() -> str | None:
    """The CA bundle this machine's pip trusts (a TLS-intercepting proxy's), for the build."""
    cert = os.environ.get("PIP_CERT")
    if not cert:
        r = subprocess.run([sys.executable, "-m", "pip", "config", "get", "global.cert"],
                           capture_output=True, text=True)
        cert = r.stdout.strip() if r.returncode == 0 else None
    return cert if cert and Path(cert).is_file() else None


class Compose:
    """`docker compose` on one project of this test's own, with its three files."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        self.project = f"wary-test-{os.getpid()}"
        self.files = [ROOT / "compose.yaml", ROOT / "compose.local.yaml", tmp / "compose.test.yaml"]
        (tmp / "runs").mkdir()
        (tmp / "models").mkdir()
        (tmp / "trainer-models").mkdir()
        (tmp / "data").mkdir()
        # !override replaces compose.yaml's list instead of adding to it; !reset empties it.
        (tmp / "compose.test.yaml").write_text(f"""
services:
  zenoh:
    ports: !reset []
  recorder:
    volumes: !override ["{tmp}/runs:/data/runs"]
  trainer:
    volumes: !override ["{tmp}/trainer-models:/app/runs/models", "{tmp}/data:/app/data"]
""")
        self.env = {**os.environ, "COMPOSE_PROGRESS": "plain"}
        ca = _ca_bundle()
        if ca:
            self.env["WARY_CA_BUNDLE"] = ca

    def run(self, *args: str, files=None, timeout: float = 120, check: bool = True) -> subprocess.CompletedProcess:
        argv = ["docker", "compose", "-p", self.project]
        for f in files or self.files:
            argv += ["-f", str(f)]
        r = subprocess.run(argv + list(args), cwd=ROOT, env=self.env, capture_output=True,
                           text=True, timeout=timeout)
        if check:
            assert r.returncode == 0, f"docker compose {' '.join(args)}: exit {r.returncode}\n{r.stdout[-3000:]}\n{r.stderr[-3000:]}"
        return r

    def containers(self) -> dict[str, dict]:
        """Each service's container as docker inspect sees it."""
        ids = self.run("ps", "-a", "-q").stdout.split()
        out = json.loads(subprocess.run(["docker", "inspect", *ids], capture_output=True, text=True,
                                        check=True).stdout) if ids else []
        return {c["Config"]["Labels"]["com.docker.compose.service"]: c for c in out}

    def logs(self) -> str:
        return self.run("logs", "--no-color", "--tail", "40", check=False).stdout[-8000:]

    def recording(self) -> Path:
        files = sorted((self.tmp / "runs").glob("*.mcap"))
        assert len(files) == 1, f"one recording expected in the recorder's volume, found {files}"
        return files[0]


def _write_swap_model(path: Path) -> None:
    """The shipped weights under another name: the swap is seen by name, and it drives."""
    import torch

    blob = torch.load(ROOT / "models" / "seed-phase2.5.pt", map_location="cpu", weights_only=True)
    card = json.loads(blob["card"])
    card["name"] = SWAP_MODEL
    blob["card"] = json.dumps(card, indent=1, sort_keys=True)
    torch.save(blob, path)


def _records(path: Path, topic: str) -> list:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRecordingWarning)  # the recorder still writes
        return list(read_messages(path, keys=f"nav/{ROBOT}/{topic}"))


def _wait_for(what: str, predicate, timeout: float, compose: Compose):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        value = predicate()
        if value:
            return value
        time.sleep(1.0)
    pytest.fail(f"timed out after {timeout:.0f} s waiting for {what}\n{compose.logs()}")


@pytest.fixture(scope="module")
def compose(tmp_path_factory):
    why = _docker_ready()
    if why:
        pytest.fail(f"docker compose cannot run here ({why}): run scripts/prepare-docker.sh as root "
                    "first (README, Docker); this test is never skipped")
    c = Compose(tmp_path_factory.mktemp("compose"))
    t0 = time.monotonic()
    c.run("build", timeout=BUILD_TIMEOUT_S)
    _say(f"docker compose build: {time.monotonic() - t0:.0f} s")
    try:
        yield c
    finally:
        c.run("down", "--timeout", "15", timeout=120, check=False)


@pytest.fixture(scope="module")
def running(compose):
    t0 = time.monotonic()
    compose.run("up", "-d", "--wait", "--wait-timeout", str(UP_TIMEOUT_S), timeout=UP_TIMEOUT_S + 60)
    _say(f"docker compose up -d --wait: {time.monotonic() - t0:.0f} s")
    return compose


def test_every_service_is_healthy_and_the_router_is_the_projects_own(running):
    boxes = running.containers()
    assert set(boxes) == set(SERVICES) | {"zenoh"}
    for name in SERVICES:
        assert boxes[name]["State"]["Health"]["Status"] == "healthy", name
    router = boxes["zenoh"]
    assert router["State"]["Running"] and router["Config"]["Image"] == "wary:latest"
    assert router["Config"]["Cmd"][:3] == ["python", "-m", "common.router"]


def test_robot_drives_then_a_policy_swap_halts_it_and_the_new_model_drives(running):
    _write_swap_model(running.tmp / "models" / "swap.pt")
    (running.tmp / "swap.yaml").write_text(f"""
services:
  policy:
    command: ["python", "-m", "services.policy", "--uncertainty", "reference", "--model", "/models/swap.pt"]
    volumes: ["{running.tmp}/models:/models:ro"]
""")
    rec = _wait_for("the recorder's file", lambda: next((running.tmp / "runs").glob("*.mcap"), None), 60, running)
    # DRIVE_S of driving from the first command on.
    first = _wait_for("the first cmd_vel in the recording", lambda: _records(rec, "cmd_vel")[:1], 60, running)[0]
    time.sleep(max(0.0, DRIVE_S - (time.time() - first.log_time / 1e9)))
    before = running.containers()
    swap_at = time.time_ns()
    t0 = time.monotonic()
    running.run("up", "-d", "--no-deps", "--wait", "--wait-timeout", str(UP_TIMEOUT_S), "policy",
                files=running.files + [running.tmp / "swap.yaml"], timeout=UP_TIMEOUT_S + 60)
    _say(f"docker compose up -d --no-deps policy: {time.monotonic() - t0:.0f} s")

    def resumed():
        cmds = [r.decode() for r in _records(rec, "cmd_vel") if r.log_time > swap_at]
        return sum(c["reason"] == "ok" and c["v"] > 0 for c in cmds) >= 10
    _wait_for("10 ok commands after the swap", resumed, 90, running)
    after = running.containers()

    # Nothing but the policy was recreated or restarted.
    assert after["policy"]["Id"] != before["policy"]["Id"]
    assert after["policy"]["State"]["Health"]["Status"] == "healthy"
    for name in set(before) - {"policy"}:
        assert after[name]["Id"] == before[name]["Id"], f"{name} was recreated"
        assert after[name]["State"]["StartedAt"] == before[name]["State"]["StartedAt"], f"{name} restarted"
        assert after[name]["RestartCount"] == 0, f"{name} restarted"

    scans = _records(rec, "scan")
    cmds = [(r.log_time, r.decode()) for r in _records(rec, "cmd_vel")]
    odom = [(r.log_time, r.decode()) for r in _records(rec, "odom")]
    policy = [(r.log_time, r.decode()) for r in _records(rec, "policy")]

    # Before the swap: DRIVE_S s at 5 Hz, a command for each scan, no stale stop, moving.
    drive = [c for t, c in cmds if t < swap_at]
    assert len(drive) >= DRIVE_S * SCAN_HZ * 0.9, f"{len(drive)} commands in {DRIVE_S} s at {SCAN_HZ} Hz"
    stale = [c["seq"] for c in drive if c["reason"] == "stale"]
    assert not stale, f"stale stops before the swap for seqs {stale}: " + "; ".join(
        f"{name} {[(m['seq'], round(m.get('infer_ms', 0), 1)) for _, m in msgs if m['seq'] in stale] or 'none'}"
        for name, msgs in (("policy", policy), ("risk", [(r.log_time, r.decode()) for r in _records(rec, "risk")])))
    unanswered = {s.decode()["seq"] for s in scans if s.log_time < swap_at} - {c["seq"] for c in drive}
    assert len(unanswered) <= 1, f"scans without a command: {sorted(unanswered)}"  # the one in flight
    assert max(o["v"] for t, o in odom if t < swap_at) > 0.05

    # The model changes, once, from the shipped one to the swapped one.
    names = [p["model"] for _, p in policy]
    changes = [(a, b) for a, b in zip(names, names[1:]) if a != b]
    assert changes == [("driver", SWAP_MODEL)], changes     # models/driver.pt's card name
    swapped_at, first_new = next((t, p["seq"]) for t, p in policy if p["model"] == SWAP_MODEL)
    last_old_at, last_old = max((t, p["seq"]) for t, p in policy if p["model"] != SWAP_MODEL)

    # docs/reliability.md: from the very next scan after the old policy's last answer, every
    # command is a stale stop (v = w = 0) until the new one answers; the robot halts, then
    # drives again.
    gap = [c for _, c in cmds if last_old < c["seq"] < first_new]
    assert gap and all(c["reason"] == "stale" and c["v"] == 0 and c["w"] == 0 for c in gap), \
        [(c["seq"], c["reason"]) for c in gap if c["reason"] != "stale"]
    assert min(abs(o["v"]) for t, o in odom if swap_at < t < swapped_at) < 0.01
    assert max(o["v"] for t, o in odom if t > swapped_at) > 0.05
    _say(f"swap: {len(gap)} stale stops in the {(swapped_at - last_old_at) / 1e9:.1f} s between the old "
         "model's last answer and the new one's first")


def test_down_leaves_a_complete_recording(running):
    from mcap.reader import make_reader

    rec = running.recording()
    t0 = time.monotonic()
    running.run("down", "--timeout", "15", timeout=120)
    _say(f"docker compose down: {time.monotonic() - t0:.0f} s")
    assert running.run("ps", "-a", "-q").stdout.split() == []
    with open(rec, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics is not None, "no summary: the file was not closed"
    counts = {summary.channels[cid].topic: n for cid, n in summary.statistics.channel_message_counts.items()}
    for topic in ("scan", "odom", "policy", "risk", "cmd_vel", "expert"):
        assert counts.get(f"nav/{ROBOT}/{topic}", 0) > DRIVE_S * SCAN_HZ * 0.9, (topic, counts)
    with warnings.catch_warnings():
        warnings.simplefilter("error", TruncatedRecordingWarning)
        assert sum(1 for _ in read_messages(rec)) == summary.statistics.message_count
