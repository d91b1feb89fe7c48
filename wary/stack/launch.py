"""One run to the sim's --duration: check, start, watch, stop, the summary (run, one_run,
RunResult), and the live rerun view that watches it.
"""
from __future__ import annotations

import contextlib
import json
import math
import resource
import shutil
import signal
import time
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

from common.bus import check_answering
from wary.errors import Interrupted
from wary.stack.config import NO_ROS2_ROUTER, RECORDING, LaunchError, Service, StackConfig, check, plan_services
from wary.stack.processes import Interruption, Stack, interrupt_on_signals

if TYPE_CHECKING:
    from wary.summary import RunSummary

STATUS_S = 0.5                       # how often a run's status line is renewed
EXIT_CHECK_S = 0.02                  # how often the watch looks for a service that exited, while messages come
# A run in which more than this share of the ticks were stops did not drive: it fails.
MOST_TICKS = 0.5


@dataclass
class RunResult:
    run_dir: Path
    figures: dict
    exit_codes: dict[str, int | None]
    failure: str | None        # why the run failed (a service, a start-up, most ticks stops), else None
    summary: "RunSummary"      # what the run did, from its messages (its .table() is what wary up prints)
    wall_s: float
    interrupted: int | None = None   # the signal (SIGINT, SIGTERM) that cut the run short, else None

    @property
    def ok(self) -> bool:
        return self.failure is None and all(code == 0 for code in self.exit_codes.values())

    @property
    def recording(self) -> Path:
        return self.run_dir / RECORDING


def _stops_verdict(figures: dict) -> str | None:
    """Why a run in which most ticks were stops failed, or None."""
    stops = figures.get("stops")
    ticks = figures.get("ticks", 0)
    if not stops or not ticks or sum(stops.values()) <= MOST_TICKS * ticks:
        return None
    return (f"{sum(stops.values())} of {ticks} ticks were stops (stale {stops['stale']}, invalid "
            f"{stops['invalid']}): the arbiter did not get the policy's and the safety's answers in time, "
            f"or could not use them; see policy.log, safety.log and arbiter.log")


class _LiveView:
    """`--rerun` while the stack runs; a viewer's failure costs the view, never the run."""

    def __init__(self, mode: str, run_dir: Path, say, bind: str):
        from wary.viewer import ViewerError, live_view

        self.say, self.logger = say, None
        try:
            self.logger = live_view(mode, run_dir, bind)
        except ViewerError as exc:
            say("wary", f"rerun: {exc}; the run goes on without a live view (wary replay its run.mcap later)")

    def log(self, key: str, msg: dict) -> None:
        if self.logger is None:
            return
        try:
            self.logger.log(key, msg)
        except Exception as exc:   # the viewer's sinks raise when it went away
            self._drop(exc)

    def close(self) -> None:
        if self.logger is not None:
            try:
                self.logger.close()
            except Exception as exc:
                self._drop(exc)

    def _drop(self, exc: Exception) -> None:
        self.say("wary", f"rerun: the live view stopped: {str(exc).strip().splitlines()[0]}")
        self.logger = None


def own_cpu_s() -> float:
    """This process's CPU s so far (every thread: the watch, the pumps, the summaries)."""
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def write_cpu(path: Path, stack: Stack, launcher_s: float, robot_ticks: int) -> None:
    """Where a stack's CPU went (cpu.json; `wary bench`'s campaign section adds these up):
    each service's CPU s until the sim started (`start_up_s`; every other service was
    ready by then, and the sim's own start-up is in its ticking), from then to the stop
    (`ticking_s`), and from the stop to its exit (`teardown_s`); the launcher's own."""
    ready, stop, end = stack.cpu_at_sim_start, stack.cpu_at_stop, stack.cpu_seconds()
    path.write_text(json.dumps({
        "robot_ticks": robot_ticks, "launcher_s": round(launcher_s, 3),
        "start_up_s": {n: round(ready.get(n, 0.0), 3) for n in stop},
        "ticking_s": {n: round(c - ready.get(n, 0.0), 3) for n, c in stop.items()},
        "teardown_s": {n: round(end.get(n, c) - c, 3) for n, c in stop.items()}}, indent=1))


def run(config: StackConfig, run_dir: Path, say=None, status=None) -> RunResult:
    """One run of the stack to the sim's --duration (or until SIGINT/SIGTERM) into run_dir.

    Raises LaunchError, before anything starts or a folder is made, for what `check` refuses.
    `say(name, line)` shows progress and the services' lines (None: quiet; all in the logs);
    `status(summary)` gets the RunSummary so far every STATUS_S seconds (for a status line or
    a progress bar)."""
    from wary.summary import RunSummary

    services = plan_services(config, run_dir)
    check(config, services)
    if config.ros2:
        check_answering(list(config.ros2), "--connect", NO_ROS2_ROUTER)
    made = next((folder for folder in (*reversed(run_dir.parents), run_dir) if not folder.exists()), None)
    run_dir.mkdir(parents=True, exist_ok=True)
    config_file = write_run_config(run_dir, config, [s.command for s in services])
    services = [told_of(s, config_file) for s in services]
    shout = say or (lambda name, line: None)
    summary = RunSummary(measure_latency=not config.lockstep)
    views = _views(config, run_dir, shout)
    t0, own0 = time.monotonic(), own_cpu_s()
    stack = Stack(config.robot, run_dir, say, config.secure, config.ros2)
    with interrupt_on_signals() as interrupted, _opened(stack, made, views, interrupted):
        _announce(config, services, run_dir, stack, shout)
        seconds = config.duration if config.ros2 and config.duration else math.inf
        failure = start_and_watch(stack, lambda: stack.start_in_order(services, interrupted), _taker(summary, views),
                                  interrupted, seconds, _every(STATUS_S, lambda: status(summary)) if status else None)
    recordings = sorted(run_dir.glob("*.mcap"))
    if len(recordings) == 1 and recordings[0].name != RECORDING.name:
        recordings[0].rename(run_dir / RECORDING)   # a --replace'd recorder names files its own way
    figures = summary.figures()
    write_cpu(run_dir / "cpu.json", stack, own_cpu_s() - own0, figures.get("ticks", 0))
    failure = failure or _stops_verdict(figures)
    (run_dir / "summary.json").write_text(json.dumps(
        {"figures": figures, "exit_codes": stack.codes, "failure": failure, "seeds": config.seeds(),
         "services": [s.command for s in services], **interruption_record(interrupted)}, indent=2))
    result = RunResult(run_dir, figures, stack.codes, failure, summary, time.monotonic() - t0, interrupted.signum)
    for view in views:
        view.close()   # last: a viewer that hangs or fails cannot cost the summary or the files
    return result


@contextlib.contextmanager
def _opened(stack: Stack, made: Path | None, views: list, interrupted: Interruption):
    """`stack` with its rendezvous open, closed at the end. One that did not open (a --ros2
    router that gave no session) ran nothing: the live views close and `made`, the topmost
    folder this run made, goes, so that a failed start leaves no run behind; Interrupted
    where a signal came while it waited (Zenoh's open does not give way to one)."""
    try:
        stack.__enter__()
    except BaseException:
        for view in views:
            view.close()
        if made is not None:
            shutil.rmtree(made, ignore_errors=True)
        if interrupted.is_set():
            raise Interrupted(interrupted.signum, "nothing had started; no run folder kept") from None
        raise
    try:
        yield stack
    finally:
        stack.close()


def write_run_config(run_dir: Path, config: StackConfig, commands: list[list[str]], **more) -> Path:
    """run_dir/config.json: the run's StackConfig, every seed in force, `more` and the services'
    command lines."""
    path = run_dir / "config.json"
    path.write_text(json.dumps({**asdict(config), "compose": str(config.compose), "seeds": config.seeds(), **more,
                                "services": commands}, indent=2, default=str))
    return path


def told_of(service: Service, config_file: Path) -> Service:
    """A recorder (not a --replace'd one) given the run's config.json, which it keeps in
    run.mcap's metadata; any other service as it is."""
    if service.name.partition(".")[0] != "recorder" or service.config is None:
        return service
    return replace(service, config=replace(service.config, run_config=str(config_file.absolute())))


def _views(config: StackConfig, run_dir: Path, shout) -> list:
    """The live views the run is shown in as it goes (--rerun, --foxglove): each has log(key, msg), close()."""
    views = [_LiveView(config.rerun, run_dir, shout, config.rerun_bind)] if config.rerun else []
    if config.foxglove:
        from wary.export import FoxgloveLive
        views.append(FoxgloveLive(config.foxglove, shout))
    return views


def _taker(summary: "RunSummary", views: list):
    """take(key, payload, t_recv): a watched message into the summary and the live views."""
    from common.messages import MessageError, decode_contract

    def take(key: str, payload: bytes, t_recv: float) -> None:
        try:
            msg = decode_contract(key, payload)
        except MessageError:
            return   # the services count what they reject; the summary only reads
        if msg is None:
            return
        summary.add(key.rsplit("/", 1)[-1], msg, t_recv)
        for view in views:
            view.log(key, msg)
    return take


def _every(seconds: float, call):
    """A function that calls `call()` when at least `seconds` have passed since it last did."""
    due = time.monotonic()

    def each() -> None:
        nonlocal due
        if time.monotonic() >= due:
            call()
            due = time.monotonic() + seconds
    return each


def _announce(config: StackConfig, services: list[Service], run_dir: Path, stack: Stack, shout) -> None:
    shout("wary", f"{len(services)} services ({', '.join(s.name for s in services)}), run folder {run_dir}")
    shout("wary", f"NAV_CONNECT={stack.endpoint}")
    if config.secure:
        shout("wary", f"secure: mutual TLS, one identity per service, ACL denying by default; a trusted "
                      f"tool joins with NAV_ZENOH_CONFIG={stack.identity_config('operator')} (e.g. "
                      f"NAV_CONNECT={stack.endpoint} NAV_ZENOH_CONFIG=... python -m common.health sim)")


def start_and_watch(stack: Stack, start, take, interrupted, seconds: float = math.inf, each=None) -> str | None:
    """`start()` the services, then `watch` them, for at most `seconds` more; the failure (a
    service that exited, one that did not start), or None. However it ends, the stack is
    closed and its last messages taken."""
    try:
        start()
        return watch(stack, take, interrupted, time.monotonic() + seconds, each)
    except LaunchError as exc:
        return str(exc)
    finally:
        stack.close()
        for got in stack.drain():
            take(*got)


def interruption_record(interrupted: Interruption) -> dict:
    """What a run's summary.json says of a signal that cut it short (CONTRACT: "interrupted")."""
    if not interrupted.is_set():
        return {"interrupted": False}
    return {"interrupted": True, "signal": signal.Signals(interrupted.signum).name}


def watch(stack: Stack, take, interrupted, ends: float = math.inf, each=None) -> str | None:
    """Hand `take(key, payload, t_recv)` every watched message until the sim exits 0 (the
    run is over), `ends` (time.monotonic()) or an interrupt; `each()` after every wait.
    The failure, when another service exited first; else None."""
    checked = 0.0
    while not interrupted.is_set() and time.monotonic() < ends:
        got = stack.next_message(0.1)
        if got is not None:
            take(*got)
        if each is not None:
            each()
        # The services' exits at most every EXIT_CHECK_S: a fleet's messages come by the
        # thousand a second, and a look is a system call a process.
        if got is not None and time.monotonic() - checked < EXIT_CHECK_S:
            continue
        checked = time.monotonic()
        gone = stack.exited()
        if gone:
            if gone.get("sim") == 0:
                return None
            name, code = next(iter(gone.items()))
            return f"{name} exited with status {code}; stopping the stack"
    return None


def one_run(config: StackConfig, run_dir: Path, say=None, status=None) -> RunResult:
    """`run` into a folder of its own that is replaced whole (collect, dagger, reproduce);
    RuntimeError naming the logs when the run did not complete, Interrupted when a signal
    cut it short (its files closed, its summary.json saying so)."""
    shutil.rmtree(run_dir, ignore_errors=True)
    try:
        result = run(config, run_dir, say, status)
    except LaunchError as exc:
        raise RuntimeError(str(exc)) from None
    if result.interrupted:
        raise Interrupted(result.interrupted, f"the run in {run_dir} was cut short: its recording is partial")
    if not result.ok or not result.recording.exists():
        raise RuntimeError(f"the stack's run failed ({result.failure or result.exit_codes}); "
                           f"its logs are in {run_dir}")
    return result
