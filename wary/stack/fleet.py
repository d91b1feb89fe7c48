"""Several lockstep runs in one stack (`fleet_run`): one sim process stepping every run's
robot (`services.sim --fleet`), one --fleet policy, safety and arbiter serving them all, and
a recorder per run writing that run's own run.mcap.

Each run keeps what it would have alone: its world, spawn, seed and duration (the sim gives
each robot a MuJoCo world of its own), its dropout masks (the fleet policy draws a
robot's masks as a policy of its own seeded as the run's would be: --robot-seed), its
pairing (the arbiter pairs each robot apart), and so its trajectory and figures, bit for
bit (tests/test_fleet_stack.py). What the runs share is the processes: one start-up of
torch and MuJoCo for all of them, and one batched policy pass a tick.

The runs differ only in what each robot has of its own (world, spawn, seed, duration); the
shared services' options must be the same for all (the same model, mode, samples), or
LaunchError says which differs.
"""
from __future__ import annotations

import json
import time
from dataclasses import asdict, replace
from pathlib import Path

from common import keys
from common.contract import DEFAULT_WORLD
from wary.stack.config import LaunchError, StackConfig, _units, check, option_value, plan_services, with_options
from wary.stack.launch import RunResult, _stops_verdict, interruption_record, watch
from wary.stack.processes import Stack, interrupt_on_signals

FLEET_ROBOT = "fleet"                  # the shared services' status and liveliness go under nav/fleet/
SHARED = ("policy", "safety", "arbiter")
# The sim's options that each robot has of its own, in the --fleet file instead.
OWN_SIM_OPTIONS = ("--world", "--spawn", "--seed", "--duration")
# What a fleet cannot share: each needs a stack of its own.
ALONE_ONLY = ("replace", "secure", "ros2", "rerun", "foxglove")


def without(command: list[str], flags: tuple[str, ...]) -> list[str]:
    """`command` less every `--flag V` / `--flag=V` of `flags`."""
    return [t for flag, tokens in _units(command) if flag not in flags for t in tokens]


def fleet_robots(configs: list[StackConfig]) -> list[str]:
    """Each run's robot name in the fleet: its own name, numbered, so that names never meet."""
    return [f"{c.robot}_{i}" for i, c in enumerate(configs)]


def _check_fleet(configs: list[StackConfig]) -> None:
    if not configs:
        raise LaunchError("a fleet needs at least one run")
    for c in configs:
        if not c.lockstep:
            raise LaunchError("a fleet runs in lockstep only: every run's config needs lockstep=True")
        if not c.duration:
            raise LaunchError("a fleet's runs each need a duration (simulated seconds), not 0")
        used = [name for name in ALONE_ONLY if getattr(c, name)]
        if used:
            raise LaunchError(f"a fleet cannot share a stack with {', '.join(used)}: run that config alone")


def _same(commands: list[list[str]], name: str) -> list[str]:
    if any(c != commands[0] for c in commands[1:]):
        differ = next(c for c in commands[1:] if c != commands[0])
        raise LaunchError(f"the fleet's runs give {name} different options ({' '.join(commands[0][3:])} against "
                          f"{' '.join(differ[3:])}): only world, spawn, seed and duration may differ")
    return commands[0]


def plan_fleet(configs: list[StackConfig], run_dirs: list[Path], fleet_dir: Path):
    """(the shared services' and the recorders' specs, the sim's spec, the --fleet file's
    entries, the configs under their fleet robot names); LaunchError for a fleet that cannot be."""
    _check_fleet(configs)
    configs = [replace(c, robot=r) for c, r in zip(configs, fleet_robots(configs))]
    plans = []
    for c, d in zip(configs, run_dirs):
        specs = plan_services(c, d)
        check(c, specs)
        plans.append({s.name: s for s in specs})
    if any(set(p) != set(plans[0]) for p in plans) or "sim" not in plans[0]:
        raise LaunchError("the fleet's runs must run the same services, the sim among them")
    others = sorted(set(plans[0]) - {"sim", "recorder", *SHARED})
    if others:
        raise LaunchError(f"a fleet runs the sim, {', '.join(SHARED)} and the recorder; {', '.join(others)} "
                          f"has no fleet mode: leave it out (StackConfig.only) or run the configs alone")
    services = []
    for name in SHARED:
        if name in plans[0]:
            commands = [without(p[name].command, ("--seed",)) for p in plans]
            fleet = ["--fleet", f"--robot={FLEET_ROBOT}"]
            if name == "policy":   # each robot the masks of a policy of its own with its run's --seed
                fleet += [f"--robot-seed={c.robot}={option_value(p[name].command, '--seed')}"
                          for c, p in zip(configs, plans)]
            services.append(replace(plans[0][name], command=with_options(_same(commands, name), fleet)))
    for c, p in zip(configs, plans):
        if "recorder" in p:
            # Its own robot's keys, and the model announcements every run's recording has.
            own = [f"--robot={c.robot}", f"--keys=nav/{c.robot}/**", f"--keys={keys.MODEL}"]
            services.append(replace(p["recorder"], name=f"recorder.{c.robot}",
                                    command=with_options(p["recorder"].command, own)))
    entries = []
    for c, p in zip(configs, plans):
        command = p["sim"].command
        spawn = option_value(command, "--spawn")
        entries.append({"robot": c.robot, "world": option_value(command, "--world") or DEFAULT_WORLD,
                        "spawn": [float(v) for v in spawn.split(",")] if spawn else None,
                        "seed": int(option_value(command, "--seed") or 0),
                        "duration": float(option_value(command, "--duration"))})
    sim_command = _same([without(p["sim"].command, OWN_SIM_OPTIONS) for p in plans], "sim")
    sim = replace(plans[0]["sim"], command=with_options(
        sim_command, [f"--fleet={(fleet_dir / 'fleet.json').absolute()}", f"--robot={FLEET_ROBOT}"]))
    return services, sim, entries, configs


def fleet_run(configs: list[StackConfig], run_dirs: list[Path], fleet_dir: Path, say=None) -> list[RunResult]:
    """Every config's run to its duration in one fleet stack; each run's files (run.mcap,
    config.json, summary.json) in its own run_dirs entry, the services' logs in fleet_dir.
    One RunResult a run, in order. LaunchError for configs that cannot share a stack."""
    from common.messages import MessageError, decode_contract
    from wary.summary import RunSummary

    services, sim, entries, configs = plan_fleet(configs, run_dirs, fleet_dir)
    fleet_dir.mkdir(parents=True, exist_ok=True)
    (fleet_dir / "fleet.json").write_text(json.dumps(entries, indent=1))
    commands = [s.command for s in services] + [sim.command]
    for c, d in zip(configs, run_dirs):
        d.mkdir(parents=True, exist_ok=True)
        (d / "config.json").write_text(json.dumps(
            {**asdict(c), "compose": str(c.compose), "seeds": c.seeds(), "fleet": str(fleet_dir),
             "services": commands}, indent=2, default=str))
    for spec, d in zip([s for s in services if s.name.startswith("recorder.")], run_dirs):
        spec.command.append(f"--run-config={(d / 'config.json').absolute()}")   # kept in run.mcap's metadata
    summaries = {c.robot: RunSummary(measure_latency=False) for c in configs}
    failure = None
    t0 = time.monotonic()

    def take(key: str, payload: bytes, t_recv: float) -> None:
        summary = summaries.get(keys.robot_of(key))
        if summary is None:
            return
        try:
            msg = decode_contract(key, payload)
        except MessageError:
            return   # the services count what they reject; the summaries only read
        if msg is not None:
            summary.add(key.rsplit("/", 1)[-1], msg, t_recv)

    with interrupt_on_signals() as interrupted, Stack(FLEET_ROBOT, fleet_dir, say, watch="nav/**") as stack:
        try:
            for spec in services:
                stack.start(spec)
            for spec in services:
                robot = spec.name.partition(".")[2] or FLEET_ROBOT
                stack.wait_alive(spec.name, robot=robot, service=spec.name.partition(".")[0])
            if not interrupted.is_set():
                stack.start(sim)
            failure = watch(stack, take, interrupted)      # the sim ends once every robot has
        except LaunchError as exc:
            failure = str(exc)
        finally:
            stack.close()
            for got in stack.drain():
                take(*got)
    wall = time.monotonic() - t0
    results = []
    for c, d in zip(configs, run_dirs):
        figures = summaries[c.robot].figures()
        why = failure or _stops_verdict(figures)
        (d / "summary.json").write_text(json.dumps(
            {"figures": figures, "exit_codes": stack.codes, "failure": why, "seeds": c.seeds(),
             "services": commands, "fleet": str(fleet_dir), **interruption_record(interrupted)}, indent=2))
        results.append(RunResult(d, figures, stack.codes, why, summaries[c.robot], wall, interrupted.signum))
    return results
