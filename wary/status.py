"""Every live service of a running stack, with its status and counters.

    NAV_CONNECT=<endpoint> wary status

Asks every service's status queryable (nav/<robot>/<service>/status, every robot) and prints
one line per service that answered: ready or not, then its counters (received, published,
rejected, dropped, pending, last_seq) and the rest of what it reports. Exit status 1 when
no service answered or one is not ready.
"""
from __future__ import annotations

import argparse

from wary.errors import CommandError
from wary.join import add_join_args, join

COUNTERS = ("received", "published", "rejected", "dropped", "pending", "last_seq")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--timeout", type=float, default=2.0, metavar="S", help="seconds to wait for the answers")
    add_join_args(p)


def status_line(robot: str, service: str, status: dict) -> str:
    first = [f"{k}={status[k]}" for k in COUNTERS if k in status]
    rest = [f"{k}={v}" for k, v in status.items() if k not in COUNTERS and k not in ("service", "ready", "publishes")]
    return f"{robot}/{service:<9} {'ready' if status.get('ready') is True else 'NOT READY':<9} " + " ".join(first + rest)


def run(args: argparse.Namespace) -> int:
    from common.health import query_statuses

    with join(args) as session:
        found = query_statuses(session, "*", args.timeout)
    if not found:
        raise CommandError(f"no service answered a status query within {args.timeout:g} s")
    for (robot, service), status in found.items():
        print(status_line(robot, service, status))
    return 0 if all(s.get("ready") is True for s in found.values()) else 1
