"""What the physics step (`python -m services.sim --physics-dt`) buys and costs: the scripted
expert driving closed loop in-process (the sim and services/expert/controller.py, no bus) from
the same seeded spawns at each step, against the default 2 ms (docs/robot.md, "The physics
step"):

    .venv/bin/python -m wary.bench.profile.physics_dt [--steps 0.002,0.005,0.01] [--seconds 60]

Per step: the sim's CPU per control period (physics and sensing), contacts, the least
clearance, the distance driven, and how far each run's path and its commands stray from the
2 ms run of the same spawn (the mean distance between the two robots over the run; the share
of ticks whose expert command differs by more than 0.01 m/s or 0.05 rad/s). The expert is a
pure function of the scan, so every difference comes from the physics.
"""
from __future__ import annotations

import argparse
import time

import numpy as np

from common.robot import CONTROL_RATE, RANGE_MAX, RANGE_MIN
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, random_spawn
from services.expert.controller import command_from_scan

WORLDS = ("turtlebot3_world", "house")
SPAWNS = 3


def drive(world: str, seed: int, ticks: int, dt: float) -> dict:
    """The expert from `seed`'s spawn in `world` for `ticks` control periods at physics step `dt`."""
    sim = Simulation(world, random_spawn(world, np.random.default_rng(seed)), seed=seed, physics_dt=dt)
    poses, commands, contacts, least, cpu = [], [], 0, np.inf, 0.0
    for _ in range(ticks):
        t0 = time.process_time()
        ranges = sim.scan()
        cpu += time.process_time() - t0
        v, w = command_from_scan(ranges, ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX)
        t0 = time.process_time()
        contacts += len(sim.step(v, w))
        cpu += time.process_time() - t0
        least = min(least, sim.clearance())
        poses.append(sim.pose()[:2])
        commands.append((v, w))
    poses = np.array(poses)
    return {"poses": poses, "commands": np.array(commands), "contacts": contacts, "least_m": least,
            "distance_m": float(np.sum(np.linalg.norm(np.diff(poses, axis=0), axis=1))),
            "cpu_ms": 1e3 * cpu / ticks}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", default="0.002,0.005,0.01", help="physics steps in s, the first the reference")
    p.add_argument("--seconds", type=float, default=60.0, help="simulated seconds a run (default 60)")
    p.add_argument("--worlds", default=",".join(WORLDS), help=f"default {','.join(WORLDS)}")
    args = p.parse_args()
    steps = [float(s) for s in args.steps.split(",")]
    ticks = round(args.seconds * CONTROL_RATE)
    runs = {(w, k, dt): drive(w, k, ticks, dt) for w in args.worlds.split(",") for k in range(SPAWNS) for dt in steps}
    print(f"{len(runs) // len(steps)} runs of {args.seconds:g} simulated s a step, reference {steps[0] * 1e3:g} ms")
    for dt in steps:
        mine = {key[:2]: r for key, r in runs.items() if key[2] == dt}
        ref = {key[:2]: r for key, r in runs.items() if key[2] == steps[0]}
        apart = [np.mean(np.linalg.norm(r["poses"] - ref[k]["poses"], axis=1)) for k, r in mine.items()]
        differ = [np.mean((np.abs(r["commands"] - ref[k]["commands"]) > (0.01, 0.05)).any(axis=1))
                  for k, r in mine.items()]
        print(f"{dt * 1e3:5g} ms: sim {np.mean([r['cpu_ms'] for r in mine.values()]):.2f} ms CPU a period, "
              f"contacts {sum(r['contacts'] for r in mine.values())}, "
              f"least clearance {min(r['least_m'] for r in mine.values()):.3f} m, "
              f"distance {sum(r['distance_m'] for r in mine.values()):.1f} m, "
              f"path {np.mean(apart):.3f} m (max {np.max(apart):.3f}) from the reference's, "
              f"commands differing {100 * np.mean(differ):.1f}% of ticks")


if __name__ == "__main__":
    main()
