"""What a repetition's steps share: a log, a retry.

A stack can exit non-zero on its way down after a complete run (the recorder has died in
Zenoh's teardown with "FATAL: exception not rethrown"), so `retried` runs a step once more
from scratch; every run is lockstep and seeded, so a retry gives the same numbers.
"""
from __future__ import annotations

import contextlib
import shutil
import sys
from pathlib import Path
from typing import Callable


@contextlib.contextmanager
def logged(log: Path):
    """stdout and stderr of this process into `log` (the console keeps the progress lines)."""
    log.parent.mkdir(parents=True, exist_ok=True)
    with open(log, "a") as f, contextlib.redirect_stdout(f), contextlib.redirect_stderr(f):
        yield


def retried(step: Callable, clean: Path | None, name: str, retries: list[str]):
    """step() once more from scratch (`clean` removed first) when it raises RuntimeError."""
    for attempt in (1, 2):
        try:
            return step()
        except RuntimeError as exc:
            if attempt == 2:
                raise RuntimeError(f"{name} failed twice: {exc}") from None
            print(f"{name} failed ({exc}); running it again from scratch", file=sys.stderr, flush=True)
            retries.append(name)
            if clean is not None:
                shutil.rmtree(clean, ignore_errors=True)
