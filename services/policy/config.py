"""The policy service's options: `python -m services.policy --help` and the README's table
are generated from this class (common/options.py)."""
from __future__ import annotations

from dataclasses import dataclass

from common.keys import check_robot
from common.options import option
from navpolicy.modelcard import DEFAULT_MODEL, ESTIMATORS


@dataclass(frozen=True)
class PolicyConfig:
    model: str | None = option(None, "the model file (format in the README; none: the shipped "
                                     f"{DEFAULT_MODEL.relative_to(DEFAULT_MODEL.parents[1])})", metavar="PATH")
    samples: int = option(20, "MC-dropout passes per scan", metavar="T")
    deterministic: bool = option(False, "dropout off at inference: one pass, u published as nil, sigma_* 0, "
                                         "samples 1")
    seed: int | None = option(None, "seed of the dropout masks (numpy's SFC64, mc_dropout.mask_rng; none: random): "
                                    "same seed, same scans -> same answers; under --fleet each robot's own stream "
                                    "is derived from it and the robot's name", metavar="N")
    fleet: bool = option(False, "serve every robot: nav/*/scan in, each robot's nav/<robot>/policy out, the scans "
                                "waiting at once in one batched pass; status and liveliness stay under --robot")
    robot_seed: tuple[str, ...] = option((), "--fleet: robot NAME's dropout masks are those of a policy of its own "
                                             "with --seed SEED (repeat for each robot; the others' come from --seed "
                                             "and their name)", metavar="NAME=SEED")
    threads: int = option(1, "torch threads (1: the stack's services share the machine and one scan is too small "
                             "to split; a --fleet server's batches gain from more)", metavar="N")
    uncertainty: str = option("mc", "what u is: mc (the seed's MC-dropout spread, the contract's definition), novelty (distance to "
                                  "the training scans) or combined (the largest of MC spread, novelty and the sensor's score, each "
                                  "on the card's calibrated scale) or ensemble (the spread of the members of a `wary train "
                                  "--ensemble N` file, on its calibrated scale; the command is their mean) or reference (the "
                                  "learned error estimate: the command's gap to the file's reference network, MC spread and a "
                                  "novelty step; what compose.yaml runs; `wary train` and `wary reference` give a model one)",
                              metavar="|".join(ESTIMATORS))

    def __post_init__(self):
        if self.uncertainty not in ESTIMATORS:
            raise ValueError(f"unknown --uncertainty {self.uncertainty!r} (known: {', '.join(ESTIMATORS)})")
        if self.threads < 1:
            raise ValueError("--threads must be at least 1")
        if self.samples < 1:
            raise ValueError("--samples must be at least 1")
        if self.seed is not None and self.seed < 0:
            raise ValueError("--seed must be 0 or more")
        if self.robot_seeds() and not self.fleet:
            raise ValueError("--robot-seed is for --fleet; a policy of one robot takes --seed")

    def robot_seeds(self) -> dict[str, int]:
        """--robot-seed's robots and their seeds; ValueError naming a malformed one."""
        seeds = {}
        for text in self.robot_seed:
            name, _, seed = text.partition("=")
            try:
                check_robot(name)
                seeds[name] = int(seed)
                if seeds[name] < 0:
                    raise ValueError(f"seed {seed} is below 0")
            except ValueError as exc:
                raise ValueError(f"--robot-seed wants NAME=SEED (a robot name, a seed of 0 or more), "
                                 f"got {text!r}: {exc}") from None
        return seeds
