"""compose.yaml as the launcher reads it: the services, their commands, environment and order.

`docker compose up` and `wary up` run the very same service list; this module is the one
place that reads it for `wary up` (and for the structure tests, since no Docker engine runs
on the development machines).
"""
from __future__ import annotations

import shlex
from dataclasses import dataclass, field
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
COMPOSE_FILE = ROOT / "compose.yaml"
ROUTER = "zenoh"  # the compose service that `wary up` replaces with its own rendezvous


class ComposeError(ValueError):
    pass


@dataclass
class ServiceSpec:
    name: str
    command: list[str]
    environment: dict[str, str] = field(default_factory=dict)
    depends_on: dict[str, str] = field(default_factory=dict)   # name -> condition

    def with_command(self, command: str | list[str]) -> "ServiceSpec":
        argv = shlex.split(command) if isinstance(command, str) else list(command)
        if not argv:
            raise ComposeError(f"{self.name}: empty replacement command")
        return ServiceSpec(self.name, argv, dict(self.environment), dict(self.depends_on))


def load_compose(path: Path = COMPOSE_FILE) -> dict:
    try:
        doc = yaml.safe_load(path.read_text())
    except FileNotFoundError:
        raise ComposeError(f"{path}: no such file") from None
    except yaml.YAMLError as exc:
        raise ComposeError(f"{path}: not valid YAML: {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("services"), dict):
        raise ComposeError(f"{path}: has no 'services' map")
    return doc


def stack_services(path: Path = COMPOSE_FILE) -> list[ServiceSpec]:
    """The stack's own services (the router excluded), in an order that honours depends_on."""
    doc = load_compose(path)
    specs: dict[str, ServiceSpec] = {}
    for name, svc in doc["services"].items():
        if name == ROUTER:
            continue
        command = svc.get("command")
        if isinstance(command, str):
            command = shlex.split(command)
        if not command:
            raise ComposeError(f"{path}: service '{name}' has no command")
        env = svc.get("environment") or {}
        if isinstance(env, list):
            env = dict(item.split("=", 1) for item in env)
        deps = svc.get("depends_on") or {}
        if isinstance(deps, list):
            deps = {d: "service_started" for d in deps}
        specs[name] = ServiceSpec(name, [str(c) for c in command], {k: str(v) for k, v in env.items()},
                                  {d: (c or {}).get("condition", "service_started") for d, c in deps.items()
                                   if d != ROUTER})
    return _in_dependency_order(specs, path)


def _in_dependency_order(specs: dict[str, ServiceSpec], path: Path) -> list[ServiceSpec]:
    ordered: list[ServiceSpec] = []
    state: dict[str, str] = {}

    def visit(name: str, chain: tuple[str, ...]) -> None:
        if state.get(name) == "done":
            return
        if state.get(name) == "visiting":
            raise ComposeError(f"{path}: depends_on cycle: {' -> '.join(chain + (name,))}")
        if name not in specs:
            raise ComposeError(f"{path}: '{chain[-1]}' depends on unknown service '{name}'")
        state[name] = "visiting"
        for dep in specs[name].depends_on:
            visit(dep, chain + (name,))
        state[name] = "done"
        ordered.append(specs[name])

    for name in specs:
        visit(name, ())
    return ordered
