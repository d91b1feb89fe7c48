"""The contract's Zenoh keys. Every per-robot key starts `nav/<robot>/`."""
from __future__ import annotations

MODEL = "nav/model"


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
