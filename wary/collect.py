"""Record expert demonstrations: the scripted expert drives, the recorder records.

Each run is the stack launcher's (wary/stack/) sim, expert and recorder in lockstep with
the sim driven by the expert (`--drive expert`), so every scan has the expert's command for its seq and the run
goes as fast as the machine allows (197 simulated seconds take a few wall seconds).

The expert is memoryless: from one spawn it settles into a limit cycle and shows the same
few metres of the world again and again. `--spawns K` makes K runs of --duration each:
run 0 from --spawn (or the world's own spawn), run k >= 1 from
navsim.core.random_spawn(world, numpy.random.default_rng([seed, k])), each with LiDAR
noise seed `seed + k`. Same arguments, same scans and labels.

    OUT/run-00/run.mcap ...   one run folder per spawn (logs, summary.json, config.json)
    OUT/collect.json          spawns, seeds, files, samples and the command line

examples:
  wary collect --world turtlebot3_world --duration 197 --out data/phase1          the seed's Phase 1
  wary collect --world turtlebot3_world --duration 105 --spawns 4 --out data/p1   ~2,100 samples
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from common.bus import add_robot_arg
from common.contract import DEFAULT_ROBOT, DEFAULT_WORLD, WORLDS
from common.progress import Progress
from services.expert.config import STYLES
from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.places import RUN_BYTES_PER_SIM_S, check_output_place, refuse_writing_over_inputs
from wary.stack import StackConfig, one_run
from wary.train import command_line


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", default=DEFAULT_WORLD, help=f"{', '.join(WORLDS)} or an MJCF file (default {DEFAULT_WORLD})")
    p.add_argument("--duration", type=float, default=197.0, help="simulated seconds per spawn (default 197)")
    p.add_argument("--seed", type=int, default=0, help="seed of the spawns and the LiDAR noise (default 0)")
    p.add_argument("--spawns", type=int, default=1, help="runs from as many spawns (default 1)")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="the first run's pose; write --spawn=X,Y,YAW")
    p.add_argument("--out", required=True, help="folder for the runs (created)")
    p.add_argument("--style", choices=STYLES, default="scripted",
                   help="the expert: scripted (smooth, memoryless) or teleop-like (a simulated person at the "
                        "teleop keyboard, services/expert/person.py); default scripted")
    add_robot_arg(p)


def spawn_plan(world: str, count: int, seed: int, first: str | None = None) -> list[dict]:
    """Poses (as --spawn text, None for the world's own) and sim seeds of `count` runs."""
    import numpy as np

    from navsim.core import random_spawn

    plan = [{"spawn": first, "sim_seed": seed}]
    for k in range(1, count):
        pose = random_spawn(world, np.random.default_rng([seed, k]))
        plan.append({"spawn": ",".join(f"{v:.4f}" for v in pose), "sim_seed": seed + k})
    return plan


def expert_options(style: str, seed: int) -> dict[str, tuple[str, ...]]:
    """The expert service's options for a demonstrator style (its person draws from `seed`)."""
    return {"expert": ("--style", style, "--seed", str(seed))}


def expert_run(world: str, duration: float, planned: dict, robot: str, style: str = "scripted") -> StackConfig:
    """One demonstration run: the expert drives the sim in lockstep while the recorder records."""
    return StackConfig(world=world, duration=duration, seed=planned["sim_seed"], spawn=planned["spawn"],
                       lockstep=True, robot=robot, only=("sim", "expert", "recorder"),
                       options={"sim": ("--drive", "expert"), **expert_options(style, planned["sim_seed"])})


def collect(world: str, duration: float, plan: list[dict], out: Path, robot: str = DEFAULT_ROBOT,
            style: str = "scripted") -> dict:
    """Demonstration runs of `duration` s from each planned spawn (spawn_plan's entries) into
    out/run-NN; returns the record written to out/collect.json. RuntimeError (from the
    launcher) or DatasetError when a run or its recording is unusable; Interrupted, after
    out/collect.json says `"interrupted": true` and which runs are whole, on SIGINT/SIGTERM."""
    from navpolicy.dataset import extract

    out.mkdir(parents=True, exist_ok=True)
    runs = []
    progress = Progress("wary collect", len(plan) * duration, "simulated s")
    record = {"world": world, "duration": duration, "style": style, "runs": runs, "command": command_line()}
    for k, planned in enumerate(plan):
        progress.print(f"wary collect: run {k + 1}/{len(plan)}, spawn {planned['spawn'] or 'the world default'}, "
                       f"sim seed {planned['sim_seed']}")
        try:
            result = one_run(expert_run(world, duration, planned, robot, style), out / f"run-{k:02d}",
                             status=lambda s, k=k: progress.update(k * duration + s.sim_time_s,
                                                                   f"run {k + 1}/{len(plan)}"))
            progress.update((k + 1) * duration)
            data = extract(result.recording, cache=None)
        except (Interrupted, KeyboardInterrupt) as exc:
            progress.close()
            signum = exc.signum if isinstance(exc, Interrupted) else signal_of(exc)
            record.update(interrupted=True, samples=sum(r["samples"] for r in runs))
            (out / "collect.json").write_text(json.dumps(record, indent=1))
            raise Interrupted(signum, f"kept {len(runs)} whole run(s) of {len(plan)} and the cut run-{k:02d} "
                                      f"in {out}; {out / 'collect.json'} says \"interrupted\": true") from None
        except BaseException:
            progress.close()
            raise
        runs.append({**planned, "recording": str(result.recording), "samples": len(data),
                     "extraction": data.report.as_dict(), "sha256": data.sources[0]["sha256"],
                     "collisions": result.figures.get("collisions"), "distance_m": result.figures.get("distance_m")})
    record.update(interrupted=False, samples=sum(r["samples"] for r in runs))
    (out / "collect.json").write_text(json.dumps(record, indent=1))
    print(f"\nwary collect: {record['samples']} samples in {len(runs)} run(s) "
          f"({', '.join(str(r['samples']) for r in runs)}), collisions "
          f"{[r['collisions'] for r in runs]}; {out / 'collect.json'}")
    return record


def run(args: argparse.Namespace) -> int:
    from navpolicy.dataset import DatasetError

    if args.spawns < 1 or not args.duration > 0:
        raise UsageError("--spawns must be >= 1 and --duration > 0")
    out = check_output_place(args.out, need_bytes=int(args.spawns * args.duration * RUN_BYTES_PER_SIM_S))
    if Path(args.world).suffix:     # an MJCF file of the user's, not a shipped world's name
        refuse_writing_over_inputs([args.world], [out / f"run-{k:02d}" for k in range(args.spawns)]
                                   + [out / "collect.json"])
    try:
        collect(args.world, args.duration, spawn_plan(args.world, args.spawns, args.seed, args.spawn),
                out, args.robot, args.style)
    except (RuntimeError, DatasetError) as exc:
        raise CommandError(str(exc)) from None
    return 0
