"""Expert-labelled states: the scripted expert driving a world, every scan with its label.

No Zenoh: the sim and the expert's controller in one loop, seeded, so a set of states is a
pure function of (world, seed, ticks). `wary calibrate` and `wary stress` draw from it.
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from common.robot import RANGE_MAX, RANGE_MIN
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, random_spawn
from services.expert.controller import command_from_scan


def mirror_scan(ranges: np.ndarray) -> np.ndarray:
    """The scan reflected about the robot's heading: the beam at angle a reads what the beam at
    -a did (ANGLE_MIN is 0 and the beams go round the full circle)."""
    return np.roll(np.asarray(ranges)[::-1], 1)


def expert_drive(world: str, seed: int, ticks: int, spawn: tuple | None = None, mirrored: bool = False,
                 watch: Callable[[Simulation], None] | None = None,
                 driver: Callable[[np.ndarray], tuple[float, float]] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(scans (ticks, beams) float32, expert labels (ticks, 2) float32) of the expert
    driving in `world` from `spawn`, or a pose drawn with `seed` (which also seeds the LiDAR).

    `mirrored`: the robot drives the expert's mirror image (the expert's command for the
    reflected scan, its turn negated), which takes its tie-breaks the other way and so goes
    round a circuit the other way (clockwise); the labels stay the expert's own commands.
    `driver(ranges) -> (v, w)`: someone else drives (a learner, a person) and the expert only
    labels what it sees, as DAgger does; the run ends at its first contact, since the states
    of a robot pressed against a wall teach nothing a recovering robot meets.
    `watch(sim)` sees the simulation after each scan (e.g. which bodies its beams hit)."""
    pose = random_spawn(world, np.random.default_rng(seed)) if spawn is None else spawn
    sim = Simulation(world, pose, seed=seed)
    scans, labels = [], []
    for _ in range(ticks):
        ranges = sim.scan()
        if watch is not None:
            watch(sim)
        v, w = command_from_scan(ranges, ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX)
        scans.append(ranges)
        labels.append((v, w))
        if mirrored:
            v, w = command_from_scan(mirror_scan(ranges), ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX)
            w = -w
        if driver is not None:
            v, w = driver(ranges)
        if sim.step(v, w) and driver is not None:
            break
    return np.array(scans, dtype=np.float32), np.array(labels, dtype=np.float32)
