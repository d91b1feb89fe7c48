"""Fixtures for contract tests: a private Zenoh bus and real service processes.

Each test gets its own unix-socket endpoint (never multicast), a robot name of its own, and
services started as `python -m services.<name>` connected to that endpoint.
"""
from __future__ import annotations

import fcntl
import json
import os
import pty
import queue
import re
import select
import signal
import struct
import subprocess
import sys
import termios
import time
from pathlib import Path

# Before torch loads, in this process and every one it starts: torch's intra-op threads spin
# while they wait for each other, so with both cores busy (the suite's own services, or other
# work beside it) a two-thread in-process pass crawls: test_policy_fleet's batched test took
# 1,155 s at a load average of 13, and 52 s on one thread at 6. The services run one thread
# anyway (--threads 1); a test that wants more sets it itself.
os.environ.setdefault("OMP_NUM_THREADS", "1")

import msgpack  # noqa: E402
import pytest  # noqa: E402
import zenoh  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


class Bus:
    """The test's own Zenoh session, listening on a private unix socket."""

    def __init__(self, tmp: Path):
        self.endpoint = f"unixsock-stream/{tmp}/zenoh.sock"
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("listen/endpoints", json.dumps([self.endpoint]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self._pubs: dict = {}
        self._subs: list = []

    def put(self, key: str, payload) -> None:
        if key not in self._pubs:
            self._pubs[key] = self.session.declare_publisher(
                key, congestion_control=zenoh.CongestionControl.BLOCK)
        self._pubs[key].put(payload if isinstance(payload, bytes) else msgpack.packb(payload))

    def listen(self, key: str) -> "queue.Queue":
        """A queue of (key, decoded-or-None, raw bytes) for every sample on `key`."""
        q: queue.Queue = queue.Queue()

        def got(sample):
            raw = sample.payload.to_bytes()
            try:
                q.put((str(sample.key_expr), msgpack.unpackb(raw), raw))
            except Exception:
                q.put((str(sample.key_expr), None, raw))

        self._subs.append(self.session.declare_subscriber(key, got))
        return q

    def alive(self, key: str, timeout: float = 60.0) -> bool:
        # Only a hang detector: at a load average of 13 (helpers beside the suite) a policy's
        # start (torch's import) took over 30 s.
        end = time.time() + timeout
        while time.time() < end:
            for reply in self.session.liveliness().get(key, timeout=1.0):
                if reply.ok is not None:
                    return True
            time.sleep(0.1)
        return False

    def query(self, key: str, payload: bytes | None = None, timeout: float = 3.0):
        """The first ok reply to a get on `key`, decoded; None when nothing answered."""
        for reply in self.session.get(key, payload=payload, timeout=timeout):
            if reply.ok is not None:
                return msgpack.unpackb(reply.ok.payload.to_bytes())
        return None

    def close(self) -> None:
        for s in self._subs:
            s.undeclare()
        self.session.close()


def take(q: "queue.Queue", pred=lambda m: True, timeout: float = 5.0):
    """The first decoded message on q for which pred holds, or None after timeout."""
    end = time.time() + timeout
    while True:
        left = end - time.time()
        try:
            _, msg, _ = q.get(timeout=left) if left > 0 else q.get_nowait()
        except queue.Empty:
            return None
        if msg is not None and pred(msg):
            return msg


class ServiceProcess:
    def __init__(self, name: str, args: list[str], bus: Bus, robot: str, log: Path):
        self.name, self.log = name, log
        self.cmd = [sys.executable, "-m", f"services.{name}", "--robot", robot,
                    "--connect", bus.endpoint, *args]
        self._log_file = open(log, "w")
        self.proc = subprocess.Popen(self.cmd, cwd=ROOT, stdout=self._log_file, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)

    def stop(self, timeout: float = 30.0) -> int | None:
        """SIGTERM and wait; the exit code, or None if it had to be killed.

        The wait only catches a hang: with both cores busy the policy took 2.3 to 3.4 s to
        exit 0 (the contract's 2 s is the conformance checker's to test), and a 5 s wait
        once ran out on it (test_policy_service's hot swap; that run did not tell whether
        it was slow or hung)."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                self._log_file.close()
                return None
        self._log_file.close()
        return self.proc.returncode

    def output(self) -> str:
        if not self._log_file.closed:
            self._log_file.flush()
        return self.log.read_text()


def in_terminal(argv: list[str], timeout: float = 120.0, env: dict | None = None) -> tuple[int, str]:
    """Run argv with stdin, stdout and stderr on a pseudo-terminal, as a person at a terminal
    would (isatty() is true): (exit code, everything it wrote). The suite's other runs pipe
    their output, so a program's terminal-only path is exercised only here."""
    master, slave = pty.openpty()
    # A new pseudo-terminal is 0 x 0; a person's has a size (progress bars fit to it).
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 24, 100, 0, 0))
    # The terminal's size is its own: not the COLUMNS and LINES pytest-xdist gives its workers.
    inherited = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    proc = subprocess.Popen(argv, cwd=ROOT, stdin=slave, stdout=slave, stderr=slave,
                            env={**inherited, **(env or {})})
    os.close(slave)
    out, end = b"", time.monotonic() + timeout
    try:
        while time.monotonic() < end:
            ready, _, _ = select.select([master], [], [], 0.5)
            if not ready:
                if proc.poll() is not None:
                    break
                continue
            try:
                chunk = os.read(master, 65536)
            except OSError:   # EIO: the child closed the terminal's other end
                break
            if not chunk:
                break
            out += chunk
        else:
            proc.kill()
    finally:
        os.close(master)
    return proc.wait(timeout=10), out.decode(errors="replace")


def start_up(args: list[str], timeout: float = 90.0) -> tuple[subprocess.Popen, str, str | None]:
    """`wary up ARGS` started as a person would in a first terminal: (the process, what it has
    printed so far, the endpoint of its NAV_CONNECT= line, None if none came before the sim
    started or `timeout` ran out)."""
    up = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", *args], cwd=ROOT, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    seen, endpoint = "", None
    deadline = time.time() + timeout
    while time.time() < deadline and "sim     | " not in seen.split("NAV_CONNECT=")[-1]:
        seen += up.stdout.readline()
        found = re.search(r"^wary +\| NAV_CONNECT=(\S+)$", seen, re.M)
        endpoint = found[1] if found else None
    return up, seen, endpoint


@pytest.fixture
def bus(tmp_path):
    b = Bus(tmp_path)
    yield b
    b.close()


@pytest.fixture
def robot(request):
    """A robot name unique to the test, so keys never collide."""
    return f"t{os.getpid()}{abs(hash(request.node.nodeid)) % 100000}"


@pytest.fixture
def start_service(bus, robot, tmp_path):
    """start_service(name, *args, robot=...) -> ServiceProcess; all are stopped at teardown."""
    started: list[ServiceProcess] = []

    def start(name: str, *args: str, robot: str = robot) -> ServiceProcess:
        svc = ServiceProcess(name, list(args), bus, robot, tmp_path / f"{name}-{len(started)}.log")
        started.append(svc)
        return svc

    yield start
    for svc in started:
        svc.stop()
