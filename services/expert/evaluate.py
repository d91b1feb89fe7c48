"""Measure the scripted expert in the simulator: collisions, speed, clearance, turn rates.

    python -m services.expert.evaluate [--worlds W ...] [--spawns 5] [--minutes 10] [--home] [--json OUT]

It runs the same controller and the same simulation core as `python -m services.sim
--lockstep --drive expert` with `python -m services.expert`, but in one process without
Zenoh, so a run of ten simulated minutes takes seconds. Spawn k of a world is
`random_spawn(world, numpy.random.default_rng(k))` (at least 0.3 m from anything) and the
sim's noise seed is k too, so every row can be reproduced exactly. With --home each world is
first driven from its own default spawn (seed 0 for the noise), its row's seed shown as "home".
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from dataclasses import asdict, dataclass

import numpy as np

from common import robot as tb3
from common.contract import WORLDS
from common.host import machine
from common.options import OneLineParser
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, CLEARANCE_CAP, Simulation, random_spawn
from navsim.world import default_spawn
from services.expert.controller import ExpertParams, command_from_scan

FAST_TURN = 1.5     # rad/s; above it a command no longer looks like a person's
STOPPED_SPEED = 0.02  # m/s; below it (measured) the robot counts as standing still
COVERAGE_CELL = 0.25  # m, side of the grid cells counted as visited


@dataclass
class RunResult:
    world: str
    seed: int
    spawn: tuple[float, float, float]
    seconds: float
    collisions: int
    hit: list[str]          # the obstacles touched, in order
    mean_speed: float       # m/s, distance travelled over time
    min_clearance: float    # m, ground truth from the sim, over every control period
    distance: float         # m
    fast_turn_pct: float    # % of periods with |w| > FAST_TURN
    stopped_pct: float      # % of periods slower than STOPPED_SPEED
    cells: int              # distinct COVERAGE_CELL cells visited: low means circling in place
    home: bool = False      # started from the world's default spawn, not a random one


def run_one(world: str, seed: int, seconds: float, params: ExpertParams,
            progress=None, home: bool = False) -> RunResult:
    """The expert's drive from spawn `seed` of `world` (`home`: from the world's default spawn,
    `seed` seeding only the noise)."""
    spawn = default_spawn(world) if home else random_spawn(world, np.random.default_rng(seed))
    sim = Simulation(world, spawn=spawn, seed=seed)
    periods = round(seconds * sim.rate)
    hits: list[str] = []
    min_clear = sim.clearance()
    distance, fast, stopped = 0.0, 0, 0
    x, y, _ = sim.pose()
    cells = {(math.floor(x / COVERAGE_CELL), math.floor(y / COVERAGE_CELL))}
    for k in range(periods):
        v, w = command_from_scan(sim.scan(), ANGLE_MIN, ANGLE_INCREMENT, tb3.RANGE_MIN, tb3.RANGE_MAX, params)
        hits += sim.step(v, w)
        nx, ny, _ = sim.pose()
        distance += math.hypot(nx - x, ny - y)
        x, y = nx, ny
        cells.add((math.floor(x / COVERAGE_CELL), math.floor(y / COVERAGE_CELL)))
        min_clear = min(min_clear, sim.clearance())
        fast += abs(w) > FAST_TURN
        stopped += abs(sim.velocity()[0]) < STOPPED_SPEED
        if progress is not None and (k + 1) % round(60 * sim.rate) == 0:
            progress(k + 1, periods)
    return RunResult(world, seed, spawn, seconds, len(hits), hits, distance / seconds, min_clear,
                     distance, 100.0 * fast / periods, 100.0 * stopped / periods, len(cells), home)


def _clearance(metres: float) -> str:
    """The sim reports 'nothing anywhere near' as CLEARANCE_CAP; say so instead of a number."""
    return "none" if metres >= CLEARANCE_CAP else f"{metres:.3f}"


def table(rows: list[RunResult]) -> str:
    head = (f"{'world':<22} {'seed':>4} {'collisions':>10} {'mean v m/s':>10} {'min clear m':>11} "
            f"{'distance m':>10} {'|w|>1.5 %':>9} {'stopped %':>9} {'cells':>5}")
    lines = [head, "-" * len(head)]
    for r in rows:
        lines.append(f"{r.world:<22} {'home' if r.home else r.seed:>4} {r.collisions:>10} {r.mean_speed:>10.3f} "
                     f"{_clearance(r.min_clearance):>11} {r.distance:>10.1f} {r.fast_turn_pct:>9.1f} "
                     f"{r.stopped_pct:>9.1f} {r.cells:>5}")
    for world in dict.fromkeys(r.world for r in rows):
        rs = [r for r in rows if r.world == world]
        lines.append(f"{world + ' (all)':<22} {len(rs):>4} {sum(r.collisions for r in rs):>10} "
                     f"{np.mean([r.mean_speed for r in rs]):>10.3f} {_clearance(min(r.min_clearance for r in rs)):>11} "
                     f"{sum(r.distance for r in rs):>10.1f} {np.mean([r.fast_turn_pct for r in rs]):>9.1f} "
                     f"{np.mean([r.stopped_pct for r in rs]):>9.1f} {'':>5}")
    return "\n".join(lines)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    parser = OneLineParser(prog="python -m services.expert.evaluate", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--worlds", nargs="+", default=list(WORLDS), metavar="WORLD",
                        help=f"worlds (names or MJCF paths); default {' '.join(WORLDS)}")
    parser.add_argument("--spawns", type=int, default=5, help="random spawns (seeds 0..N-1) per world; default 5")
    parser.add_argument("--minutes", type=float, default=10.0, help="simulated minutes per run; default 10")
    parser.add_argument("--home", action="store_true",
                        help="also drive from each world's own default spawn, before the random ones")
    parser.add_argument("--json", metavar="OUT", help="also write the rows and the parameters to this JSON file")
    args = parser.parse_args(argv)
    if args.spawns < 1 or not args.minutes > 0:
        parser.error("--spawns must be >= 1 and --minutes > 0")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse_args(argv)
    params = ExpertParams()
    rows: list[RunResult] = []
    starts = [(0, True)] * args.home + [(seed, False) for seed in range(args.spawns)]
    total = len(args.worlds) * len(starts)
    started = time.monotonic()
    for world in args.worlds:
        for seed, home in starts:
            label = f"[{len(rows) + 1}/{total}] {world} {'home' if home else f'seed {seed}'}"

            def progress(done, periods, label=label):
                print(f"\r{label}: {100 * done / periods:3.0f}% of {args.minutes:g} sim min, "
                      f"{time.monotonic() - started:.0f} s elapsed", end="", file=sys.stderr, flush=True)
            rows.append(run_one(world, seed, 60.0 * args.minutes, params, progress, home))
            r = rows[-1]
            print(f"\r{label}: {r.collisions} collisions, {r.mean_speed:.3f} m/s, "
                  f"min clearance {r.min_clearance:.3f} m" + " " * 20, file=sys.stderr, flush=True)
    print(table(rows))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"params": asdict(params), "machine": machine(),
                       "wall_s": time.monotonic() - started, "runs": [asdict(r) for r in rows]}, f, indent=1)
    return 1 if any(r.collisions for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
