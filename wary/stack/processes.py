"""The running stack's processes: the rendezvous (a router-mode Zenoh session on a private
socket, or the secure router process), each service started on it and watched, and stopping
them all, a service ending with its launcher even when the launcher is SIGKILLed.
"""
from __future__ import annotations

import contextlib
import ctypes
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

from wary.compose import ROOT, ServiceSpec
from wary.stack.config import NO_ROS2_ROUTER, LaunchError, Service

READY_TIMEOUT_S = 60.0     # torch and mujoco imports take a few seconds on a busy machine
STOP_TIMEOUT_S = 5.0
RECORDS_TO_THE_END = ("recorder",)   # stopped after every other service


def _proc_stat(pid: int) -> list[str] | None:
    """/proc/PID/stat's fields from the third (state) on; None when the process is gone."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def process_cpu_seconds(pid: int) -> float | None:
    """CPU time (user + system) process `pid` has used so far, from /proc; None when it is gone.
    An exited child not yet waited for (a zombie) still shows all it used."""
    fields = _proc_stat(pid)
    return None if fields is None else (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def process_minor_faults(pid: int) -> int | None:
    """Minor page faults process `pid` has taken so far, from /proc; None when it is gone."""
    fields = _proc_stat(pid)
    return None if fields is None else int(fields[7])


def _has_exited(pid: int) -> bool:
    """Whether child `pid` has exited, without reaping it (its /proc entry stays readable)."""
    try:
        return os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None
    except ChildProcessError:   # reaped already
        return True


def die_with_parent(parent: int):
    """A preexec_fn: the child gets SIGTERM when the process that started it dies, even by
    SIGKILL (Linux's PR_SET_PDEATHSIG; elsewhere nothing). The signal follows the thread that
    forked, so services are started from the launcher's main thread only."""
    if not sys.platform.startswith("linux"):
        return None
    prctl = ctypes.CDLL(None, use_errno=True).prctl   # resolved before the fork, not in the child
    pr_set_pdeathsig = 1

    def arm() -> None:
        prctl(pr_set_pdeathsig, signal.SIGTERM)
        if os.getppid() != parent:    # the launcher died before the signal was armed
            os.kill(os.getpid(), signal.SIGTERM)
    return arm


def open_rendezvous(sock_dir: str, connect: tuple[str, ...] = ()):
    """A router-mode session on a private unix socket: the local stand-in for compose's router.
    With `connect` (wary up --ros2) it joins those routers too, so that the ROS 2 graph's
    traffic reaches the stack; LaunchError when one does not answer."""
    import zenoh

    from common.bus import CONNECT_TIMEOUT_MS, EndpointError, why_unreachable

    endpoint = f"unixsock-stream/{sock_dir}/zenoh.sock"
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    if connect:
        conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
        conf.insert_json5("connect/timeout_ms", str(CONNECT_TIMEOUT_MS))
        conf.insert_json5("connect/exit_on_failure", "true")
    try:
        return zenoh.open(conf), endpoint
    except Exception:
        # Zenoh's own text names its Rust sources; what was tried, and what is there, tells more.
        tried = "; ".join(f"{e}: {why_unreachable(e)}" for e in connect)
        raise EndpointError(f"error: --connect: {NO_ROS2_ROUTER} (tried {tried}, for "
                            f"{CONNECT_TIMEOUT_MS / 1000:g} s)", 1) from None


def start_secure_router(secure_dir: Path, log: Path) -> tuple[subprocess.Popen, str]:
    """A router process (`common.router`) taking mutual TLS on a free loopback port, with the
    run's ACL, and its endpoint once it listens; credentials for every identity of
    `common.secure` are written into `secure_dir`."""
    import socket

    from common.secure import write_setup

    with socket.socket() as probe:   # a free port (TLS needs TCP; the kernel picks it)
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    endpoint = f"tls/127.0.0.1:{port}"
    paths = write_setup(secure_dir, endpoint, endpoint, ("127.0.0.1", "localhost"))
    with open(log, "w") as out:
        proc = subprocess.Popen([sys.executable, "-m", "common.router", "--config", str(paths["router"])], cwd=ROOT,
                                stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, preexec_fn=die_with_parent(os.getpid()))
    end = time.monotonic() + READY_TIMEOUT_S
    while time.monotonic() < end and proc.poll() is None:
        with socket.socket() as knock:
            if knock.connect_ex(("127.0.0.1", port)) == 0:
                return proc, endpoint
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    raise LaunchError(f"the secure router did not listen on {endpoint} within {READY_TIMEOUT_S:.0f} s: see {log}")


def service_line(name: str, line: str) -> str:
    """A service's line as wary up and soak show it: its name in front."""
    return f"{name:<8}| {line}"


class Stack:
    """A rendezvous, services started on it as child processes, and a watch on nav/<robot>/**.

    `say(name, line)` shows each service's lines (None: only its log in run_dir). Use it as a
    context manager: leaving it stops every service, then closes the rendezvous."""

    def __init__(self, robot: str, run_dir: Path, say=None, secure: bool = False, connect: tuple[str, ...] = (),
                 watch: str | None = None):
        # `watch`: the key expression watched (default nav/<robot>/**; a fleet's nav/**).
        self.robot, self.run_dir, self.secure, self.connect = robot, run_dir, secure, connect
        self.watch = watch or f"nav/{robot}/**"
        self.procs: dict[str, subprocess.Popen] = {}
        self.codes: dict[str, int | None] = {}
        self._cpu_at_exit: dict[str, float] = {}
        self.cpu_at_sim_start: dict[str, float] = {}   # each service's CPU s when the sim was started
        self.cpu_at_stop: dict[str, float] = {}        # ... and when the stop began
        self._say = say
        self._print_lock = threading.Lock()
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.session = self.endpoint = self._watch = self._router = None

    def __enter__(self) -> "Stack":
        self._sock_dir = tempfile.mkdtemp(prefix="wary-")
        try:
            self._open()
        except BaseException:
            if self.session is not None:
                self.session.close()
            self._stop_router()
            shutil.rmtree(self._sock_dir, ignore_errors=True)
            raise
        return self

    def _open(self) -> None:
        """The rendezvous (or the secure router) and the launcher's session on it, watching."""
        if self.secure:   # the launcher joins its own router as the tool it is
            import zenoh

            from common.bus import zenoh_config

            self._router, self.endpoint = start_secure_router(self.credentials_dir, self.run_dir / "router.log")
            self.session = zenoh.open(zenoh_config([], [], False, str(self.identity_config("launcher"))))
        else:
            self.session, self.endpoint = open_rendezvous(self._sock_dir, self.connect)
        self._watch = self.session.declare_subscriber(
            self.watch,
            lambda s: self.inbox.put((str(s.key_expr), s.payload.to_bytes(), time.monotonic())))

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.session is None or self.session.is_closed():
            return
        self.codes = self.stop_all()
        self._watch.undeclare()   # only now: the answers to the sim's last scan come as it stops
        self.session.close()
        self._stop_router()
        shutil.rmtree(self._sock_dir, ignore_errors=True)

    def _stop_router(self) -> None:
        if self._router is None:
            return
        self._router.send_signal(signal.SIGTERM)
        try:
            self._router.wait(STOP_TIMEOUT_S)
        except subprocess.TimeoutExpired:
            self._router.kill()
            self._router.wait()

    @property
    def credentials_dir(self) -> Path:
        return self.run_dir / "secure"

    def identity_config(self, name: str) -> Path:
        """The Zenoh configuration file of identity `name` (a service, or a trusted tool)."""
        from common.secure import IDENTITIES

        if name not in IDENTITIES:
            raise LaunchError(f"{name}: the secure set-up has no identity for it (it has "
                              f"{', '.join(IDENTITIES)}); run it with --replace in place of one of those")
        return self.credentials_dir / f"{name}.json5"

    def say(self, name: str, line: str) -> None:
        if self._say is not None:
            with self._print_lock:
                self._say(name, line)

    def start(self, spec: Service | ServiceSpec) -> None:
        if spec.name == "sim":
            self.cpu_at_sim_start = self.cpu_seconds()
        env = dict(os.environ)
        env.update(spec.environment)
        env.update(NAV_ROBOT=self.robot, NAV_CONNECT=self.endpoint, PYTHONUNBUFFERED="1")
        env.pop("NAV_LISTEN", None)   # compose's container address; locally the loopback default
        env.pop("NAV_ZENOH_CONFIG", None)
        if self.secure:   # a --replace'd service gets the identity of the one it stands for
            env["NAV_ZENOH_CONFIG"] = str(self.identity_config(spec.name))
        self.say(spec.name, "$ " + " ".join(spec.command))
        try:
            proc = subprocess.Popen(spec.command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True, text=True, bufsize=1,
                                    preexec_fn=die_with_parent(os.getpid()))
        except OSError as exc:
            raise LaunchError(f"{spec.name}: cannot start {spec.command[0]!r}: {exc}") from None
        self.procs[spec.name] = proc
        log = open(self.run_dir / f"{spec.name}.log", "w")
        threading.Thread(target=self._pump, args=(spec.name, proc, log), daemon=True).start()

    def _pump(self, name: str, proc: subprocess.Popen, log) -> None:
        with log:
            for line in proc.stdout:
                log.write(line)
                self.say(name, line.rstrip())

    def wait_alive(self, name: str, timeout: float = READY_TIMEOUT_S, robot: str | None = None,
                   service: str | None = None) -> None:
        """Until process `name` declares nav/<robot>/alive/<service> (default: the stack's
        robot, and the service `name` is); LaunchError if it exits or times out first."""
        key = f"nav/{robot or self.robot}/alive/{service or name}"
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.poll(name) is not None:
                raise LaunchError(f"{name} exited with status {self.procs[name].returncode} before it was "
                                  f"ready: see {self.run_dir / (name + '.log')}")
            if any(r.ok is not None for r in self.session.liveliness().get(key, timeout=0.5)):
                return
            time.sleep(0.1)
        raise LaunchError(f"{name} did not declare {key} within {timeout:.0f} s")

    def start_in_order(self, specs: list[Service] | list[ServiceSpec], interrupted: threading.Event | None = None) -> None:
        """Each service once those it depends on (service_healthy) are alive, as compose does."""
        for spec in specs:
            for dep, condition in spec.depends_on.items():
                if dep in self.procs and condition == "service_healthy":
                    self.wait_alive(dep)
            if interrupted is not None and interrupted.is_set():
                return
            self.start(spec)

    def restart(self, spec: Service | ServiceSpec) -> None:
        """SIGTERM the running one, then start `spec` in its place and wait until it is alive."""
        old = self.procs.get(spec.name)
        if old is not None and self.poll(spec.name) is None:
            old.send_signal(signal.SIGTERM)
            old.wait(STOP_TIMEOUT_S)
        self.start(spec)
        self.wait_alive(spec.name)

    def next_message(self, timeout: float):
        """(key, payload, receipt time) of the next message watched, or None after `timeout`."""
        try:
            return self.inbox.get(timeout=timeout)
        except queue.Empty:
            return None

    def drain(self) -> list[tuple[str, bytes, float]]:
        out = []
        while not self.inbox.empty():
            out.append(self.inbox.get())
        return out

    def poll(self, name: str) -> int | None:
        """Service `name`'s exit status, None while it runs. Its CPU at exit is read before
        the exit is reaped, for cpu_seconds."""
        proc = self.procs[name]
        if proc.returncode is None and _has_exited(proc.pid):
            self._cpu_at_exit[name] = process_cpu_seconds(proc.pid) or 0.0
        return proc.poll()

    def _wait(self, name: str, timeout: float) -> bool:
        """Whether service `name` exited within `timeout` s; polled, so that its CPU at exit
        (teardown included) is read before the reap."""
        end = time.monotonic() + timeout
        while self.poll(name) is None:
            if time.monotonic() > end:
                return False
            time.sleep(0.005)
        return True

    def exited(self) -> dict[str, int]:
        return {n: code for n in self.procs if (code := self.poll(n)) is not None}

    def cpu_seconds(self) -> dict[str, float]:
        """CPU time (user + system) each service has used so far, from /proc (Linux); one that
        has exited, what it had used then."""
        used = {}
        for name, proc in self.procs.items():
            seconds = process_cpu_seconds(proc.pid) if proc.returncode is None else None
            used[name] = seconds if seconds is not None else self._cpu_at_exit.get(name)
        return {name: seconds for name, seconds in used.items() if seconds is not None}

    def status(self, service: str, timeout: float = 2.0) -> dict | None:
        from common.health import query_status

        return query_status(self.session, self.robot, service, timeout)

    def stop_all(self) -> dict[str, int | None]:
        """SIGTERM in reverse start order (the sim first, so nothing ticks on half a stack),
        except that the recorder goes last, so it keeps the answers to the sim's last scan."""
        codes: dict[str, int | None] = {}
        self.exited()
        self.cpu_at_stop = self.cpu_seconds()
        # A fleet's recorders are "recorder.<robot>".
        order = sorted(reversed(list(self.procs.items())),
                       key=lambda item: item[0].partition(".")[0] in RECORDS_TO_THE_END)
        for name, proc in order:
            if self.poll(name) is None:
                proc.send_signal(signal.SIGTERM)
                if not self._wait(name, STOP_TIMEOUT_S):
                    self.say(name, f"did not stop within {STOP_TIMEOUT_S:.0f} s of SIGTERM: killed")
                    proc.kill()
                    proc.wait()
            codes[name] = proc.returncode
        return codes


class Interruption(threading.Event):
    """Set by the first SIGINT or SIGTERM; `signum` says which (None while unset)."""
    signum: int | None = None

    def on_signal(self, signum: int, frame) -> None:
        if not self.is_set():
            self.signum = signum
        self.set()


@contextlib.contextmanager
def interrupt_on_signals():
    """An Interruption set by SIGINT or SIGTERM while the block runs; the caller's handlers after it."""
    interrupted = Interruption()
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in handlers:
        signal.signal(s, interrupted.on_signal)
    try:
        yield interrupted
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
