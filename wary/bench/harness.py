"""What every section is handed (`Bench`), and the stack that latency, lockstep and the
recorder share: compose's services, up once, a fresh sim per run."""
from __future__ import annotations

import subprocess
import time
from dataclasses import dataclass
from pathlib import Path

from wary import stack as launcher
from wary.bench.plan import Plan
from wary.bench.stats import SectionProgress


class Stack(launcher.Stack):
    """Services from compose.yaml started by the stack launcher on a rendezvous of their
    own; the sim is started once per run, with that run's options, so one set of services
    serves every run. The services' lines go to their logs in the run folder only."""

    def __init__(self, run_dir: Path, robot: str, only: list[str], extra: dict[str, list[str]] | None = None):
        super().__init__(robot, run_dir)
        run_dir.mkdir(parents=True, exist_ok=True)
        # duration 0: the sim gets each run's duration from run_sim instead.
        specs = launcher.plan_services(launcher.StackConfig(
            robot=robot, duration=0, only=tuple(only), options={k: tuple(v) for k, v in (extra or {}).items()}),
            run_dir)
        self.sim = next((s for s in specs if s.name == "sim"), None)
        self.services = [s for s in specs if s.name != "sim"]

    def __enter__(self) -> "Stack":
        super().__enter__()
        try:
            for spec in self.services:
                self.start(spec)
            for spec in self.services:
                self.wait_alive(spec.name)
        except BaseException:
            self.close()
            raise
        return self

    def run_sim(self, options: list[str], timeout: float, cpu: dict | None = None) -> list[tuple[str, bytes, float]]:
        """One sim run to its --duration; every message on nav/<robot>/** meanwhile. With
        `cpu` (a dict), fills it with each service's CPU seconds from the first message of
        the run to the sim's exit (the sim's start-up, before its first scan, not counted)."""
        # A fresh arbiter per run: the new sim counts from seq 0 again, and the arbiter drops
        # a policy or risk that overtakes its scan when that seq was closed in the last run.
        arbiter = next((s for s in self.services if s.name == "arbiter"), None)
        if arbiter is not None and "sim" in self.procs:
            self.restart(arbiter)
        self.drain()
        self.start(self.sim.with_command(self.sim.command + options))
        sim, end = self.procs["sim"], time.monotonic() + timeout
        try:
            if cpu is None:
                sim.wait(timeout)
            else:   # polled, to mark the first message
                first = None
                while self.poll("sim") is None:
                    if time.monotonic() > end:
                        raise subprocess.TimeoutExpired(sim.args, timeout)
                    if first is None and not self.inbox.empty():
                        first = self.cpu_seconds()
                    time.sleep(0.02)
                after = self.cpu_seconds()
                cpu.update({k: after[k] - v for k, v in (first or {}).items() if k in after})
        except subprocess.TimeoutExpired:
            raise RuntimeError(f"sim {' '.join(options)} did not finish within {timeout:.0f} s "
                               f"(see {self.run_dir / 'sim.log'})") from None
        if self.procs["sim"].returncode != 0:
            raise RuntimeError(f"sim exited with {self.procs['sim'].returncode} (see {self.run_dir / 'sim.log'})")
        time.sleep(0.5)   # the answers to the last scan are still on their way
        return self.drain()


def summarize_run(messages) -> tuple:
    """(RunSummary, wall seconds from the first scan to the last command) of one sim run."""
    from common.messages import MessageError, decode_contract
    from wary.summary import RunSummary

    summary = RunSummary()
    first = last = None
    for key, payload, t in messages:
        try:
            msg = decode_contract(key, payload)
        except MessageError:
            continue
        if msg is None:
            continue
        topic = key.rsplit("/", 1)[-1]
        summary.add(topic, msg, t)
        if topic == "scan" and first is None:
            first = t
        if topic == "cmd_vel":
            last = t
    return summary, (last - first) if first is not None and last is not None else None


@dataclass
class Bench:
    """A section's inputs: the plan, the progress line, a folder for its services' logs, and
    the shared stack (None for a section not in STACK_SECTIONS)."""
    plan: Plan
    progress: SectionProgress
    run_dir: Path
    stack: Stack | None = None
