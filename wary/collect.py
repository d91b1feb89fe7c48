"""Record expert demonstrations: the scripted expert drives, the recorder records.

Each run is `wary up --only sim,expert,recorder --lockstep` with the sim driven by the
expert (`--drive expert`), so every scan has the expert's command for its seq and the run
goes as fast as the machine allows (197 simulated seconds take a few wall seconds).

The expert is memoryless: from one spawn it settles into a limit cycle and shows the same
few metres of the world again and again. `--spawns K` makes K runs of --duration each:
run 0 from --spawn (or the world's own spawn), run k >= 1 from
navsim.core.random_spawn(world, numpy.random.default_rng([seed, k])), each with LiDAR
noise seed `seed + k`. Same arguments, same scans and labels.

    OUT/run-00/run.mcap ...   one `wary up` run folder per spawn (logs, summary.json)
    OUT/collect.json          spawns, seeds, files, samples and the command line

examples:
  wary collect --world turtlebot3_world --duration 197 --out data/phase1          the seed's Phase 1
  wary collect --world turtlebot3_world --duration 105 --spawns 4 --out data/p1   ~2,100 samples
"""
from __future__ import annotations

import argparse
import json
import shutil
import signal
import sys
from pathlib import Path

from common.contract import DEFAULT_ROBOT, DEFAULT_WORLD, WORLDS
from wary import up
from wary.train import command_line


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", default=DEFAULT_WORLD, help=f"{', '.join(WORLDS)} or an MJCF file (default {DEFAULT_WORLD})")
    p.add_argument("--duration", type=float, default=197.0, help="simulated seconds per spawn (default 197)")
    p.add_argument("--seed", type=int, default=0, help="seed of the spawns and the LiDAR noise (default 0)")
    p.add_argument("--spawns", type=int, default=1, help="runs from as many spawns (default 1)")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="the first run's pose; write --spawn=X,Y,YAW")
    p.add_argument("--out", required=True, help="folder for the runs (created)")
    p.add_argument("--robot", default=DEFAULT_ROBOT, help=f"robot name (default {DEFAULT_ROBOT})")


def spawn_plan(world: str, count: int, seed: int, first: str | None = None) -> list[dict]:
    """Poses (as --spawn text, None for the world's own) and sim seeds of `count` runs."""
    import numpy as np
    from navsim.core import random_spawn

    plan = [{"spawn": first, "sim_seed": seed}]
    for k in range(1, count):
        pose = random_spawn(world, np.random.default_rng([seed, k]))
        plan.append({"spawn": ",".join(f"{v:.4f}" for v in pose), "sim_seed": seed + k})
    return plan


def launch(out: Path, name: str, up_argv: list[str]) -> Path:
    """One `wary up` run into out/name/ (its own run folder); returns the folder.

    wary up names its folder by the time and takes over SIGINT/SIGTERM while it runs; here
    the folder is renamed, and the handlers put back so Ctrl-C still reaches the caller."""
    staging = out / f".{name}"
    parser = argparse.ArgumentParser()
    up.add_arguments(parser)
    args = parser.parse_args(up_argv + ["--runs", str(staging)])
    handlers = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        code = up.run(args)
    finally:
        for s, h in handlers.items():
            signal.signal(s, h)
    folders = [p for p in staging.iterdir() if p.is_dir()] if staging.exists() else []
    if code != 0 or len(folders) != 1 or not (folders[0] / "run.mcap").exists():
        raise RuntimeError(f"wary up failed (status {code}); its logs are in {staging}")
    target = out / name
    shutil.rmtree(target, ignore_errors=True)
    folders[0].rename(target)
    staging.rmdir()
    return target


def sim_argv(world: str, duration: float, run: dict, robot: str) -> list[str]:
    argv = ["--world", world, "--duration", str(duration), "--seed", str(run["sim_seed"]),
            "--lockstep", "--robot", robot]
    return argv + ([f"--spawn={run['spawn']}"] if run["spawn"] else [])


def run(args: argparse.Namespace) -> int:
    from navpolicy.dataset import DatasetError, extract

    if args.spawns < 1 or not args.duration > 0:
        print("wary collect: error: --spawns must be >= 1 and --duration > 0", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    runs = []
    for k, planned in enumerate(spawn_plan(args.world, args.spawns, args.seed, args.spawn)):
        print(f"\nwary collect: run {k + 1}/{args.spawns}, spawn {planned['spawn'] or 'the world default'}, "
              f"sim seed {planned['sim_seed']}", flush=True)
        try:
            folder = launch(out, f"run-{k:02d}", ["--only", "sim,expert,recorder", "--replace",
                                                   "sim=python -m services.sim --drive expert"]
                            + sim_argv(args.world, args.duration, planned, args.robot))
            data = extract(folder / "run.mcap", cache=None)
        except (RuntimeError, DatasetError) as exc:
            print(f"wary collect: error: {exc}", file=sys.stderr)
            return 1
        summary = json.loads((folder / "summary.json").read_text())["figures"]
        runs.append({**planned, "recording": str(folder / "run.mcap"), "samples": len(data),
                     "extraction": data.report.as_dict(), "sha256": data.sources[0]["sha256"],
                     "collisions": summary.get("collisions"), "distance_m": summary.get("distance_m")})
    record = {"world": args.world, "duration": args.duration, "seed": args.seed, "runs": runs,
              "samples": sum(r["samples"] for r in runs),
              "command": command_line()}
    (out / "collect.json").write_text(json.dumps(record, indent=1))
    print(f"\nwary collect: {record['samples']} samples in {len(runs)} run(s) "
          f"({', '.join(str(r['samples']) for r in runs)}), collisions "
          f"{[r['collisions'] for r in runs]}; {out / 'collect.json'}")
    return 0
