"""Run the stack from compose.yaml as local processes on this machine.

`wary up` starts the very services that compose.yaml lists, with their commands and
environment, in depends_on order (a service waits until the ones it depends on are alive),
connected through a rendezvous of its own on a private unix socket in place of compose's
Zenoh router. Each service's output is shown with its name in front; Ctrl-C stops them all
cleanly; at the end it prints a summary of the run and writes it to runs/<time>/summary.json.

examples:
  wary up                                   60 s in turtlebot3_world, wall clock, 5 Hz
  wary up --lockstep --duration 300         5 simulated minutes as fast as the stack goes
  wary up --world house --spawn=-3,1,0      (use the = form: negative numbers read as options)
  wary up --skip recorder
  wary up --replace expert="python my_expert.py"   any process that honours the contract
"""
from __future__ import annotations

import argparse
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

from common.contract import DEFAULT_ROBOT, LOCKSTEP_ARBITER_DEADLINE_S, MODES
from wary.compose import COMPOSE_FILE, ROOT, ComposeError, ServiceSpec, stack_services

READY_TIMEOUT_S = 60.0     # torch and mujoco imports take a few seconds on a busy machine
STOP_TIMEOUT_S = 5.0
RECORDS_TO_THE_END = ("recorder",)   # stopped after every other service

# wary up's options that belong to one service, appended to that service's compose command
# (argparse keeps the last value, so they override compose's defaults). A flag option
# appends its flag text when set.
SERVICE_OPTIONS = {
    "sim": {"world": "--world", "spawn": "--spawn", "seed": "--seed", "duration": "--duration",
            "lockstep": "--lockstep"},
    "policy": {"samples": "--samples", "model": "--model"},
    "arbiter": {"mode": "--mode", "lockstep": f"--deadline={LOCKSTEP_ARBITER_DEADLINE_S}"},
    "recorder": {"run_dir": "--out"},
}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", help="empty, house, turtlebot3_world or an MJCF file (default: compose's)")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="spawn pose; write --spawn=X,Y,YAW")
    p.add_argument("--seed", type=int, help="the sim's seed (LiDAR noise)")
    p.add_argument("--duration", type=float, default=60.0,
                   help="simulated seconds to run, then stop everything (default 60; 0 = until Ctrl-C)")
    p.add_argument("--lockstep", action="store_true",
                   help="the sim waits for each command instead of running on the wall clock")
    p.add_argument("--mode", choices=MODES,
                   help="the arbiter's mode: the seed's ablation configurations (default: compose's, full)")
    p.add_argument("--samples", type=int, help="MC-dropout passes T of the policy (default 20)")
    p.add_argument("--model", help="the policy's model file (default: the one shipped in models/)")
    p.add_argument("--only", action="append", metavar="NAMES", help="run only these services (comma-separated)")
    p.add_argument("--skip", action="append", metavar="NAMES", help="do not run these services (comma-separated)")
    p.add_argument("--replace", action="append", metavar="NAME=COMMAND", default=[],
                   help="run COMMAND in place of service NAME; it gets the same NAV_* environment")
    p.add_argument("--robot", default=DEFAULT_ROBOT,
                   help=f"robot name, the keys' nav/<robot>/ prefix (default {DEFAULT_ROBOT})")
    p.add_argument("--runs", default=str(ROOT / "runs"), help="where runs/<time>/ goes (default ./runs)")
    p.add_argument("--compose", default=str(COMPOSE_FILE), help="the compose file to read (default compose.yaml)")
    p.add_argument("--rerun", choices=["save", "spawn", "web"],
                   help="show the run in rerun as it goes: save writes runs/<time>/run.rrd, spawn opens "
                        "the native viewer, web serves the web viewer while the stack runs (URL printed)")


def _names(values: list[str] | None) -> list[str]:
    return [n.strip() for v in values or [] for n in v.split(",") if n.strip()]


def plan_services(args: argparse.Namespace, run_dir: Path | None = None) -> list[ServiceSpec]:
    """The services to start, in order, with wary up's options applied; ComposeError if bad.

    The recorder writes into `run_dir` (runs/<time>/) instead of compose's volume."""
    specs = stack_services(Path(args.compose))
    known = {s.name for s in specs}
    only, skip = _names(args.only), _names(args.skip)
    replace = {}
    for item in args.replace:
        name, sep, command = item.partition("=")
        if not sep or not command.strip():
            raise ComposeError(f"--replace {item!r}: write NAME=COMMAND, e.g. --replace expert='python my.py'")
        replace[name.strip()] = command
    for name in only + skip + list(replace):
        if name not in known:
            raise ComposeError(f"unknown service '{name}': compose.yaml has {', '.join(sorted(known))}")
    chosen = []
    for spec in specs:
        if (only and spec.name not in only) or spec.name in skip:
            continue
        if spec.name in replace:
            spec = spec.with_command(replace[spec.name])
        for option, flag in SERVICE_OPTIONS.get(spec.name, {}).items():
            value = run_dir if option == "run_dir" else getattr(args, option, None)
            if value is True:
                spec.command.append(flag)
            elif value is not None and value is not False and not (option == "duration" and value == 0):
                spec.command.append(f"{flag}={value}")
        if spec.command[0] == "python":
            spec.command[0] = sys.executable
        chosen.append(spec)
    return chosen


class Launcher:
    """Child processes, their prefixed logs, and the bus session that watches them."""

    def __init__(self, robot: str, session, run_dir: Path):
        self.robot, self.session, self.run_dir = robot, session, run_dir
        self.procs: dict[str, subprocess.Popen] = {}
        self._print_lock = threading.Lock()
        self._width = 8

    def say(self, name: str, line: str) -> None:
        with self._print_lock:
            print(f"{name:<{self._width}}| {line}", flush=True)

    def start(self, spec: ServiceSpec, endpoint: str) -> None:
        env = dict(os.environ)
        env.update(spec.environment)
        env.update(NAV_ROBOT=self.robot, NAV_CONNECT=endpoint, PYTHONUNBUFFERED="1")
        env.pop("NAV_LISTEN", None)   # compose's container address; locally the loopback default
        try:
            proc = subprocess.Popen(spec.command, cwd=ROOT, env=env, stdout=subprocess.PIPE,
                                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                    start_new_session=True, text=True, bufsize=1)
        except OSError as exc:
            raise ComposeError(f"{spec.name}: cannot start {spec.command[0]!r}: {exc}") from None
        self.procs[spec.name] = proc
        log = open(self.run_dir / f"{spec.name}.log", "w")
        threading.Thread(target=self._pump, args=(spec.name, proc, log), daemon=True).start()

    def _pump(self, name: str, proc: subprocess.Popen, log) -> None:
        with log:
            for line in proc.stdout:
                log.write(line)
                self.say(name, line.rstrip())

    def wait_alive(self, name: str, timeout: float = READY_TIMEOUT_S) -> None:
        key = f"nav/{self.robot}/alive/{name}"
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.procs[name].poll() is not None:
                raise ComposeError(f"{name} exited with status {self.procs[name].returncode} before it was "
                                   f"ready: see its lines above or {self.run_dir / (name + '.log')}")
            if any(r.ok is not None for r in self.session.liveliness().get(key, timeout=0.5)):
                return
            time.sleep(0.1)
        raise ComposeError(f"{name} did not declare {key} within {timeout:.0f} s")

    def exited(self) -> dict[str, int]:
        return {n: p.returncode for n, p in self.procs.items() if p.poll() is not None}

    def stop_all(self) -> dict[str, int | None]:
        """SIGTERM in reverse start order (the sim first, so nothing ticks on half a stack),
        except that the recorder goes last, so it keeps the answers to the sim's last scan."""
        codes: dict[str, int | None] = {}
        order = sorted(reversed(list(self.procs.items())), key=lambda item: item[0] in RECORDS_TO_THE_END)
        for name, proc in order:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
                try:
                    proc.wait(timeout=STOP_TIMEOUT_S)
                except subprocess.TimeoutExpired:
                    self.say(name, f"did not stop within {STOP_TIMEOUT_S:.0f} s of SIGTERM: killed")
                    proc.kill()
                    proc.wait()
            codes[name] = proc.returncode
        return codes


def open_rendezvous(sock_dir: str):
    """A router-mode session on a private unix socket: the local stand-in for compose's router."""
    import zenoh

    endpoint = f"unixsock-stream/{sock_dir}/zenoh.sock"
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    return zenoh.open(conf), endpoint


def run(args: argparse.Namespace) -> int:
    from common.messages import MessageError, decode_contract
    from wary.summary import RunSummary

    run_dir = Path(args.runs) / time.strftime("%Y-%m-%dT%H-%M-%S")
    try:
        specs = plan_services(args, run_dir)
    except ComposeError as exc:
        print(f"wary up: error: {exc}", file=sys.stderr)
        return 2
    if not specs:
        print("wary up: error: no service left to run", file=sys.stderr)
        return 2
    run_dir.mkdir(parents=True, exist_ok=True)
    live = None
    if args.rerun:
        from wary.replay import live_view
        live = live_view(args.rerun, run_dir)
    sock_dir = tempfile.mkdtemp(prefix="wary-")
    session, endpoint = open_rendezvous(sock_dir)
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    watch = session.declare_subscriber(
        f"nav/{args.robot}/**", lambda s: inbox.put((str(s.key_expr), s.payload.to_bytes(), time.monotonic())))
    launcher = Launcher(args.robot, session, run_dir)
    summary = RunSummary(measure_latency=not args.lockstep)

    def take(key: str, payload: bytes, t_recv: float) -> None:
        try:
            msg = decode_contract(key, payload)
        except MessageError:
            return   # the services count what they reject; the summary only reads
        if msg is None:
            return
        summary.add(key.rsplit("/", 1)[-1], msg, t_recv)
        if live is not None:
            live.log(key, msg)

    interrupted = threading.Event()
    signal.signal(signal.SIGINT, lambda *_: interrupted.set())
    signal.signal(signal.SIGTERM, lambda *_: interrupted.set())
    failure = None
    print(f"wary up: {len(specs)} services ({', '.join(s.name for s in specs)}), run folder {run_dir}")
    try:
        for spec in specs:
            for dep, condition in spec.depends_on.items():
                if dep in launcher.procs and condition == "service_healthy":
                    launcher.wait_alive(dep)
            if interrupted.is_set():
                break
            launcher.say(spec.name, "$ " + " ".join(spec.command))
            launcher.start(spec, endpoint)
        while not interrupted.is_set():
            try:
                key, payload, t_recv = inbox.get(timeout=0.1)
            except queue.Empty:
                key = None
            if key is not None:
                take(key, payload, t_recv)
            gone = launcher.exited()
            if gone:
                if gone.get("sim") == 0:
                    break     # the sim ran its --duration: the run is over
                name, code = next(iter(gone.items()))
                failure = f"{name} exited with status {code}; stopping the stack"
                break
    except ComposeError as exc:
        failure = str(exc)
    finally:
        codes = launcher.stop_all()
        watch.undeclare()   # only now: the answers to the sim's last scan come as it stops
        session.close()
        shutil.rmtree(sock_dir, ignore_errors=True)
    while not inbox.empty():
        take(*inbox.get())
    if live is not None:
        live.close()
    if failure:
        print(f"wary up: error: {failure}", file=sys.stderr)
    recordings = sorted(run_dir.glob("*.mcap"))
    if len(recordings) == 1:
        recordings[0].rename(run_dir / "run.mcap")
    figures = summary.figures()
    (run_dir / "summary.json").write_text(json.dumps({"figures": figures, "exit_codes": codes,
                                                      "services": [s.command for s in specs]}, indent=2))
    print(f"\nwary up: run summary ({run_dir})\n{summary.table()}")
    return 1 if failure or any(code != 0 for code in codes.values()) else 0
