"""What a run is: StackConfig, compose's services with its options (plan_services), and the
checks made before any process starts (check, LaunchError).
"""
from __future__ import annotations

import contextlib
import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

from common.contract import DEFAULT_ROBOT, DEFAULT_WORLD, LOCKSTEP_ARBITER_DEADLINE_S, MODES
from common.keys import check_robot
from wary.compose import COMPOSE_FILE, ComposeError, ServiceSpec, stack_services

RECORDING = Path("run.mcap")         # the recorder's file in a run folder


class LaunchError(ComposeError):
    """What stops a run before or while it starts; the message is one line."""


@dataclass
class StackConfig:
    """What to run: compose.yaml's services, with these options given to them."""
    world: str | None = None          # sim --world (None: compose's)
    spawn: str | None = None          # sim --spawn=X,Y,YAW (None: the world's own)
    seed: int = 0                     # sim --seed (LiDAR noise) and policy --seed (dropout masks)
    duration: float = 60.0            # simulated seconds, then the sim ends the run; 0: until stopped
    lockstep: bool = False            # the sim waits for each command (and the arbiter's deadline is 0.5 s)
    mode: str | None = None           # arbiter --mode (None: compose's)
    model: str | None = None          # policy --model (None: the shipped one)
    samples: int | None = None        # policy --samples
    robot: str = DEFAULT_ROBOT
    only: tuple[str, ...] = ()        # run only these services
    skip: tuple[str, ...] = ()        # do not run these
    replace: dict[str, str] = field(default_factory=dict)            # service -> command run in its place
    options: dict[str, tuple[str, ...]] = field(default_factory=dict)  # service -> more options for it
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


def _service_options(config: StackConfig, service: str, run_dir: Path | None) -> list[str]:
    """The config's options for one service, as command-line text. Paths are absolute: the
    services run in the project's folder, not in the caller's."""
    c = config
    run_dir = run_dir.absolute() if run_dir is not None else None
    out: dict[str, list[str]] = {
        "sim": ([f"--world={c.world}"] if c.world else []) + ([f"--spawn={c.spawn}"] if c.spawn else [])
               + [f"--seed={c.seed}"] + ([f"--duration={c.duration:g}"] if c.duration else [])
               + (["--lockstep"] if c.lockstep else []),
        "policy": [f"--seed={c.seed}"] + ([f"--samples={c.samples}"] if c.samples is not None else [])
                  + ([f"--model={Path(c.model).absolute()}"] if c.model else []),
        "arbiter": ([f"--mode={c.mode}"] if c.mode else [])
                   + ([f"--deadline={LOCKSTEP_ARBITER_DEADLINE_S}"] if c.lockstep else []),
        "recorder": ([f"--out={run_dir}"] + ([] if service in c.replace else [f"--name={RECORDING.stem}"])
                     if run_dir is not None else [])
                    + (["--keys=nav/**", f"--keys={c.ros2_domain}/**"] if c.ros2 else []),
        "ros2": [f"--domain={c.ros2_domain}"],
    }
    return out.get(service, [])


def _units(args: list[str]) -> list[tuple[str, list[str]]]:
    """A command line's arguments as (flag, its tokens): `--flag=V`, `--flag V` or `--flag`;
    anything else is a unit of its own, under its own text."""
    units: list[tuple[str, list[str]]] = []
    for arg in args:
        if units and units[-1][0].startswith("--") and len(units[-1][1]) == 1 and "=" not in units[-1][1][0] \
                and not arg.startswith("--"):
            units[-1][1].append(arg)      # the value of the `--flag` before it
        else:
            units.append((arg.split("=", 1)[0] if arg.startswith("--") else arg, [arg]))
    return units


# Options the services take more than once (argparse's "append"): every one in `options` is
# kept, e.g. the recorder's --keys nav/** --keys 0/** of a --ros2 run.
REPEATABLE = {"--keys", "--connect", "--listen", "--robot-seed"}


def with_options(command: list[str], options: list[str]) -> list[str]:
    """`command` with `options` in place of its own of the same flags, so that a command line
    says each option once: the value it runs with (of several in `options` for one flag, the
    last, as argparse would read them; all of them for a REPEATABLE one)."""
    last: dict[str, list[str]] = {}
    for flag, tokens in _units(options):
        kept = last.pop(flag, []) if flag in REPEATABLE else []
        last[flag] = kept + tokens
    start = next((i for i, arg in enumerate(command) if arg.startswith("--")), len(command))
    head, rest = command[:start], command[start:]      # the program (`python -m NAME`), its options
    kept = [t for flag, tokens in _units(rest) if flag not in last for t in tokens]
    return head + kept + [t for tokens in last.values() for t in tokens]


def plan_services(config: StackConfig, run_dir: Path | None = None) -> list[ServiceSpec]:
    """The services to start, in order, with the config's options applied; LaunchError if
    one is unknown. The recorder writes into `run_dir` instead of compose's volume."""
    specs = stack_services(Path(config.compose))
    if config.ros2:
        specs = ros2_services(specs)
    known = {s.name for s in specs}
    for name in [*config.only, *config.skip, *config.replace, *config.options]:
        if name not in known:
            raise LaunchError(f"unknown service '{name}': {config.compose} has {', '.join(sorted(known))}")
    chosen = []
    for spec in specs:
        if (config.only and spec.name not in config.only) or spec.name in config.skip:
            continue
        options = _service_options(config, spec.name, run_dir)
        if spec.name in config.replace:
            spec = spec.with_command(config.replace[spec.name])
            # A replacement's own options win: it was written for this run.
            own = {arg.split("=", 1)[0] for arg in spec.command if arg.startswith("--")}
            options = [o for o in options if o.split("=", 1)[0] not in own]
        spec.command = with_options(spec.command, options + list(config.options.get(spec.name, ())))
        if spec.command[0] == "python":
            spec.command[0] = sys.executable
        chosen.append(spec)
    if not chosen:
        raise LaunchError("no service left to run")
    return chosen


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


def service_config(spec: ServiceSpec):
    """The config a project service's planned command runs it with (its defaults included),
    and that command's other options (the bus's); None for a command that is not
    `python -m services.<name>` of a service with a config."""
    import importlib

    from common import options

    module = spec.command[2] if spec.command[1:2] == ["-m"] and len(spec.command) > 2 else ""
    name = module.removeprefix("services.")
    if module != f"services.{name}" or name not in CONFIG_CLASSES:
        return None
    cls = getattr(importlib.import_module(f"services.{name}.config"), CONFIG_CLASSES[name])
    return options.from_argv(cls, spec.command[3:])


def effective_config(specs: list[ServiceSpec]) -> dict[str, dict]:
    """The whole stack's effective configuration, by service: each project service's every
    option (from its config dataclass) and any bus options its command gives; a command of
    another program as it is."""
    import dataclasses

    out: dict[str, dict] = {}
    for spec in specs:
        parsed = service_config(spec)
        if parsed is None:
            out[spec.name] = {"command": list(spec.command)}
            continue
        config, bus = parsed
        fields = {k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(config).items()}
        out[spec.name] = {**fields, **({"bus options": bus} if bus else {})}
    return out


def option_value(command: list[str], flag: str) -> str | None:
    """The last value of `flag` in a command line (`--flag V` or `--flag=V`), as argparse reads it."""
    value = None
    for i, arg in enumerate(command):
        if arg == flag and i + 1 < len(command):
            value = command[i + 1]
        elif arg.startswith(flag + "="):
            value = arg.split("=", 1)[1]
    return value


def check(config: StackConfig, specs: list[ServiceSpec]) -> None:
    """What can be judged before any process starts; LaunchError naming the first problem.

    The world and spawn are judged by the sim's own Simulation (inside the world's walls,
    not in an obstacle), the model by the policy's own loader, each as the service that
    gets them would: from the very command it will be started with."""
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
    by_name = {s.name: s for s in specs}
    if "sim" in by_name and "services.sim" in by_name["sim"].command:
        from navsim.core import Simulation, SpawnError
        from navsim.world import WorldError
        from services.sim.config import parse_spawn

        command = by_name["sim"].command
        world = option_value(command, "--world") or DEFAULT_WORLD
        spawn = option_value(command, "--spawn")
        try:
            Simulation(world, spawn=parse_spawn(spawn) if spawn else None)
        except (WorldError, SpawnError, ValueError) as exc:
            raise LaunchError(f"sim: {exc}") from None
    for name in config.options:
        if name in by_name:
            _check_options(by_name[name].command, name)
    if "policy" in by_name and config.model:
        from navpolicy.modelfile import ModelError, load_model

        try:
            load_model(config.model)
        except (ModelError, OSError) as exc:
            raise LaunchError(f"--model: {exc}") from None


def _check_options(command: list[str], name: str) -> None:
    """A project service's whole command line, through that service's own parser (which also
    loads what its options name, e.g. a matrix file); LaunchError with its one-line error."""
    import importlib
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
