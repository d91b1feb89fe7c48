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
from wary.compose import COMPOSE_FILE, ROOT
from wary.errors import Interrupted, UsageError
from wary.places import MIB, add_runs_out_arg, check_output_place
from wary.stack import LaunchError, Stack, StackConfig, interrupt_on_signals, interruption_record, plan_services, service_line

# RSS is sampled this far into the first episode (imports done, buffers warm) and this far
# before the end of the last one.
WARM_S = 10.0


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--hours", type=float, default=0.0, help="simulated hours to run")
    p.add_argument("--minutes", type=float, default=0.0, help="simulated minutes, added to --hours")
    p.add_argument("--episode", type=float, default=120.0, metavar="S",
                   help="simulated seconds per episode before the next world and spawn (default 120)")
    p.add_argument("--seed", type=int, default=0, help="seed of the spawns and the sims' noise (default 0)")
    add_robot_arg(p, "soak")
    add_runs_out_arg(p, str(ROOT / "runs"))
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
    from common.messages import MessageError, decode_contract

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
    counts = {"ticks": 0, "ok": 0, "stale": 0, "invalid": 0, "collisions": 0, "undecodable": 0}
    rss_start: dict[str, float | None] = {}
    rss_end: dict[str, float | None] = {}
    sim_rejected: list[int | None] = []
    failure, plan_of_episodes = None, list(episodes(total, args.episode, args.seed))
    t0 = time.monotonic()
    progress = Progress("wary soak", total, "simulated s")
    with interrupt_on_signals() as interrupted, \
            Stack(args.robot, run_dir, lambda name, line: progress.print(service_line(name, line))) as stack:
        try:
            for spec in services:
                stack.start(spec)
            for spec in services:
                stack.wait_alive(spec.name)
            for n, (world, (x, y, yaw), duration) in enumerate(plan_of_episodes):
                if interrupted.is_set():
                    break
                stack.say("soak", f"episode {n + 1}/{len(plan_of_episodes)}: {world} from "
                                  f"({x:.2f}, {y:.2f}, {yaw:.2f}) for {duration:g} s")
                stack.start(sim_spec.with_command(sim_spec.command + [
                    "--world", world, f"--spawn={x},{y},{yaw}", f"--duration={duration}",
                    f"--seed={args.seed + n}"]))
                sampled = False
                while not interrupted.is_set():
                    got = stack.next_message(0.1)
                    if got is not None:
                        key, payload, _ = got
                        topic = key.rsplit("/", 1)[-1]
                        try:
                            msg = decode_contract(key, payload)
                        except MessageError:
                            counts["undecodable"] += 1
                            continue
                        if msg is None:
                            continue
                        if topic == "scan":
                            counts["ticks"] += 1
                            progress.update(args.episode * n + msg["stamp"], f"episode {n + 1}/{len(plan_of_episodes)}")
                            first = n == 0 and not rss_start and msg["stamp"] >= min(WARM_S, duration / 2)
                            last = n == len(plan_of_episodes) - 1 and msg["stamp"] >= duration - min(WARM_S, duration / 2)
                            if first:
                                rss_start.update({name: rss_mib(p.pid) for name, p in stack.procs.items()})
                            if last and not rss_end:
                                rss_end.update({name: rss_mib(p.pid) for name, p in stack.procs.items()})
                            # Near its end, while it still answers (it exits at --duration).
                            if not sampled and msg["stamp"] >= duration - 1.0:
                                st = stack.status("sim", timeout=1.0)
                                sim_rejected.append(st["rejected"] if st else None)
                                sampled = True
                        elif topic == "cmd_vel":
                            counts[msg["reason"]] += 1
                        elif topic == "collision":
                            counts["collisions"] += 1
                    gone = stack.exited()
                    if gone.get("sim") == 0 and got is None:
                        break     # the episode ran its --duration, and its last messages are counted
                    if gone:
                        name, code = next(iter(gone.items()))
                        failure = f"{name} exited with status {code}"
                        break
                if failure:
                    break
            statuses = {s.name: stack.status(s.name) for s in services}
        except LaunchError as exc:
            failure, statuses = str(exc), {}
    progress.close()
    codes = stack.codes
    rejected = {name: (st or {}).get("rejected") for name, st in statuses.items()}
    rejected["sim"] = sum(r for r in sim_rejected if r is not None) if sim_rejected else None
    figures = {"simulated_s": total, "episodes": len(plan_of_episodes), "wall_s": round(time.monotonic() - t0, 1),
               **counts, "rejected": rejected, "rss_mib_start": rss_start, "rss_mib_end": rss_end,
               "exit_codes": codes, "failure": failure, **interruption_record(interrupted)}
    (run_dir / "soak.json").write_text(json.dumps(figures, indent=2))
    print(f"\nwary soak: {total:g} simulated s in {figures['wall_s']:g} wall s ({run_dir})")
    print(f"  ticks {counts['ticks']}, commands ok {counts['ok']}, stale {counts['stale']}, "
          f"invalid {counts['invalid']}, collisions {counts['collisions']}")
    print(f"  {'service':<9} {'rejected':>8} {'RSS start MiB':>14} {'RSS end MiB':>12}")
    for name in [s.name for s in services] + ["sim"]:
        print(f"  {name:<9} {str(rejected.get(name)):>8} {str(rss_start.get(name)):>14} {str(rss_end.get(name)):>12}")
    if failure:
        print(f"wary soak: error: {failure}", file=sys.stderr)
    if interrupted.is_set():
        raise Interrupted(interrupted.signum, f"the stack was stopped after {counts['ticks']} ticks; kept its "
                                              f"figures so far in {run_dir / 'soak.json'} (\"interrupted\": true)")
    errors = counts["stale"] + counts["invalid"] + counts["undecodable"] + sum(r or 0 for r in rejected.values())
    return 1 if failure or errors or any(code != 0 for code in codes.values()) else 0
