"""A campaign's matrix: worlds x spawns x drivers x modes x seeds, one stack run per row.

A row is everything a run depends on, so its figures are a pure function of it: the world,
the spawn (index k of `wary collect`'s seeded spawn plan: k = 0 is the world's own pose),
the driver (a policy model file, or a policy that stands in for it), the arbiter's mode,
the seed (the sim's LiDAR noise and the policy's dropout masks) and the duration. Every run
is lockstep, so no wall clock enters a row.

From the command line (`--worlds a,b --seeds 0-3 ...`) or from a YAML file of the same
names (lists or comma text; `--seeds` also as "0-3"):

    worlds: [turtlebot3_world, house]
    spawns: 2
    models: [models/driver.pt]
    policies: [straight]
    modes: [full, passthrough]
    seeds: 0-3
    duration: 60
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

from common.contract import DEFAULT_WORLD, MODES, WORLDS
from wary.adversary import STACK_ADVERSARIES

# Policies that stand in for the policy service (wary/adversary.py): a driver that is not a
# model file (the adversaries, and the expert as the yardstick). Each still goes through the
# safety layer and the arbiter's mode.
POLICIES = STACK_ADVERSARIES
# The services of a campaign run: the stack as the study deploys it, less the expert's labels.
SERVICES = ("sim", "policy", "safety", "arbiter", "recorder")
KEYS = ("worlds", "spawns", "models", "policies", "modes", "seeds", "duration")


class MatrixError(ValueError):
    """A matrix that cannot be run; the message names the entry and how to fix it."""


@dataclass(frozen=True)
class Row:
    world: str
    spawn: int              # index into the world's spawn plan
    spawn_pose: str | None  # --spawn text (None: the world's own pose)
    driver: str             # a model file's path, or policy:<name>
    mode: str
    seed: int
    duration: float

    @property
    def name(self) -> str:
        """Unique in a campaign, safe as a folder name."""
        driver = self.driver.split(":", 1)[1] if self.driver.startswith("policy:") else Path(self.driver).stem
        world = Path(self.world).stem
        return f"{world}-s{self.spawn}-{driver}-{self.mode}-seed{self.seed}-{self.duration:g}s"


def parse_seeds(text) -> list[int]:
    """'0-3' -> [0, 1, 2, 3]; '0,5,7' and lists of ints too."""
    if isinstance(text, int) and not isinstance(text, bool):
        return [text]
    parts = text if isinstance(text, list) else str(text).split(",")
    seeds = []
    for part in parts:
        m = re.fullmatch(r"\s*(\d+)\s*(?:-\s*(\d+)\s*)?", str(part))
        if not m:
            raise MatrixError(f"seeds: {part!r} is not a seed or a range (write 0-3 or 0,5,7)")
        first, last = int(m[1]), int(m[2] if m[2] is not None else m[1])
        if last < first:
            raise MatrixError(f"seeds: the range {part!r} runs backwards")
        seeds += range(first, last + 1)
    if len(set(seeds)) < len(seeds):
        raise MatrixError(f"seeds: {text!r} names a seed twice")
    return seeds


def _names(value, key: str) -> list[str]:
    items = value if isinstance(value, list) else str(value).split(",")
    items = [str(i).strip() for i in items if str(i).strip()]
    if len(set(items)) < len(items):
        raise MatrixError(f"{key}: {value!r} names an entry twice")
    return items


def from_yaml(path: Path) -> dict:
    from common.files import read_json_or_yaml

    try:
        spec = read_json_or_yaml(path, str(path))
    except ValueError as exc:
        raise MatrixError(str(exc)) from None
    if not isinstance(spec, dict):
        raise MatrixError(f"{path}: a campaign file is a mapping of {', '.join(KEYS)}")
    unknown = sorted(set(spec) - set(KEYS))
    if unknown:
        raise MatrixError(f"{path}: unknown key {unknown[0]!r} (known: {', '.join(KEYS)})")
    return spec


def rows(spec: dict) -> list[Row]:
    """Every row of the matrix, in a fixed order (worlds, spawns, drivers, modes, seeds)."""
    from wary.collect import spawn_plan

    worlds = _names(spec.get("worlds") or DEFAULT_WORLD, "worlds")
    try:
        spawns = int(spec.get("spawns", 1))
        duration = float(spec.get("duration", 60.0))
    except (TypeError, ValueError):
        raise MatrixError("spawns must be a whole number and duration a number of simulated seconds") from None
    if spawns < 1:
        raise MatrixError(f"spawns must be at least 1, got {spawns}")
    if not (math.isfinite(duration) and duration > 0):
        raise MatrixError(f"duration must be a positive number of simulated seconds, got {duration:g}")
    models = _names(spec.get("models") or [], "models")
    policies = _names(spec.get("policies") or [], "policies")
    for p in policies:
        if p not in POLICIES:
            raise MatrixError(f"unknown policy {p!r} (known: {', '.join(POLICIES)}; a model file goes in --model)")
    for m in models:
        if not Path(m).is_file():
            raise MatrixError(f"model {m!r}: no such file")
    if not models and not policies:
        from navpolicy.modelcard import DEFAULT_MODEL
        models = [str(DEFAULT_MODEL)]
    drivers = models + [f"policy:{p}" for p in policies]
    modes = _names(spec.get("modes") or "full", "modes")
    for mode in modes:
        if mode not in MODES:
            raise MatrixError(f"unknown mode {mode!r} (known: {', '.join(MODES)})")
    seeds = parse_seeds(spec.get("seeds", "0"))
    out = []
    for world in worlds:
        if world not in WORLDS and not Path(world).is_file():
            raise MatrixError(f"world {world!r}: neither a shipped world ({', '.join(WORLDS)}) nor an MJCF file")
        try:
            plan = spawn_plan(world, spawns, 0)
        except Exception as exc:   # the sim's own world and spawn checks, one line
            raise MatrixError(f"world {world!r}: {exc}") from None
        for k, planned in enumerate(plan):
            for driver in drivers:
                for mode in modes:
                    out += [Row(world, k, planned["spawn"], driver, mode, seed, duration) for seed in seeds]
    names = [r.name for r in out]
    if len(set(names)) < len(names):
        raise MatrixError("two drivers or worlds share a file name stem: rename one so every run has a name of its own")
    return out


def stack_config(row: Row, robot: str):
    """The StackConfig of a row: lockstep, every seed the row's."""
    from wary.stack import StackConfig

    adversary = row.driver.startswith("policy:")
    replace = {"policy": f"python -m wary.adversary --policy {row.driver.split(':', 1)[1]}"} if adversary else {}
    return StackConfig(world=row.world, spawn=row.spawn_pose, seed=row.seed, duration=row.duration,
                       lockstep=True, mode=row.mode, model=None if adversary else row.driver, robot=robot,
                       only=SERVICES, replace=replace)
