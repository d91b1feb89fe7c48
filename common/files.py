"""File helpers shared by the stack's libraries and services.

A user's JSON or YAML file (a fleet, a decision matrix, a campaign) is read by one function,
so each says what was wrong with it in the same words:

    data = read_json_or_yaml(path, "--fleet fleet.json")   # ValueError: "--fleet fleet.json: not valid JSON (...)"
"""
from __future__ import annotations

import hashlib
import json
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Iterator


def file_sha256(path: str | os.PathLike) -> str:
    """The hex sha256 of a file's bytes: how a model, a recording or a dataset is named by
    content (nav/model announces it, caches are keyed by it)."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@contextmanager
def atomic_write(path: str | os.PathLike, text: bool = False) -> Iterator[IO]:
    """A file (binary, or text written as given, newlines untranslated) that appears at `path`
    whole or not at all: written beside it and renamed over it once complete, so a reader
    watching the path (the policy its model) never sees half a file. Its folder is created."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with (os.fdopen(fd, "w", newline="") if text else os.fdopen(fd, "wb")) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())   # on disk before the rename: a crash leaves the old file or the new one
        os.chmod(tmp, 0o644)   # mkstemp's 0600 would keep other users' services from loading it
        os.replace(tmp, path)
    except BaseException:
        os.unlink(tmp)
        raise


def read_json_or_yaml(path: str | Path, what: str, json_only: bool = False):
    """The parsed file: JSON when its name ends in .json (or `json_only`), else YAML. ValueError
    beginning with `what`: it cannot be read (and why), or it does not parse (the parser's own
    first line, which names the place)."""
    import yaml

    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ValueError(f"{what}: cannot read it ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise ValueError(f"{what}: not a text file") from None
    if json_only or path.suffix.lower() == ".json":
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{what}: not valid JSON ({exc})") from None
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark, problem = getattr(exc, "problem_mark", None), getattr(exc, "problem", None)
        where = f", line {mark.line + 1}: {problem}" if mark is not None and problem else ""
        raise ValueError(f"{what}: not valid YAML ({str(exc).splitlines()[0]}{where})") from None
