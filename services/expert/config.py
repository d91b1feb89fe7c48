"""The expert's options: `python -m services.expert --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

from dataclasses import dataclass

from common.options import option

STYLES = ("scripted", "teleop-like")


@dataclass(frozen=True)
class ExpertConfig:
    teleop: bool = option(False, "drive from the keyboard with TurtleBot3 teleop_key bindings (w/x linear +-0.01, "
                                 "a/d angular +-0.1, space or s stop); needs a TTY")
    style: str = option("scripted", "scripted: the smooth reactive expert (controller.py); teleop-like: that expert's "
                                    "judgement through a simulated person at the teleop keyboard (0.01 m/s and 0.1 "
                                    "rad/s steps, held commands, 0.4 s reaction delay, over-correction, slow cruise; "
                                    "person.py)", metavar="|".join(STYLES))
    seed: int = option(0, "seed of the teleop-like person's over-corrections", metavar="SEED")

    def __post_init__(self):
        if self.style not in STYLES:
            raise ValueError(f"unknown --style {self.style!r} (known: {', '.join(STYLES)})")
        if self.teleop and self.style != "scripted":
            raise ValueError("--teleop is a real person at the keyboard; it takes no --style")
