"""File helpers shared by the stack's libraries and services."""
from __future__ import annotations

import hashlib
import os


def file_sha256(path: str | os.PathLike) -> str:
    """The hex sha256 of a file's bytes: how a model, a recording or a dataset is named by
    content (nav/model announces it, caches are keyed by it)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()
