"""Run the stack from compose.yaml as local processes on this machine.

`wary up` starts the very services that compose.yaml lists, with their commands and
environment, in depends_on order (a service waits until the ones it depends on are alive),
connected through a rendezvous of its own on a private unix socket in place of compose's
Zenoh router; it prints that endpoint as NAV_CONNECT=... so that other tools can join the
running stack. Each service's output is shown with its name in front; Ctrl-C stops them all
cleanly (and if wary up itself is killed, its services end with it); at the end it prints a
summary of the run and writes it to ./runs/<time>/summary.json (--out DIR in place of ./runs),
which says "interrupted": true, and the exit status is 130 (143), after Ctrl-C (SIGTERM).

Everything that can be judged before a process starts is checked first (robot name,
duration, world, spawn inside the world's walls and clear of obstacles, model file, --ros2's
--connect endpoints): a bad one is one line and exit status 2, and leaves no run folder; a
--ros2 router that is not there is one line and exit status 1, and leaves none either. A run in which most ticks were
stops exits 1 with a line saying so. With the same options and --seed a --lockstep run
gives the same recording, bit for bit, in every message without a wall-clock field; the run
folder's config.json records every seed in force.

While it runs, one status line (sim time, distance, collisions, stops, the policy's last u)
is rewritten in place on a terminal, or written every few seconds to a pipe or log. The
summary names what was run (world, model, mode, seeds), the wall time and the real-time
factor, and where run.mcap (and with --rerun save, run.rrd) went.

--config FILE.yaml gives any service's options by service and field name, as that
service's own --config FILE takes them (services/<name>/config.py), in place of --replace
for a changed option: e.g.

  sim: {rate: 10, cmd_timeout: 0.4}
  arbiter: {deadline: 0.3, matrix: my_matrix.yaml}
  safety: {risk_profile: paper}
  policy: {samples: 30, uncertainty: mc}
  recorder: {keys: [nav/**, 0/**]}

Each is checked by that service's config and parser before anything starts; the effective
configuration (every service's command line) is in runs/<time>/config.json and in
run.mcap's metadata (wary.config); --print-config shows every option of every service.
true turns a flag on; false and null leave the option as compose has it. Option names
(cmd-timeout), the old spelling, are still read, with a deprecation notice.

examples:
  wary up                                   60 s in turtlebot3_world, wall clock, 5 Hz
  wary up --lockstep --duration 300         5 simulated minutes as fast as the stack goes
  wary up --world house --spawn=-3,1,0      (use the = form: negative numbers read as options)
  wary up --skip recorder
  wary up --replace expert="python my_expert.py"   any process that honours the contract
  wary up --secure --duration 30            TLS, an identity per service, an ACL at the router
  wary up --ros2 --connect tcp/192.168.1.20:7447   drive a ROS 2 TurtleBot3 (docs/ros2.md)
  wary up --config slow.yaml --lockstep

joining the running stack from another terminal (the endpoint is the NAV_CONNECT= line):
  NAV_CONNECT=unixsock-stream/... wary topics
  NAV_CONNECT=unixsock-stream/... wary echo nav/tb3/cmd_vel --count 3
  NAV_CONNECT=unixsock-stream/... wary status
  NAV_CONNECT=unixsock-stream/... python -m common.health policy
  NAV_CONNECT=unixsock-stream/... python -m services.expert --teleop
      (drives the robot when the stack runs with `--skip expert` and a --config file that
      says `sim: {drive: expert}`)
"""
from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

from common import options
from common.bus import add_robot_arg
from common.contract import DEFAULT_WORLD, MODES
from common.progress import LiveLine
from wary.compose import COMPOSE_FILE, ROOT
from wary.errors import Interrupted, UsageError
from wary.export import DEFAULT_LISTEN as FOXGLOVE_LISTEN
from wary.places import RUN_BYTES_PER_SIM_S, add_runs_out_arg, check_output_place
from wary.stack import RECORDING, LaunchError, RunResult, StackConfig, check, effective_config, plan_services, service_config, service_line
from wary.stack import run as run_stack
from wary.stack.config import CONFIG_CLASSES, config_class
from wary.viewer import LOOPBACK

FIELD_NAME = re.compile(r"[a-z][a-z0-9_]*")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", help="empty, house, turtlebot3_world or an MJCF file (default: compose's, "
                                   f"{DEFAULT_WORLD})")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="spawn pose; write --spawn=X,Y,YAW (default: the world's own)")
    p.add_argument("--seed", type=int, default=0,
                   help="seed of the sim's LiDAR noise and of the policy's dropout masks")
    p.add_argument("--duration", type=float, default=60.0,
                   help="simulated seconds to run, then stop everything (0 = until Ctrl-C)")
    p.add_argument("--lockstep", action="store_true",
                   help="the sim waits for each command instead of running on the wall clock")
    p.add_argument("--physics-dt", type=float, metavar="S",
                   help="the sim's physics step, a whole divisor of the 0.2 s period: larger is faster and coarser "
                        "(default: the sim's 0.002; docs/robot.md, \"The physics step\")")
    p.add_argument("--mode", choices=MODES,
                   help="the arbiter's mode: the seed's ablation configurations (default: compose's, full)")
    p.add_argument("--samples", type=int, help="MC-dropout passes T of the policy (default: the policy's, 20)")
    p.add_argument("--model", help="the policy's model file (default: the one shipped in models/)")
    p.add_argument("--config", metavar="FILE.yaml",
                   help="services' options by service and field name (see above); checked before "
                        "anything starts (default: none)")
    p.add_argument("--print-config", action="store_true",
                   help="print the whole stack's effective configuration (every option of every service, "
                        "defaults included, as YAML) and exit without starting anything")
    p.add_argument("--only", action="append", metavar="NAMES",
                   help="run only these services (comma-separated; default: all of compose's)")
    p.add_argument("--skip", action="append", metavar="NAMES",
                   help="do not run these services (comma-separated; default: none)")
    p.add_argument("--replace", action="append", metavar="NAME=COMMAND", default=[],
                   help="run COMMAND in place of service NAME; it gets the same NAV_* environment, and "
                        "wary up's options for NAME except those COMMAND sets itself (default: none)")
    add_robot_arg(p)
    add_runs_out_arg(p, "runs")
    p.add_argument("--compose", default=str(COMPOSE_FILE), help="the compose file to read (default compose.yaml)")
    p.add_argument("--foxglove", nargs="?", const=FOXGLOVE_LISTEN, metavar="HOST:PORT",
                   help="serve the running stack on Foxglove's WebSocket protocol (default "
                        f"{FOXGLOVE_LISTEN}, this machine only; give 0.0.0.0:8765 to let others connect)")
    ros2 = p.add_argument_group("a ROS 2 robot or Gazebo instead of the sim (docs/ros2.md)")
    ros2.add_argument("--ros2", action="store_true",
                      help="no sim: services/ros2 bridges a robot on rmw_zenoh (its /scan, /odom, "
                           "/cmd_vel), the stack joins its Zenoh router, the recorder records both "
                           "nav/** and the ROS 2 domain, and --duration is wall seconds")
    ros2.add_argument("--connect", action="append", metavar="ENDPOINT",
                      help="with --ros2: the ROS 2 graph's router (rmw_zenohd); repeatable "
                           "(default tcp/localhost:7447)")
    ros2.add_argument("--domain", type=int, default=0, metavar="N", help="with --ros2: ROS_DOMAIN_ID (default 0)")
    ros2.add_argument("--cmd-type", metavar="Twist|TwistStamped",
                      help="with --ros2: the robot's cmd_vel type (default Twist)")
    p.add_argument("--rerun", choices=["save", "spawn", "web"],
                   help="show the run in rerun as it goes: save writes runs/<time>/run.rrd, spawn opens "
                        "the native viewer (needs a display), web serves the web viewer while the stack "
                        "runs (URL printed) (default: none)")
    p.add_argument("--bind", default=LOOPBACK, metavar="ADDR",
                   help="with --rerun web, the address its servers listen on (0.0.0.0: every interface)")
    p.add_argument("--secure", action="store_true",
                   help="every service a client of the rendezvous over mutual TLS, with certificates made "
                        "for this run (runs/<time>/secure/), its own identity and an ACL that lets it publish "
                        "only its own topics; prints how a trusted tool joins (common/secure.py)")


# Where rmw_zenohd listens by default.
ROS2_ROUTER = "tcp/localhost:7447"


def names(values: list[str] | None) -> tuple[str, ...]:
    return tuple(n.strip() for v in values or [] for n in v.split(",") if n.strip())


def config_options(path: str) -> dict[str, tuple[str, ...]]:
    """--config FILE.yaml: each service's options by field name, as its own --config FILE
    takes them, judged by its config dataclass, and given to it as command-line options;
    LaunchError naming what is wrong. Option names (risk-profile), the old spelling, are read
    too, with a one-line deprecation notice."""
    import yaml

    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as exc:
        raise LaunchError(f"--config {path}: cannot read it: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        where = getattr(exc, "problem_mark", None)
        raise LaunchError(f"--config {path}: not YAML" + (f" (line {where.line + 1})" if where else "")) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise LaunchError(f"--config {path}: a map of service names to their options, e.g. 'arbiter: {{deadline: 0.3}}'")
    given: dict[str, tuple[str, ...]] = {}
    old = []
    for service, values in data.items():
        if not isinstance(values, dict):
            raise LaunchError(f"--config {path}: {service}: a map of field names to values, e.g. {{deadline: 0.3}}")
        fields = {str(name).lstrip("-").replace("-", "_"): value for name, value in values.items()}
        old += [str(name) for name in values if str(name) not in fields]
        given[str(service)] = _file_options(path, str(service), fields)
    if old:
        print(f"wary up: warning: --config {path}: option names ({', '.join(old)}) are deprecated, write field "
              f"names ({', '.join(n.lstrip('-').replace('-', '_') for n in old)})", file=sys.stderr)
    return given


def _file_options(path: str, service: str, fields: dict) -> tuple[str, ...]:
    """A --config file's fields of one service as its command-line options (null and false
    leave an option as compose has it); LaunchError naming a bad one."""
    if service not in CONFIG_CLASSES:      # not a project service: plan_services says so, or runs it as given
        for name, value in fields.items():
            if not FIELD_NAME.fullmatch(name):
                raise LaunchError(f"--config {path}: {service}: {name!r} is not a field name (e.g. risk_profile)")
            if not isinstance(value, (int, float, str)):
                raise LaunchError(f"--config {path}: {service}.{name}: one value (a number, a word or true/false), "
                                  f"not {type(value).__name__}")
        return tuple(options.flag(name) if value is True else f"{options.flag(name)}={value}" for name, value in fields.items()
                     if value is not False)
    cls = config_class(service)
    try:
        values = options.checked_values(cls, fields, f"--config {path}: {service}")
    except ValueError as exc:
        raise LaunchError(str(exc)) from None
    return tuple(options.argv_of(cls, {k: v for k, v in values.items() if v is not None}))


def config_from(args: argparse.Namespace) -> StackConfig:
    """wary up's options as the launcher's; LaunchError for a --replace that is not NAME=COMMAND
    or a --config file that is not one."""
    replace = {}
    for item in args.replace:
        name, sep, command = item.partition("=")
        if not sep or not command.strip():
            raise LaunchError(f"--replace {item!r}: write NAME=COMMAND, e.g. --replace expert='python my.py'")
        replace[name.strip()] = command
    if not args.ros2 and (args.connect or args.cmd_type):
        raise LaunchError("--connect and --cmd-type go with --ros2 (a ROS 2 robot in place of the sim)")
    given = config_options(args.config) if args.config else {}
    if args.ros2 and args.cmd_type:
        given["ros2"] = (*given.get("ros2", ()), *options.argv_of(config_class("ros2"), {"cmd_type": args.cmd_type}))
    if args.foxglove is not None:
        host, sep, port = args.foxglove.rpartition(":")
        if not sep or not host or not port.isdigit() or not 0 <= int(port) <= 65535:
            raise LaunchError(f"--foxglove {args.foxglove!r}: write HOST:PORT, e.g. 127.0.0.1:8765")
    return StackConfig(world=args.world, spawn=args.spawn, seed=args.seed, duration=args.duration,
                       lockstep=args.lockstep, physics_dt=args.physics_dt, mode=args.mode, model=args.model,
                       samples=args.samples, robot=args.robot, only=names(args.only), skip=names(args.skip),
                       replace=replace,
                       compose=Path(args.compose), rerun=args.rerun, rerun_bind=args.bind, options=given,
                       secure=args.secure, ros2=tuple(args.connect or [ROS2_ROUTER]) if args.ros2 else (),
                       ros2_domain=args.domain, foxglove=args.foxglove)


def what_ran(config: StackConfig, run_dir: Path, result: RunResult) -> list[tuple[str, str]]:
    """The summary's first rows: what was run, how long it took, where its files are."""
    from navpolicy.modelcard import DEFAULT_MODEL, is_shipped

    planned = {s.name: service_config(s) for s in plan_services(config, run_dir)}
    # "shipped" only for the file as it was shipped: one written over is named as what it is.
    default_model = DEFAULT_MODEL.relative_to(ROOT)
    default_model = (f"{default_model} (shipped)" if is_shipped(DEFAULT_MODEL) else
                     f"{default_model} (NOT the shipped model: its sha256 is not the one in models/SHA256SUMS)")

    def shown(name: str, field: str, default: str) -> str:
        if name not in planned:
            return f"n/a (no {name})"
        return (getattr(planned[name][0], field, None) if planned[name] else None) or default

    rtf = result.figures.get("real_time_factor")
    rows = [("world", shown("sim", "world", DEFAULT_WORLD)),
            ("model", shown("policy", "model", default_model)),
            ("mode", shown("arbiter", "mode", "full")),
            ("seeds", ", ".join(f"{name} {seed}" for name, seed in config.seeds().items())),
            ("wall time (start-up included)", f"{result.wall_s:.1f} s"),
            ("real-time factor (while ticking)", f"{rtf:.2f}x" if rtf else "n/a")]
    if result.recording.exists():
        rows.append(("recording", str(result.recording)))
    rrd = run_dir / RECORDING.with_suffix(".rrd")
    if rrd.exists():
        rows.append(("rerun file", str(rrd)))
    return rows


# Past this share of a run's ticks in unfamiliar surroundings, the summary says how to teach
# the model this building.
MOSTLY_UNFAMILIAR_PCT = 50.0


def adapt_hint(config: StackConfig) -> str:
    """The README's recipe for a new building, for this run's world and model."""
    world = config.world or DEFAULT_WORLD
    stem = Path(world).stem
    model = f" --model {config.model}" if config.model else ""
    return (f"wary up: most of this run was in surroundings the model was not taught; to adapt it to "
            f"this building (docs/training.md, \"DAgger in a new building\"):\n"
            f"  wary collect --world {world} --duration 105 --spawns 4 --out data/{stem}-demos\n"
            f"  wary dagger --world {world} --data data/{stem}-demos{model} --rounds 2 --budget 600 --spawns 8 "
            f"--duration 30 --gate uncertainty --out data/dagger-{stem} --final models/{stem}.pt")


def print_config(config: StackConfig, run_dir: Path) -> int:
    """--print-config: what each service would run with, checked as a run would be."""
    import yaml

    specs = plan_services(config, run_dir)
    check(config, specs)
    print(yaml.safe_dump(effective_config(specs), sort_keys=False), end="")
    return 0


def run(args: argparse.Namespace) -> int:
    out = check_output_place(args.out, need_bytes=int(args.duration * RUN_BYTES_PER_SIM_S))
    run_dir = out / time.strftime("%Y-%m-%dT%H-%M-%S")
    console = LiveLine(sys.stdout)

    def say(name: str, line: str) -> None:
        console.print(service_line(name, line))

    def status(summary) -> None:
        console.show(service_line("wary", summary.live(args.duration)))

    try:
        config = config_from(args)
        if args.print_config:
            return print_config(config, run_dir)
        result = run_stack(config, run_dir, say, status)
    except LaunchError as exc:
        raise UsageError(str(exc)) from None
    finally:
        console.close()
    if result.failure:
        print(f"wary up: error: {result.failure}", file=sys.stderr)
    for name, code in result.exit_codes.items():
        if code != 0:   # the run may look whole, and still the status says it failed: say why
            print(f"wary up: error: {name} exited with status {code} (its output is above)", file=sys.stderr)
    print(f"\nwary up: run summary ({run_dir})\n{result.summary.table(what_ran(config, run_dir, result))}")
    if result.figures.get("unfamiliar_pct", 0.0) > MOSTLY_UNFAMILIAR_PCT:
        print(adapt_hint(config))
    if result.interrupted:
        kept = f"{result.recording} and " if result.recording.exists() else ""
        raise Interrupted(result.interrupted, f"the services were stopped; kept {kept}"
                                              f"{run_dir / 'summary.json'} (\"interrupted\": true)")
    return 0 if result.ok else 1
