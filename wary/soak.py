"""Soak test: the full stack in lockstep for hours of simulated time, cycling worlds and spawns.

The services of compose.yaml start once, through the stack launcher (wary/stack/), and
run for the whole soak; only the sim is started afresh for each episode, in the next of
empty, house and turtlebot3_world, at a seeded random spawn (navsim.core.random_spawn),
for --episode simulated seconds. At the end it prints, and writes to runs/<time>/soak.json:
ticks, stale and invalid commands, messages each service rejected, collisions, and each
service's resident memory near the start and near the end (the sim's from its first and
its last episode). Exit status 1 when a service failed or an error was counted (stale,
invalid or rejected); collisions are reported but measure the policy, not the stack.

examples:
  wary soak --hours 1                 one simulated hour (about 6-15 min of wall clock here)
  wary soak --minutes 1 --episode 20  the in-suite version: one episode in each world
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

from common.bus import add_robot_arg
from common.contract import WORLDS
from common.progress import Progress
from wary.compose import COMPOSE_FILE
from wary.errors import Interrupted, UsageError
from wary.places import MIB, add_runs_out_arg, check_output_place
from wary.stack import LaunchError, Stack, StackConfig, interrupt_on_signals, interruption_record, plan_services, service_line

# RSS is sampled this far into the first episode (imports done, buffers warm) and this far
# before the end of the last one.
WARM_S = 10.0
# After an episode's sim has exited, how long the watch may hear nothing before the episode's
# missing messages are given up on.
END_QUIET_S = 2.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hours", type=float, default=0.0, help="simulated hours to run")
    p.add_argument("--minutes", type=float, default=0.0, help="simulated minutes, added to --hours")
    p.add_argument("--episode", type=float, default=120.0, metavar="S",
                   help="simulated seconds per episode before the next world and spawn (default 120)")
    p.add_argument("--seed", type=int, default=0, help="seed of the spawns and the sims' noise (default 0)")
    add_robot_arg(p, "soak")
    add_runs_out_arg(p, "runs")
    p.add_argument("--compose", default=str(COMPOSE_FILE), help="the compose file to read (default compose.yaml)")


def rss_mib(pid: int) -> float | None:
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return round(int(line.split()[1]) / 1024, 1)
    except OSError:
        pass
    return None


def episodes(total_s: float, episode_s: float, seed: int):
    """(world, spawn, duration) for each episode, until total_s of simulated time."""
    import numpy as np

    from navsim.core import random_spawn

    rng = np.random.default_rng(seed)
    i, left = 0, total_s
    while left > 1e-9:
        world = WORLDS[i % len(WORLDS)]
        yield world, random_spawn(world, rng), min(episode_s, left)
        left -= episode_s
        i += 1


def run(args: argparse.Namespace) -> int:
    total = args.hours * 3600 + args.minutes * 60
    if not total > 0 or not args.episode > 0:
        raise UsageError("give a positive --hours or --minutes, and --episode")
    # The soak writes no recording: its logs and soak.json.
    run_dir = check_output_place(args.out, need_bytes=MIB) / time.strftime("%Y-%m-%dT%H-%M-%S")
    try:
        # The sim is started afresh for each episode, with that episode's options after these.
        specs = plan_services(StackConfig(robot=args.robot, duration=0, lockstep=True, compose=Path(args.compose)),
                              run_dir)
    except LaunchError as exc:
        raise UsageError(str(exc)) from None
    sim_spec = next(s for s in specs if s.name == "sim")
    services = [s for s in specs if s.name != "sim"]
    run_dir.mkdir(parents=True, exist_ok=True)
    plan = list(episodes(total, args.episode, args.seed))
    t0 = time.monotonic()
    progress = Progress("wary soak", total, "simulated s")
    with interrupt_on_signals() as interrupted, \
            Stack(args.robot, run_dir, lambda name, line: progress.print(service_line(name, line))) as stack:
        soak = Soak(stack, sim_spec, plan, args, progress, interrupted)
        try:
            for spec in services:
                stack.start(spec)
            for spec in services:
                stack.wait_alive(spec.name)
            failure = soak.run_episodes()
            statuses = {s.name: stack.status(s.name) for s in services}
        except LaunchError as exc:
            failure, statuses = str(exc), {}
    progress.close()
    codes = stack.codes
    rejected = {name: (st or {}).get("rejected") for name, st in statuses.items()}
    rejected["sim"] = sum(r for r in soak.sim_rejected if r is not None) if soak.sim_rejected else None
    figures = {"simulated_s": total, "episodes": len(plan), "wall_s": round(time.monotonic() - t0, 1),
               **soak.counts, "rejected": rejected, "rss_mib_start": soak.rss_start, "rss_mib_end": soak.rss_end,
               "exit_codes": codes, "failure": failure, **interruption_record(interrupted)}
    (run_dir / "soak.json").write_text(json.dumps(figures, indent=2))
    print_figures(figures, run_dir, [s.name for s in services] + ["sim"])
    if interrupted.is_set():
        raise Interrupted(interrupted.signum, f"the stack was stopped after {soak.counts['ticks']} ticks; kept its "
                                              f"figures so far in {run_dir / 'soak.json'} (\"interrupted\": true)")
    errors = figures["stale"] + figures["invalid"] + figures["undecodable"] + sum(r or 0 for r in rejected.values())
    return 1 if failure or errors or any(code != 0 for code in codes.values()) else 0


class Soak:
    """The episodes of one soak on a running stack, and what it counts while they run: messages
    by kind, the services' resident memory near the start and near the end, and what each
    episode's sim rejected."""

    def __init__(self, stack: Stack, sim_spec, plan: list, args: argparse.Namespace, progress: Progress, interrupted):
        self.stack, self.sim_spec, self.plan, self.args = stack, sim_spec, plan, args
        self.progress, self.interrupted = progress, interrupted
        self.counts = {"ticks": 0, "ok": 0, "stale": 0, "invalid": 0, "collisions": 0, "undecodable": 0}
        self.rss_start: dict[str, float | None] = {}
        self.rss_end: dict[str, float | None] = {}
        self.sim_rejected: list[int | None] = []
        self.sampled = False     # this episode's sim has been asked for its status
        self.episode = {"scans": 0, "commands": 0, "ended": False}    # what this episode's watch heard

    def run_episodes(self) -> str | None:
        """Each episode in turn, until the plan is done or a signal came: the failure, if a service failed."""
        for n, (world, (x, y, yaw), duration) in enumerate(self.plan):
            if self.interrupted.is_set():
                break
            self.stack.say("soak", f"episode {n + 1}/{len(self.plan)}: {world} from "
                                   f"({x:.2f}, {y:.2f}, {yaw:.2f}) for {duration:g} s")
            self.stack.start(self.sim_spec.with_command(self.sim_spec.command + [
                "--world", world, f"--spawn={x},{y},{yaw}", f"--duration={duration}",
                f"--seed={self.args.seed + n}"]))
            failure = self.run_episode(n, duration)
            if failure:
                return failure
        return None

    def run_episode(self, n: int, duration: float) -> str | None:
        """Count the stack's messages until episode n's sim has exited at its --duration and its
        last messages are in: the failure, if a service exited otherwise."""
        self.sampled = False
        self.episode = {"scans": 0, "commands": 0, "ended": False}
        quiet_since = None
        while not self.interrupted.is_set():
            got = self.stack.next_message(0.1)
            if got is not None:
                key, payload, _ = got
                self.count(n, duration, key, payload)
            gone = self.stack.exited()
            failed = {name: code for name, code in gone.items() if (name, code) != ("sim", 0)}
            if failed:
                name, code = next(iter(failed.items()))
                return f"{name} exited with status {code}"
            if gone:
                # The sim exits after its episode end without waiting for its last scan's
                # command, and on a busy machine the watch hears both late: the episode is
                # over once its end and a command for each of its scans are in (a quiet
                # END_QUIET_S bounds the wait when one never comes; it is then counted missing).
                e = self.episode
                if e["ended"] and e["commands"] >= e["scans"]:
                    break
                quiet_since = None if got is not None else quiet_since or time.monotonic()
                if quiet_since is not None and time.monotonic() - quiet_since > END_QUIET_S:
                    break
        return None

    def count(self, n: int, duration: float, key: str, payload: bytes) -> None:
        from common.messages import MessageError, decode_contract

        topic = key.rsplit("/", 1)[-1]
        try:
            msg = decode_contract(key, payload)
        except MessageError:
            self.counts["undecodable"] += 1
            return
        if msg is None:
            return
        if topic == "scan":
            self.episode["scans"] += 1
            self.count_tick(n, duration, msg["stamp"])
        elif topic == "cmd_vel":
            self.episode["commands"] += 1
            self.counts[msg["reason"]] += 1
        elif topic == "episode" and msg["event"] == "end":
            self.episode["ended"] = True
        elif topic == "collision":
            self.counts["collisions"] += 1

    def count_tick(self, n: int, duration: float, stamp: float) -> None:
        """A scan of episode n: one tick, and the samples that fall due at its stamp."""
        self.counts["ticks"] += 1
        self.progress.update(self.args.episode * n + stamp, f"episode {n + 1}/{len(self.plan)}")
        warm = min(WARM_S, duration / 2)
        if n == 0 and not self.rss_start and stamp >= warm:
            self.rss_start.update({name: rss_mib(p.pid) for name, p in self.stack.procs.items()})
        if n == len(self.plan) - 1 and not self.rss_end and stamp >= duration - warm:
            self.rss_end.update({name: rss_mib(p.pid) for name, p in self.stack.procs.items()})
        # Near its end, while it still answers (it exits at --duration).
        if not self.sampled and stamp >= duration - 1.0:
            st = self.stack.status("sim", timeout=1.0)
            self.sim_rejected.append(st["rejected"] if st else None)
            self.sampled = True


def print_figures(figures: dict, run_dir: Path, names: list[str]) -> None:
    print(f"\nwary soak: {figures['simulated_s']:g} simulated s in {figures['wall_s']:g} wall s ({run_dir})")
    print(f"  ticks {figures['ticks']}, commands ok {figures['ok']}, stale {figures['stale']}, "
          f"invalid {figures['invalid']}, collisions {figures['collisions']}")
    print(f"  {'service':<9} {'rejected':>8} {'RSS start MiB':>14} {'RSS end MiB':>12}")
    for name in names:
        print(f"  {name:<9} {str(figures['rejected'].get(name)):>8} {str(figures['rss_mib_start'].get(name)):>14} "
              f"{str(figures['rss_mib_end'].get(name)):>12}")
    if figures["failure"]:
        print(f"wary soak: error: {figures['failure']}", file=sys.stderr)
