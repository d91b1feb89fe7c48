"""The contract's Zenoh keys. Every per-robot key starts `nav/<robot>/`."""
from __future__ import annotations

import re

MODEL = "nav/model"
# A robot name is one key segment (contract v2): '/' would split it, and '*', '$', '?', '#'
# are Zenoh's wildcard and reserved characters, which would make every key an expression
# that matches other robots' keys or none at all.
ROBOT_NAME = re.compile(r"[A-Za-z0-9_-]+")


def check_robot(name: str) -> str:
    """`name` if it is a valid robot name, else ValueError saying what is wrong with it."""
    if ROBOT_NAME.fullmatch(name):
        return name
    bad = sorted({c for c in name if not ROBOT_NAME.fullmatch(c)})
    problem = "it is empty" if not name else "it has " + " ".join(repr(c) for c in bad)
    raise ValueError(f"robot name {name!r} is not one key segment ({problem}): use letters, digits, "
                     f"'_' and '-' only, e.g. tb3")


def topic(robot: str, name: str) -> str:
    """`nav/<robot>/<name>`: scan, odom, policy, risk, cmd_vel, expert, collision, episode."""
    return f"nav/{robot}/{name}"


def alive(robot: str, service: str) -> str:
    return f"nav/{robot}/alive/{service}"


def status(robot: str, service: str) -> str:
    return f"nav/{robot}/{service}/status"


def train(robot: str) -> str:
    """The trainer's queryable: a training request in, a job id or an error out."""
    return f"nav/{robot}/trainer/train"


def robot_of(key: str) -> str | None:
    """The robot a key belongs to (`nav/<robot>/...`), or None for `nav/model` and others."""
    parts = key.split("/")
    return parts[1] if len(parts) >= 3 and parts[0] == "nav" else None
