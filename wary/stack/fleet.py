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

import dataclasses
import json
import time
from dataclasses import replace
from pathlib import Path

from common import keys
from common.contract import DEFAULT_WORLD
from services.sim.config import parse_spawn
from wary.stack.config import LaunchError, Service, StackConfig, check, plan_services
from wary.stack.launch import (
    RunResult,
    _stops_verdict,
    interruption_record,
    own_cpu_s,
    start_and_watch,
    told_of,
    write_cpu,
    write_run_config,
)
from wary.stack.processes import Stack, interrupt_on_signals

FLEET_ROBOT = "fleet"                  # the shared services' status and liveliness go under nav/fleet/
SHARED = ("policy", "safety", "arbiter")
# The sim's fields that each robot has of its own, in the --fleet file instead; the policy's
# seed, each robot's by --robot-seed.
OWN = {"sim": ("world", "spawn", "seed", "duration"), "policy": ("seed",)}
# What a fleet cannot share: each needs a stack of its own.
ALONE_ONLY = ("replace", "secure", "ros2", "rerun", "foxglove")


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


def _shared(services: list[Service], **fleet) -> Service:
    """The one service of the runs' `services` (each less the fields a robot has of its own),
    with the fleet's `fleet` fields and robot; LaunchError when the runs differ in more."""
    name = services[0].name
    default = {f.name: f.default for f in dataclasses.fields(services[0].config)}
    alike = [replace(s, config=replace(s.config, **{k: default[k] for k in OWN.get(name, ())})) for s in services]
    differ = next((s for s in alike[1:] if (s.config, s.bus) != (alike[0].config, alike[0].bus)), None)
    if differ is not None:
        raise LaunchError(f"the fleet's runs give {name} different options ({' '.join(alike[0].command[3:])} against "
                          f"{' '.join(differ.command[3:])}): only world, spawn, seed and duration may differ")
    return replace(alike[0], config=replace(alike[0].config, **fleet), bus=replace(alike[0].bus, robot=FLEET_ROBOT))


def plan_fleet(configs: list[StackConfig], run_dirs: list[Path], fleet_dir: Path):
    """(the shared services' and the recorders' plans, the sim's, the --fleet file's entries,
    the configs under their fleet robot names); LaunchError for a fleet that cannot be."""
    _check_fleet(configs)
    configs = [replace(c, robot=r) for c, r in zip(configs, fleet_robots(configs))]
    plans = []
    for c, d in zip(configs, run_dirs):
        services = plan_services(c, d)
        check(c, services)
        plans.append({s.name: s for s in services})
    if any(set(p) != set(plans[0]) for p in plans) or "sim" not in plans[0]:
        raise LaunchError("the fleet's runs must run the same services, the sim among them")
    others = sorted(set(plans[0]) - {"sim", "recorder", *SHARED})
    if others:
        raise LaunchError(f"a fleet runs the sim, {', '.join(SHARED)} and the recorder; {', '.join(others)} "
                          f"has no fleet mode: leave it out (StackConfig.only) or run the configs alone")
    services = []
    for name in SHARED:
        if name in plans[0]:
            # The policy gives each robot the masks of a policy of its own with its run's seed.
            seeds = {"robot_seed": tuple(f"{c.robot}={p[name].config.seed}" for c, p in zip(configs, plans))
                     } if name == "policy" else {}
            services.append(_shared([p[name] for p in plans], fleet=True, **seeds))
    for c, p in zip(configs, plans):
        if "recorder" in p:
            # Its own robot's keys, and the model announcements every run's recording has.
            recorder = p["recorder"]
            services.append(replace(recorder, name=f"recorder.{c.robot}", bus=replace(recorder.bus, robot=c.robot),
                                    config=replace(recorder.config, keys=(f"nav/{c.robot}/**", keys.MODEL))))
    entries = []
    for c, p in zip(configs, plans):
        sim = p["sim"].config
        entries.append({"robot": c.robot, "world": sim.world or DEFAULT_WORLD,
                        "spawn": list(parse_spawn(sim.spawn)) if sim.spawn else None,
                        "seed": sim.seed or 0, "duration": sim.duration})
    sim = _shared([p["sim"] for p in plans], fleet=str((fleet_dir / "fleet.json").absolute()))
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
        write_run_config(d, c, commands, fleet=str(fleet_dir))
    recorders = iter(run_dirs)
    services = [told_of(s, next(recorders) / "config.json") if s.name.startswith("recorder.") else s
                for s in services]
    commands = [s.command for s in services] + [sim.command]
    summaries = {c.robot: RunSummary(measure_latency=False) for c in configs}
    t0, own0 = time.monotonic(), own_cpu_s()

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

    def start() -> None:
        for spec in services:
            stack.start(spec)
        for spec in services:
            robot = spec.name.partition(".")[2] or FLEET_ROBOT
            stack.wait_alive(spec.name, robot=robot, service=spec.name.partition(".")[0])
        if not interrupted.is_set():
            stack.start(sim)

    with interrupt_on_signals() as interrupted, Stack(FLEET_ROBOT, fleet_dir, say, watch="nav/**") as stack:
        failure = start_and_watch(stack, start, take, interrupted)      # the sim ends once every robot has
    wall = time.monotonic() - t0
    write_cpu(fleet_dir / "cpu.json", stack, own_cpu_s() - own0,
              sum(s.figures().get("ticks", 0) for s in summaries.values()))
    results = []
    for c, d in zip(configs, run_dirs):
        figures = summaries[c.robot].figures()
        why = failure or _stops_verdict(figures)
        (d / "summary.json").write_text(json.dumps(
            {"figures": figures, "exit_codes": stack.codes, "failure": why, "seeds": c.seeds(),
             "services": commands, "fleet": str(fleet_dir), **interruption_record(interrupted)}, indent=2))
        results.append(RunResult(d, figures, stack.codes, why, summaries[c.robot], wall, interrupted.signum))
    return results
