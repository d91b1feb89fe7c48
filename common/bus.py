"""The Zenoh session factory every service uses: the contract's common options.

    --robot NAME        NAV_ROBOT   (default tb3)
    --connect ENDPOINT  NAV_CONNECT (comma-separated; repeatable)
    --listen ENDPOINT   NAV_LISTEN  (comma-separated; repeatable)
    --scout             NAV_SCOUT=1 (multicast scouting; off so test runs never cross-talk)

Sessions open in peer mode. With no --listen a service still listens on an ephemeral
loopback TCP port: peers that meet through a router learn each other's locators by gossip
and connect directly, because a zenoh 1.10 router does not forward between two peers.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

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
    """argparse type of --robot: a bad name ends the program with one line (argparse's own
    error would print the whole usage block). Also applied to a default from NAV_ROBOT."""
    try:
        return check_robot(text)
    except ValueError as exc:
        print(f"error: --robot: {exc}", file=sys.stderr)
        raise SystemExit(2) from None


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


def endpoints(values: list[str] | None, env: str) -> list[str]:
    """Command-line endpoints (each may be comma-separated) or else the environment's."""
    if values is None:
        return _env_list(env)
    return [e.strip() for v in values for e in v.split(",") if e.strip()]


def zenoh_config(connect: list[str], listen: list[str], scout: bool = False) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    if connect:
        conf.insert_json5("connect/timeout_ms", str(CONNECT_TIMEOUT_MS))
        conf.insert_json5("connect/exit_on_failure", "true")
    conf.insert_json5("listen/endpoints", json.dumps(listen or [LOOPBACK_LISTEN]))
    conf.insert_json5("scouting/multicast/enabled", "true" if scout else "false")
    return conf


def open_session(args: argparse.Namespace) -> zenoh.Session:
    """A peer session from parsed bus options; raises SystemExit naming a bad endpoint."""
    connect = endpoints(args.connect, "NAV_CONNECT")
    listen = endpoints(args.listen, "NAV_LISTEN")
    try:
        return zenoh.open(zenoh_config(connect, listen, args.scout))
    except Exception as exc:
        if connect and "Unable to connect" in str(exc):
            raise SystemExit(f"error: --connect: cannot reach {', '.join(connect)} within "
                             f"{CONNECT_TIMEOUT_MS / 1000:g} s (each endpoint must answer)") from None
        raise SystemExit(f"error: cannot open a Zenoh session (connect {connect or 'none'}, "
                         f"listen {listen or [LOOPBACK_LISTEN]}): {exc}") from None


# A link brings its peer's subscriptions a moment after it opens.
DECLARATIONS_S = 0.1


def await_live_services(session: zenoh.Session, robot: str, timeout: float, own_tokens: int = 0) -> bool:
    """Wait until this session is linked directly to every service that has declared itself
    alive under nav/<robot>/alive/ (less `own_tokens` of this session's own), then a moment
    for their subscriptions to arrive. Peers learn each other from the router one by one, and
    what a publisher sends before a peer is linked never reaches that peer. False on timeout."""
    alive = f"nav/{robot}/alive/*"
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        services = sum(r.ok is not None for r in session.liveliness().get(alive, timeout=0.2))
        if len(list(session.info.peers_zid())) >= services - own_tokens:
            time.sleep(DECLARATIONS_S)
            return True
        time.sleep(0.02)
    return False
