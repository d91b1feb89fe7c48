"""What a run is: StackConfig, compose's services planned as config objects (plan_services,
Service), and the checks made before any process starts (check, LaunchError).

A project service (`python -m services.NAME`) is planned as its config dataclass
(services/NAME/config.py) and its bus options (common.bus.BusOptions): compose's command read
into them (`options.from_argv`), the StackConfig's settings applied by field name
(`dataclasses.replace`: world, seed, ...), then StackConfig.options read over those. Its command
line is written once, from the objects (`Service.command`, `options.to_argv`). A --replace
command, or a compose command of another program, runs as given, with the settings it does
not set itself and StackConfig.options after it.
"""
from __future__ import annotations

import contextlib
import dataclasses
import importlib
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from common import options
from common.bus import BusOptions, check_endpoint
from common.contract import DEFAULT_ROBOT, DEFAULT_WORLD, LOCKSTEP_ARBITER_DEADLINE_S, MODES
from common.keys import check_robot
from wary.compose import COMPOSE_FILE, ComposeError, ServiceSpec, stack_services

RECORDING = Path("run.mcap")         # the recorder's file in a run folder


class LaunchError(ComposeError):
    """What stops a run before or while it starts; the message is one line."""


# What --ros2 says when its router does not answer, and how to fix it.
NO_ROS2_ROUTER = ("no ROS 2 router to join; start one there (ros2 run rmw_zenoh_cpp rmw_zenohd) or give "
                  "--connect the robot's router")


@dataclass
class StackConfig:
    """What to run: compose.yaml's services, with these options given to them."""
    world: str | None = None          # sim --world (None: compose's)
    spawn: str | None = None          # sim --spawn=X,Y,YAW (None: the world's own)
    seed: int = 0                     # sim --seed (LiDAR noise) and policy --seed (dropout masks)
    duration: float = 60.0            # simulated seconds, then the sim ends the run; 0: until stopped
    lockstep: bool = False            # the sim waits for each command (and the arbiter's deadline is 0.5 s)
    physics_dt: float | None = None   # sim --physics-dt (None: the sim's 2 ms)
    mode: str | None = None           # arbiter --mode (None: compose's)
    model: str | None = None          # policy --model (None: the shipped one)
    samples: int | None = None        # policy --samples
    robot: str = DEFAULT_ROBOT
    only: tuple[str, ...] = ()        # run only these services
    skip: tuple[str, ...] = ()        # do not run these
    replace: dict[str, str] = field(default_factory=dict)            # service -> command run in its place
    # service -> more command-line options for it (collect's `--drive expert`, wary up --config's),
    # read by its config dataclass over compose's command and the settings above
    options: dict[str, tuple[str, ...]] = field(default_factory=dict)
    compose: Path = COMPOSE_FILE
    rerun: str | None = None          # save | spawn | web: a live rerun view of the run
    secure: bool = False              # TLS, an identity per service, the router's ACL (common.secure)
    # --ros2: no sim; services/ros2 bridges a ROS 2 robot on rmw_zenoh, whose Zenoh routers
    # these are, and the run lasts `duration` wall seconds.
    ros2: tuple[str, ...] = ()
    ros2_domain: int = 0
    foxglove: str | None = None       # HOST:PORT: serve the run on Foxglove's WebSocket protocol
    rerun_bind: str = "127.0.0.1"     # where --rerun web's servers listen (loopback unless asked)

    def seeds(self) -> dict[str, int]:
        """Every seed in force, by the service that uses it."""
        return {"sim": self.seed, "policy": self.seed}


def check_settings(config: StackConfig) -> None:
    """The StackConfig's own values, judged before they go to a service; LaunchError naming
    the first bad one."""
    try:
        check_robot(config.robot)
    except ValueError as exc:
        raise LaunchError(f"--robot: {exc}") from None
    if not (math.isfinite(config.duration) and config.duration >= 0):
        raise LaunchError(f"--duration must be 0 (until stopped) or a positive number of simulated seconds, "
                          f"got {config.duration:g}")
    if config.samples is not None and config.samples < 1:
        raise LaunchError(f"--samples must be at least 1, got {config.samples}")
    if config.seed < 0:
        raise LaunchError(f"--seed must be 0 or more, got {config.seed}")
    if config.mode is not None and config.mode not in MODES:
        raise LaunchError(f"unknown --mode {config.mode!r} (known: {', '.join(MODES)})")
    if config.secure and config.ros2:
        # The secure rendezvous is a TLS router of the run's own; a ROS 2 graph's router is not
        # one of its identities. Secure the robot's router itself (docs/ros2.md) instead.
        raise LaunchError("--secure and --ros2 together are not supported: the secure stack's router takes only "
                          "the run's own identities; run --ros2 without --secure")
    for endpoint in config.ros2:
        check_endpoint(endpoint, "--connect")


def _settings(config: StackConfig, service: str, run_dir: Path | None) -> dict[str, Any]:
    """What the StackConfig sets in one service's config, by field name. Paths are absolute:
    the services run in the project's folder, not in the caller's."""
    c = config
    # A world is a shipped world's name or an MJCF file, whose path is the caller's.
    world = str(Path(c.world).absolute()) if c.world and Path(c.world).suffix else c.world
    out: dict[str, dict[str, Any]] = {
        "sim": dict(world=world, spawn=c.spawn, seed=c.seed, duration=c.duration or None, lockstep=c.lockstep or None,
                    physics_dt=c.physics_dt),
        "policy": dict(seed=c.seed, samples=c.samples, model=str(Path(c.model).absolute()) if c.model else None),
        "arbiter": dict(mode=c.mode, deadline=LOCKSTEP_ARBITER_DEADLINE_S if c.lockstep else None),
        "recorder": dict(out=str(run_dir.absolute()) if run_dir is not None else None,
                         name=RECORDING.stem if run_dir is not None and service not in c.replace else None,
                         keys=("nav/**", f"{c.ros2_domain}/**") if c.ros2 else None),
        "ros2": dict(domain=c.ros2_domain),
    }
    return {k: v for k, v in out.get(service, {}).items() if v is not None}


@dataclass(frozen=True)
class Service:
    """One planned service: compose's name, environment and depends_on, and what it runs. A
    project service is its program (`python -m services.NAME`), its config dataclass and its
    bus options, and its command line is written from them; another program (a --replace
    command, a compose command that is not a project service) has config None and runs
    `program`, its whole command."""
    name: str
    program: tuple[str, ...]
    environment: dict[str, str]
    depends_on: dict[str, str]
    config: Any = None
    bus: BusOptions = BusOptions()

    @property
    def command(self) -> list[str]:
        if self.config is None:
            return list(self.program)
        return [*self.program, *options.to_argv(self.config), *options.to_argv(self.bus)]

    def with_command(self, command: str | list[str]) -> ServiceSpec:
        """This service with another command (a bench's sim with its run's options)."""
        return ServiceSpec(self.name, self.command, dict(self.environment), dict(self.depends_on)).with_command(command)


def project_service(command: list[str]) -> str | None:
    """NAME of a project service's command (`python -m services.NAME ...`, a service with a
    config dataclass); None for another program's."""
    module = command[2] if command[1:2] == ["-m"] and len(command) > 2 else ""
    name = module.removeprefix("services.")
    return name if module == f"services.{name}" and name in CONFIG_CLASSES else None


def config_class(name: str) -> type:
    """A project service's config dataclass (services/<name>/config.py)."""
    return getattr(importlib.import_module(f"services.{name}.config"), CONFIG_CLASSES[name])


def _planned(spec: ServiceSpec, settings: dict[str, Any], replacement: str | None, more: tuple[str, ...]) -> Service:
    """compose's service as it runs: a project service's command read into its config, the
    settings applied by field, then `more` (StackConfig.options) read over them; a
    replacement or another program as given, with the settings it does not set itself and
    `more` after them. LaunchError naming the service and a bad option."""
    command = spec.with_command(replacement).command if replacement is not None else spec.command
    command = [sys.executable if command[0] == "python" else command[0], *command[1:]]
    name = project_service(command)
    try:
        if replacement is not None or name is None:
            own = {arg.split("=", 1)[0] for arg in command if arg.startswith("--")}
            settings = {k: v for k, v in settings.items() if options.flag(k) not in own}
            given = options.argv_of(config_class(spec.name), settings) if settings else []
            return Service(spec.name, (*command, *given, *more), spec.environment, spec.depends_on)
        cls = config_class(name)
        config, rest = options.from_argv(cls, command[3:])
        config, rest_more = options.from_argv(cls, list(more), base=dataclasses.replace(config, **settings))
        return Service(spec.name, tuple(command[:3]), spec.environment, spec.depends_on, config,
                       BusOptions.read(rest + rest_more))
    except ValueError as exc:
        raise LaunchError(f"{spec.name}: {exc}") from None


def plan_services(config: StackConfig, run_dir: Path | None = None) -> list[Service]:
    """The services to start, in order, each with the config's settings; LaunchError if one
    is unknown or an option bad. The recorder writes into `run_dir` instead of compose's volume."""
    specs = stack_services(Path(config.compose))
    if config.ros2:
        specs = ros2_services(specs)
    known = {s.name for s in specs}
    for name in [*config.only, *config.skip, *config.replace, *config.options]:
        if name not in known:
            raise LaunchError(f"unknown service '{name}': {config.compose} has {', '.join(sorted(known))}")
    chosen = [s for s in specs if not (config.only and s.name not in config.only) and s.name not in config.skip]
    if not chosen:
        raise LaunchError("no service left to run")
    check_settings(config)
    return [_planned(s, _settings(config, s.name, run_dir), config.replace.get(s.name), config.options.get(s.name, ()))
            for s in chosen]


def ros2_services(specs: list[ServiceSpec]) -> list[ServiceSpec]:
    """compose's services for a ROS 2 robot: the bridge in the sim's place, started last as
    the sim is (once everything that reads scans is alive), with the sim's environment."""
    sim = next((s for s in specs if s.name == "sim"), None)
    if sim is None:
        raise LaunchError("--ros2 puts the bridge in the sim's place, but the compose file has no sim")
    bridge = ServiceSpec("ros2", ["python", "-m", "services.ros2"], dict(sim.environment),
                         {n: c for n, c in sim.depends_on.items() if n in {s.name for s in specs}})
    return [s for s in specs if s.name != "sim"] + [bridge]


# Each project service's config dataclass, by compose's service name (services/<name>/config.py).
CONFIG_CLASSES = {"sim": "SimConfig", "policy": "PolicyConfig", "safety": "SafetyConfig", "arbiter": "ArbiterConfig",
                  "expert": "ExpertConfig", "recorder": "RecorderConfig", "trainer": "TrainerConfig",
                  "ros2": "Ros2Config"}


def service_config(service: Service | ServiceSpec) -> tuple[Any, BusOptions] | None:
    """The config and bus options a service runs with (defaults included): a planned project
    service's own, or those a project service's command gives (a replacement's, compose's);
    None for another program, or a command that cannot be read as its config."""
    if isinstance(service, Service) and service.config is not None:
        return service.config, service.bus
    name = project_service(service.command)
    if name is None:
        return None
    try:
        config, rest = options.from_argv(config_class(name), service.command[3:])
        return config, BusOptions.read(rest)
    except ValueError:
        return None


def effective_config(services: list[Service]) -> dict[str, dict]:
    """The whole stack's effective configuration, by service: each project service's every
    option (from its config dataclass) and any bus options it is given; a command of another
    program as it is."""
    out: dict[str, dict] = {}
    for service in services:
        got = service_config(service)
        if got is None:
            out[service.name] = {"command": service.command}
            continue
        config, bus = got
        fields = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}
        out[service.name] = {**fields, **({"bus options": options.to_argv(bus)} if options.to_argv(bus) else {})}
    return out


def check(config: StackConfig, services: list[Service]) -> None:
    """What can be judged of the planned services before any process starts (the StackConfig's
    own values were, by plan_services); LaunchError naming the first problem.

    The world and spawn are judged by the sim's own Simulation (inside the world's walls,
    not in an obstacle), the model by the policy's own loader, each as the service that
    gets them would: from the very config it will be started with."""
    by_name = {s.name: s for s in services}
    sim = service_config(by_name["sim"]) if "sim" in by_name else None
    if sim is not None and project_service(by_name["sim"].command) == "sim":
        from navsim.core import Simulation, SpawnError
        from navsim.world import WorldError
        from services.sim.config import parse_spawn

        world, spawn = sim[0].world or DEFAULT_WORLD, sim[0].spawn
        try:
            Simulation(world, spawn=parse_spawn(spawn) if spawn else None)
        except (WorldError, SpawnError, ValueError) as exc:
            raise LaunchError(f"sim: {exc}") from None
    for name in config.options:
        if name in by_name:
            _check_options(by_name[name].command, name)
    policy = service_config(by_name["policy"]) if "policy" in by_name else None
    if policy is not None and config.model:
        from navpolicy.modelcard import ModelError, estimator_problem, read_card

        # Readable, and its card promising what its u needs (compose's `reference` needs a
        # reference network), so a run never starts to stand still; read without torch
        # (navpolicy/modelcard.py: the policy checks the weights themselves when it starts).
        try:
            card = read_card(config.model)
        except ModelError as exc:
            raise LaunchError(f"--model: {exc}") from None
        problem = estimator_problem(policy[0].uncertainty, card.name, card.path, **card.holds())
        if problem is not None:
            raise LaunchError(f"--model: {problem}")


def _check_options(command: list[str], name: str) -> None:
    """A project service's whole command line, through that service's own parser (which also
    loads what its options name, e.g. a matrix file); LaunchError with its one-line error."""
    import importlib.util
    import io

    if command[1:2] != ["-m"] or not command[2].startswith("services."):
        return     # a replacement judges its own options
    module = next((m for m in (f"{command[2]}.service", f"{command[2]}.__main__")
                   if importlib.util.find_spec(m) is not None), None)
    if module is None or not hasattr(importlib.import_module(module), "parse_args"):
        return
    errors = io.StringIO()
    try:
        with contextlib.redirect_stderr(errors), contextlib.redirect_stdout(io.StringIO()):
            importlib.import_module(module).parse_args(command[3:])
    except SystemExit as exc:
        if exc.code:
            lines = errors.getvalue().strip().splitlines() or [str(exc.code)]
            raise LaunchError(f"{name}: {lines[-1].split('error: ', 1)[-1]}") from None
