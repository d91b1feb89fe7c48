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
    OUT/collect.json          the arguments, spawns, seeds, files, samples and the command line

--out is a new or empty folder, or one an earlier collect with the same arguments wrote
(its collect.json says which): that one is resumed, its whole runs kept and the rest run
(an interrupted collect goes on where it stopped). Any other folder is refused, and nothing
in it is touched: training on a folder takes every recording in it.

examples:
  wary collect --world turtlebot3_world --duration 197 --out data/phase1          the seed's Phase 1
  wary collect --world turtlebot3_world --duration 105 --spawns 4 --out data/p1   ~2,100 samples
"""
from __future__ import annotations

import argparse
import json
from itertools import takewhile
from pathlib import Path

from common.bus import add_robot_arg
from common.contract import DEFAULT_ROBOT, DEFAULT_WORLD, WORLDS
from common.progress import Progress
from services.expert.config import STYLES
from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.places import RUN_BYTES_PER_SIM_S, check_output_place, make_output_place, refuse_writing_over_inputs
from wary.stack import StackConfig, one_run
from wary.train import command_line


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", default=DEFAULT_WORLD, help=f"{', '.join(WORLDS)} or an MJCF file (default {DEFAULT_WORLD})")
    p.add_argument("--duration", type=float, default=197.0, help="simulated seconds per spawn (default 197)")
    p.add_argument("--seed", type=int, default=0, help="seed of the spawns and the LiDAR noise (default 0)")
    p.add_argument("--spawns", type=int, default=1, help="runs from as many spawns (default 1)")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="the first run's pose; write --spawn=X,Y,YAW")
    p.add_argument("--out", required=True, help="folder for the runs (created): a new or empty one, or one "
                                                "this command with the same arguments wrote, which it resumes")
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
            style: str = "scripted", arguments: dict | None = None, kept: list[dict] = ()) -> dict:
    """Demonstration runs of `duration` s from each planned spawn (spawn_plan's entries) into
    out/run-NN, but for the first len(`kept`) (an earlier collect's whole runs, as its
    collect.json lists them); returns the record written to out/collect.json, which holds
    `arguments` (what makes a collect resumable). RuntimeError (from the launcher) or
    DatasetError when a run or its recording is unusable; Interrupted, after out/collect.json
    says `"interrupted": true`, which runs are whole and what the cut run's folder holds, on
    SIGINT/SIGTERM."""
    from navpolicy.dataset import extract

    make_output_place(out)
    runs = list(kept)
    progress = Progress("wary collect", len(plan) * duration, "simulated s")
    record = {"world": world, "duration": duration, "style": style, "arguments": arguments, "runs": runs,
              "command": command_line()}
    for k, planned in list(enumerate(plan))[len(kept):]:
        progress.print(f"wary collect: run {k + 1}/{len(plan)}, spawn {planned['spawn'] or 'the world default'}, "
                       f"sim seed {planned['sim_seed']}")
        folder = out / f"run-{k:02d}"
        try:
            result = one_run(expert_run(world, duration, planned, robot, style), folder,
                             status=lambda s, k=k: progress.update(k * duration + s.sim_time_s,
                                                                   f"run {k + 1}/{len(plan)}"))
            progress.update((k + 1) * duration)
            data = extract(result.recording, cache=None)
        except (Interrupted, KeyboardInterrupt) as exc:
            progress.close()
            signum = exc.signum if isinstance(exc, Interrupted) else signal_of(exc)
            record.update(interrupted=True, samples=sum(r["samples"] for r in runs),
                          cut_run={"folder": folder.name, "files": sorted(p.name for p in folder.glob("*"))})
            (out / "collect.json").write_text(json.dumps(record, indent=1))
            raise Interrupted(signum, f"kept {len(runs)} whole run(s) of {len(plan)} and the cut run-{k:02d} "
                                      f"in {out}; {out / 'collect.json'} says \"interrupted\": true; the same "
                                      f"command goes on from there") from None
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
          f"{[r['collisions'] for r in runs]}{f' ({len(kept)} kept from before)' if kept else ''}; "
          f"{out / 'collect.json'}")
    return record


def arguments_of(args: argparse.Namespace) -> dict:
    """What a collect's runs follow from: the same arguments, the same runs (collect.json)."""
    return {name: getattr(args, name) for name in ("world", "duration", "seed", "spawns", "spawn", "style", "robot")}


def resumable_runs(out: Path, arguments: dict) -> list[dict]:
    """The whole runs of the earlier collect into `out` that this one keeps: none for a new
    or empty folder. UsageError, with nothing touched, for a folder another collect (other
    arguments) or anything else wrote, or whose cut run's folder holds a file its run did
    not write (the resumed run replaces that folder)."""
    if not out.is_dir() or not any(out.iterdir()):
        return []
    try:
        record = json.loads((out / "collect.json").read_text())
    except (OSError, ValueError):
        record = None
    if not isinstance(record, dict) or not isinstance(record.get("arguments"), dict):
        raise UsageError(f"--out {out} is not empty and no `wary collect` wrote it (no collect.json with its "
                         f"arguments): give a new or empty folder")
    earlier = record["arguments"]
    if earlier != arguments:
        differ = ", ".join(f"--{k} {earlier.get(k)}" for k in arguments if earlier.get(k) != arguments[k])
        raise UsageError(f"--out {out} holds a collect of other arguments ({differ}): give a new or empty folder, "
                         f"or those arguments to resume it")
    # The runs in order while their recordings are there: a run is kept with every run before it.
    kept = [r for _, r in takewhile(lambda kr: (out / f"run-{kr[0]:02d}" / "run.mcap").is_file(),
                                     enumerate(record["runs"]))]
    cut = record.get("cut_run") or {"folder": None, "files": []}
    ours = {"collect.json", *(f"run-{k:02d}" for k in range(len(kept))), cut["folder"]}
    stray = sorted(p.name for p in out.iterdir() if p.name not in ours)
    stray += sorted(f"{cut['folder']}/{p.name}" for p in (out / str(cut["folder"])).glob("*")
                    if p.name not in cut["files"])
    if stray:
        raise UsageError(f"--out {out}: {stray[0]} is no file of the collect it resumes, and the resumed runs "
                         f"would replace it: move it out, or give a new or empty folder")
    return kept


def run(args: argparse.Namespace) -> int:
    from navpolicy.dataset import DatasetError

    if args.spawns < 1 or not args.duration > 0:
        raise UsageError("--spawns must be >= 1 and --duration > 0")
    out = check_output_place(args.out, need_bytes=int(args.spawns * args.duration * RUN_BYTES_PER_SIM_S))
    if Path(args.world).suffix:     # an MJCF file of the user's, not a shipped world's name
        refuse_writing_over_inputs([args.world], [out / f"run-{k:02d}" for k in range(args.spawns)]
                                   + [out / "collect.json"])
    kept = resumable_runs(out, arguments_of(args))
    try:
        collect(args.world, args.duration, spawn_plan(args.world, args.spawns, args.seed, args.spawn),
                out, args.robot, args.style, arguments_of(args), kept)
    except (RuntimeError, DatasetError) as exc:
        raise CommandError(str(exc)) from None
    return 0
