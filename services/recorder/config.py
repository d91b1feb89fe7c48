"""The recorder's options: `python -m services.recorder --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

from common.options import REQUIRED, option
from services.recorder.recorder import META_CONFIG

# Everything the stack publishes.
DEFAULT_KEYS = "nav/**"


@dataclass(frozen=True)
class RecorderConfig:
    out: str = option(REQUIRED, "folder for the recordings, created if missing; one file per run, named by its start "
                                "time, e.g. 2026-12-12T20-45-00.mcap. Unwritable: exit 2 with `error: cannot write "
                                "recordings to DIR: ...` before anything else starts", metavar="DIR")
    keys: tuple[str, ...] = option((DEFAULT_KEYS,), "Zenoh key expression to record; repeat it to record several, "
                                                    "e.g. --keys 'nav/**' --keys '0/**' for the stack and ROS 2 domain 0 "
                                                    "(what wary up --ros2 records)",
                                   metavar="EXPR")
    name: str | None = option(None, "name the file STEM.mcap instead of by its start time (rotated files: "
                                    "STEM_002.mcap, ...); wary up names its run's file run.mcap", metavar="STEM")
    run_config: str | None = option(None, "a JSON map of the run's configuration, stored in each file's metadata "
                                          f"as {META_CONFIG!r} (wary up gives its run folder's config.json)",
                                    metavar="FILE.json")
    rotate_per_episode: bool = option(False, "start a new file at each episode start event (the event is the new "
                                             "file's first message)")
    flush_interval: float = option(0.5, "seconds between writes of the chunk in progress: the most a SIGKILL loses",
                                   metavar="S")

    def __post_init__(self):
        if not self.flush_interval > 0 or not math.isfinite(self.flush_interval):
            raise ValueError("--flush-interval must be > 0")
        if self.name is not None and (not self.name or os.sep in self.name or self.name.startswith(".")):
            raise ValueError(f"--name {self.name!r}: a file name stem, without a folder or a leading dot")
