"""What `wary topics`, `wary echo` and `wary status` share: joining a running stack.

They join the bus at the endpoint `wary up` prints as `NAV_CONNECT=<endpoint>` (or compose's
router, tcp/HOST:7447), given as that environment variable or --connect. With neither there
is no stack to join, and they say so rather than wait on an empty bus.
"""
from __future__ import annotations

import argparse

from common.bus import await_live_services, check_answering, endpoints, open_session

# How long joining waits to be linked to every live service (peers meet through the router
# one by one, and a zenoh 1.10 router does not forward between two peers).
LINK_TIMEOUT_S = 5.0

JOIN_HELP = ("NAV_CONNECT=<endpoint> (the line `wary up` prints) or --connect ENDPOINT; "
             "compose's router is tcp/HOST:7447")


def add_join_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--connect", action="append", default=None, metavar="ENDPOINT",
                   help="the running stack's Zenoh endpoint (env NAV_CONNECT, the line `wary up` prints; "
                        "default: that variable)")
    p.set_defaults(listen=None, scout=False)


def join(args: argparse.Namespace):
    """A session on the running stack's bus; SystemExit with one line when none is named
    or it cannot be reached."""
    named = endpoints(args.connect, "NAV_CONNECT")
    if not named:
        raise SystemExit(f"error: no stack to join: give {JOIN_HELP}")
    option = "--connect" if args.connect is not None else "NAV_CONNECT"
    check_answering(named, option, "no stack to join")
    session = open_session(args)
    await_live_services(session, "*", LINK_TIMEOUT_S)
    return session
