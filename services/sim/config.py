"""The sim's options: `python -m services.sim --help` and the README's table are generated
from this class (common/options.py)."""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

from common import robot as tb3
from common.contract import DEFAULT_WORLD
from common.options import option
from navsim.core import physics_step
from navsim.world import TIMESTEP, WORLDS

DRIVES = ("cmd_vel", "expert")


def parse_spawn(text: str) -> tuple[float, float, float]:
    """--spawn's X,Y,YAW; ValueError saying what it wants."""
    parts = text.split(",")
    try:
        values = tuple(float(p) for p in parts)
    except ValueError:
        values = ()
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise ValueError(f"--spawn wants X,Y,YAW (three numbers, metres and radians), got {text!r}")
    return values


@dataclass(frozen=True)
class SimConfig:
    # world, spawn, seed and duration are None when not given: --fleet gives each robot its own.
    world: str | None = option(None, f"one of {', '.join(sorted(WORLDS))}, or an MJCF file of static obstacles into "
                                     f"which the robot is placed (none: {DEFAULT_WORLD})", metavar="NAME-or-PATH")
    spawn: str | None = option(None, "start pose in metres and radians; write it with '=' (--spawn=-2.0,-0.5,0) "
                                     "because a leading minus otherwise reads as an option (none: the world's own "
                                     "spawn)", metavar="X,Y,YAW")
    seed: int | None = option(None, "LiDAR noise seed (none: 0)", metavar="SEED")
    lockstep: bool = option(False, "wait for the drive command of each scan before stepping: publish scan N, wait "
                                   "for the command with seq N, step, publish N+1 (the last scan's command is awaited too, "
                                   "before the episode ends)")
    deadline: float = option(1.0, "lockstep: wall seconds to wait for a scan's command before stepping with zero "
                                  "velocity", metavar="S")
    fleet: str | None = option(None, "several robots in one process, each in a simulation of its own: a JSON list of "
                                     "{robot, world, spawn ([x, y, yaw] or null), seed, duration}, one entry a robot; "
                                     "needs --lockstep; takes the place of --world, --spawn, --seed and --duration",
                               metavar="FILE")
    drive: str = option("cmd_vel", "key the drive commands come on", metavar="|".join(DRIVES))
    rate: float = option(tb3.CONTROL_RATE, "control periods per simulated second", metavar="HZ")
    duration: float | None = option(None, "end the episode after this many simulated seconds and exit 0 "
                                          "(none: run until stopped)", metavar="S")
    cmd_timeout: float = option(0.5, "wall-clock mode: stop the robot when no command came for this long",
                                metavar="S")
    physics_dt: float = option(TIMESTEP, "MuJoCo's physics step, a whole divisor of the control period: larger is "
                                         "faster and coarser (docs/robot.md, \"The physics step\", measures both; "
                                         "the study's figures are at the default)", metavar="S")

    def __post_init__(self):
        if self.drive not in DRIVES:
            raise ValueError(f"unknown --drive {self.drive!r} (known: {', '.join(DRIVES)})")
        for name in ("deadline", "rate", "cmd_timeout", "duration"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and value > 0):
                raise ValueError(f"--{name.replace('_', '-')} must be a positive number, got {value}")
        try:
            physics_step(self.physics_dt, 1 / self.rate)
        except ValueError as exc:
            raise ValueError(f"--physics-dt: {exc}") from None
        if self.fleet is not None:
            given = [name for name in ("world", "spawn", "seed", "duration") if getattr(self, name) is not None]
            if given:
                raise ValueError(f"--fleet gives each robot its own {', '.join(given)}: leave out --{' --'.join(given)}")
            if not self.lockstep:
                raise ValueError("--fleet steps its robots in lockstep: add --lockstep")
        elif self.spawn is not None:
            parse_spawn(self.spawn)

    def single(self) -> SimConfig:
        """The config of a one-robot sim, the world and seed not given filled with their defaults."""
        return replace(self, world=DEFAULT_WORLD if self.world is None else self.world,
                       seed=0 if self.seed is None else self.seed)
