"""The Zenoh session factory every service uses: the contract's common options.

    --robot NAME        NAV_ROBOT   (default tb3)
    --connect ENDPOINT  NAV_CONNECT (comma-separated; repeatable)
    --listen ENDPOINT   NAV_LISTEN  (comma-separated; repeatable)
    --scout             NAV_SCOUT=1 (multicast scouting; off so test runs never cross-talk)
    --zenoh-config FILE NAV_ZENOH_CONFIG (a Zenoh configuration file: mode, TLS, authentication)

The file, when given, is the base; the options above are set over it (a --connect or
--listen given replaces the file's endpoints; without them the file's own stand).
Sessions open in peer mode unless the file sets another mode. A peer with no --listen and
none in the file still listens on an ephemeral loopback TCP port: peers that meet through a
router learn each other's locators by gossip and connect directly, because a zenoh 1.10
router does not forward between two peers. A client (the secure set-up, `common.secure`)
listens on nothing: every message goes through its router, whose ACL sees it.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import re
import socket
import time
from dataclasses import dataclass

import zenoh

from common.contract import DEFAULT_ROBOT
from common.keys import check_robot

LOOPBACK_LISTEN = "tcp/127.0.0.1:0"
# A peer's default is to open at once and retry its connect endpoints forever, so a typo in
# --connect would give a service that runs and never hears anything. Instead opening waits
# this long for every --connect endpoint and fails naming them. Once open, a lost endpoint is
# still retried without end (a restarted router is found again): exit_on_failure only
# governs the start.
CONNECT_TIMEOUT_MS = 5000


def _env_list(name: str) -> list[str]:
    return [e.strip() for e in os.environ.get(name, "").split(",") if e.strip()]


def robot_name(text: str) -> str:
    """argparse type of --robot; argparse also applies it to a default from NAV_ROBOT. The
    parsers' one-line error (common.options.OneLineParser) names the option and the name."""
    try:
        return check_robot(text)
    except ValueError as exc:
        where = " (the value of NAV_ROBOT)" if text == os.environ.get("NAV_ROBOT") else ""
        raise argparse.ArgumentTypeError(f"{exc}{where}") from None


def add_robot_arg(parser, default: str = DEFAULT_ROBOT, env: bool = False) -> None:
    """--robot NAME, validated; with env=True its default comes from NAV_ROBOT (services)."""
    parser.add_argument("--robot", type=robot_name, default=os.environ.get("NAV_ROBOT", default) if env else default,
                        help="robot name, the keys' nav/<robot>/ prefix: letters, digits, _ and - "
                             + ("(env NAV_ROBOT, " if env else "(") + f"default {default})")


def add_bus_args(parser: argparse.ArgumentParser) -> None:
    g = parser.add_argument_group("bus (the contract's common options)")
    add_robot_arg(g, env=True)
    g.add_argument("--connect", action="append", default=None, metavar="ENDPOINT",
                   help="Zenoh endpoint to connect to, e.g. tcp/127.0.0.1:7447 or "
                        "unixsock-stream/<dir>/zenoh.sock; repeatable (env NAV_CONNECT, comma-separated)")
    g.add_argument("--listen", action="append", default=None, metavar="ENDPOINT",
                   help="Zenoh endpoint to listen on; repeatable (env NAV_LISTEN, comma-separated; "
                        f"default {LOOPBACK_LISTEN}, an ephemeral loopback port)")
    g.add_argument("--scout", action="store_true", default=os.environ.get("NAV_SCOUT") == "1",
                   help="enable multicast scouting (env NAV_SCOUT=1; off by default)")
    g.add_argument("--zenoh-config", default=os.environ.get("NAV_ZENOH_CONFIG") or None, metavar="FILE",
                   help="a Zenoh configuration file (JSON5: mode, TLS, authentication), the base the "
                        "options above are set over (env NAV_ZENOH_CONFIG; wary up --secure writes one "
                        "per service)")


@dataclass(frozen=True)
class BusOptions:
    """The options above as a command gives them, typed (the launcher plans a service as its
    config and these): None, () or off where the command gives none, so that the service's
    environment (NAV_*) or default stands. `common.options.to_argv(bus)` writes them."""
    robot: str | None = None
    connect: tuple[str, ...] = ()
    listen: tuple[str, ...] = ()
    scout: bool = False
    zenoh_config: str | None = None

    @classmethod
    def read(cls, argv: list[str]) -> BusOptions:
        """The bus options of `argv`, read by add_bus_args' own parser; ValueError with its
        one-line message for a bad one or for anything that is not one of them."""
        parser = argparse.ArgumentParser(add_help=False, allow_abbrev=False, exit_on_error=False)
        add_bus_args(parser)
        parser.set_defaults(robot=None, scout=False, zenoh_config=None)   # not the environment's
        errors = io.StringIO()
        try:
            with contextlib.redirect_stderr(errors):      # argparse's own exits print there
                args, rest = parser.parse_known_args(argv)
        except (SystemExit, argparse.ArgumentError) as exc:
            raise ValueError(str(exc) if isinstance(exc, argparse.ArgumentError)
                             else errors.getvalue().strip().removeprefix("error: ")) from None
        if rest:
            raise ValueError(f"unrecognized arguments: {' '.join(rest)}")
        return cls(args.robot, tuple(args.connect or ()), tuple(args.listen or ()), args.scout, args.zenoh_config)


def endpoints(values: list[str] | None, env: str) -> list[str]:
    """Command-line endpoints (each may be comma-separated) or else the environment's."""
    if values is None:
        return _env_list(env)
    return [e.strip() for v in values for e in v.split(",") if e.strip()]


def _base_config(path: str | None) -> zenoh.Config:
    if path is None:
        return zenoh.Config()
    try:
        return zenoh.Config.from_file(path)
    except Exception as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise SystemExit(f"error: --zenoh-config {path}: not a readable Zenoh configuration file ({reason})") from None


def _mode(conf: zenoh.Config) -> str:
    """The configured mode; a file that names none leaves Zenoh's null, which opens a peer."""
    return json.loads(conf.get_json("mode")) or "peer"


def _listed(conf: zenoh.Config, key: str) -> list:
    value = json.loads(conf.get_json(key))
    return value if isinstance(value, list) else []


def zenoh_config(connect: list[str], listen: list[str], scout: bool = False, file: str | None = None) -> zenoh.Config:
    """The session's configuration: `file` (a Zenoh config file) as the base, the contract's
    options set over it. SystemExit naming the file when it cannot be read."""
    conf = _base_config(file)
    mode = _mode(conf)
    conf.insert_json5("mode", json.dumps(mode))
    if connect or file is None:
        conf.insert_json5("connect/endpoints", json.dumps(connect))
    if _listed(conf, "connect/endpoints"):
        conf.insert_json5("connect/timeout_ms", str(CONNECT_TIMEOUT_MS))
        conf.insert_json5("connect/exit_on_failure", "true")
    if listen:
        conf.insert_json5("listen/endpoints", json.dumps(listen))
    elif mode in ("peer", "client") and not _listed(conf, "listen/endpoints"):
        # Not Zenoh's mode-dependent default: a peer's listens on every interface.
        conf.insert_json5("listen/endpoints", json.dumps([LOOPBACK_LISTEN] if mode == "peer" else []))
    conf.insert_json5("scouting/multicast/enabled", "true" if scout else "false")
    return conf


def is_client(args: argparse.Namespace) -> bool:
    """Whether the session these options open is a Zenoh client (the secure set-up's)."""
    return _mode(_base_config(getattr(args, "zenoh_config", None))) == "client"


class EndpointError(SystemExit):
    """An endpoint that is not one (exit_status 2: a usage error) or that did not answer (1);
    the message is one line, what a service prints as it exits."""

    def __init__(self, message: str, exit_status: int):
        super().__init__(message)
        self.exit_status = exit_status


# <protocol>/<address>, as Zenoh reads an endpoint; the IP transports' address is HOST:PORT.
ENDPOINT = re.compile(r"(?P<protocol>[a-z][a-z0-9-]*)/(?P<address>[^?#]+)([?#].*)?")
HOST_PORT_PROTOCOLS = ("tcp", "udp", "tls", "quic", "ws")
ENDPOINT_EXAMPLE = "e.g. tcp/127.0.0.1:7447 or unixsock-stream/<dir>/zenoh.sock"


def check_endpoint(text: str, option: str, listen: bool = False) -> None:
    """EndpointError naming `option` when `text` is not an endpoint Zenoh could try. A listen
    endpoint may give port 0 (any free port: compose's health checks listen so)."""
    form = ENDPOINT.fullmatch(text)
    if form is None:
        raise EndpointError(f"error: {option} {text!r}: not an endpoint; write <protocol>/<address>, "
                            f"{ENDPOINT_EXAMPLE}", 2)
    if form["protocol"] in HOST_PORT_PROTOCOLS:
        host, sep, port = form["address"].rpartition(":")
        least = 0 if listen else 1
        if not sep or not host or not port.isdigit() or not least <= int(port) < 65536:
            raise EndpointError(f"error: {option} {text!r}: a {form['protocol']} endpoint's address is "
                                f"HOST:PORT with a port {least}-65535, e.g. {form['protocol']}/127.0.0.1:7447", 2)


def nothing_at(endpoint: str) -> str | None:
    """Why nothing can answer at `endpoint` (no such host or socket file, nothing listening),
    found at once by hand; None when something listens there or it cannot be told."""
    form = ENDPOINT.fullmatch(endpoint)
    protocol, address = form["protocol"], form["address"]
    if protocol == "unixsock-stream":
        return None if os.path.exists(address) else "no such socket file"
    if protocol not in ("tcp", "tls"):
        return None
    host, _, port = address.rpartition(":")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=1.0).close()
    except socket.gaierror:
        return f"no host {host}"
    except ConnectionRefusedError:
        return f"nothing listens on port {port} (connection refused)"
    except OSError as exc:
        return f"no answer ({exc.strerror or type(exc).__name__})"
    return None


def check_answering(named: list[str], option: str, nothing: str) -> None:
    """Each of `named` an endpoint (EndpointError, exit_status 2), and at least one with
    something there to answer: where nothing can, EndpointError (exit_status 1) saying
    `nothing` and why for each, at once, rather than after Zenoh's connect timeout (a person
    at the terminal waits for it)."""
    for endpoint in named:
        check_endpoint(endpoint, option)
    dead = [(e, nothing_at(e)) for e in named]
    if all(reason for _, reason in dead):
        raise EndpointError(f"error: {option}: {nothing} (tried "
                            + "; ".join(f"{e}: {reason}" for e, reason in dead) + ")", 1)


def why_unreachable(endpoint: str) -> str:
    """What is at an endpoint that Zenoh gave up on, for the one line that names it."""
    reason = nothing_at(endpoint)
    if reason:
        return reason
    if endpoint.startswith("tls/"):
        return ("something listens there, but the TLS handshake failed: its certificate, or this session's "
                "credentials (NAV_ZENOH_CONFIG), were refused")
    return "something listens there, but no Zenoh session was opened with it (a TLS-only router, or not Zenoh)"


def open_session(args: argparse.Namespace) -> zenoh.Session:
    """A session from parsed bus options; raises SystemExit (EndpointError) naming a bad
    endpoint or file."""
    file = getattr(args, "zenoh_config", None)
    for name, values, env in (("connect", args.connect, "NAV_CONNECT"), ("listen", args.listen, "NAV_LISTEN")):
        for endpoint in endpoints(values, env):
            check_endpoint(endpoint, f"--{name}" if values is not None else env, listen=name == "listen")
    conf = zenoh_config(endpoints(args.connect, "NAV_CONNECT"), endpoints(args.listen, "NAV_LISTEN"), args.scout, file)
    connect, listen = _listed(conf, "connect/endpoints"), _listed(conf, "listen/endpoints")
    try:
        return zenoh.open(conf)
    except Exception as exc:
        if connect and "Unable to connect" in str(exc):
            tried = "; ".join(f"{e}: {why_unreachable(e)}" for e in connect)
            option = "--connect" if args.connect is not None else "NAV_CONNECT"
            raise EndpointError(f"error: {option}: cannot reach the stack within {CONNECT_TIMEOUT_MS / 1000:g} s "
                                f"(tried {tried}" + (f"; credentials of {file})" if file else ")"), 1) from None
        raise SystemExit(f"error: cannot open a Zenoh session (connect {connect or 'none'}, "
                         f"listen {listen or 'none'}{', config ' + file if file else ''}): {exc}") from None


# A link brings its peer's subscriptions a moment after it opens.
DECLARATIONS_S = 0.1


def await_live_services(session: zenoh.Session, robot: str, timeout: float, own_tokens: int = 0,
                        client: bool = False) -> bool:
    """Wait until this session is linked directly to every service that has declared itself
    alive under nav/<robot>/alive/ (less `own_tokens` of this session's own), then a moment
    for their subscriptions to arrive. Peers learn each other from the router one by one, and
    what a publisher sends before a peer is linked never reaches that peer. A client has one
    link, its router, through which every service is reached once declared alive. False on
    timeout."""
    alive = f"nav/{robot}/alive/*"
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        services = sum(r.ok is not None for r in session.liveliness().get(alive, timeout=0.2))
        if client or len(list(session.info.peers_zid())) >= services - own_tokens:
            time.sleep(DECLARATIONS_S)
            return True
        time.sleep(0.02)
    return False
