"""Health check of one service: `python -m common.health SERVICE [bus options]`.

Asks the service's status queryable (nav/<robot>/<service>/status) and exits 0 when it
answers `ready: true`, 1 otherwise, printing what it found. compose.yaml's healthchecks
and `wary up` use it; a person can too.
"""
from __future__ import annotations

import argparse
import sys

from common import keys
from common.bus import add_bus_args, await_live_services, open_session
from common.messages import MessageError, unpack_map
from common.options import OneLineParser


def query_status(session, robot: str, service: str, timeout: float = 2.0) -> dict | None:
    """The service's status map, or None when nothing answered within `timeout` s."""
    key = keys.status(robot, service)
    for reply in session.get(key, timeout=timeout):
        if reply.ok is not None:
            try:
                return unpack_map(reply.ok.payload.to_bytes(), key)
            except MessageError:
                return None
    return None


def query_statuses(session, robot: str = "*", timeout: float = 2.0) -> dict[tuple[str, str], dict]:
    """(robot, service) -> status map of every service that answered within `timeout` s
    (`robot` may be `*`: every robot's). Each answer is taken as it comes: one slow service
    does not hold back the others'."""
    import zenoh

    found = {}
    for reply in session.get(keys.status(robot, "*"), timeout=timeout,
                             consolidation=zenoh.ConsolidationMode.NONE):
        if reply.ok is None:
            continue
        key = str(reply.ok.key_expr)
        try:
            status = unpack_map(reply.ok.payload.to_bytes(), key)
        except MessageError:
            continue
        found[(key.split("/")[1], key.split("/")[2])] = status
    return dict(sorted(found.items()))


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m common.health", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("service", help="service name: sim, policy, safety, arbiter, expert, recorder, trainer")
    parser.add_argument("--timeout", type=float, default=3.0, help="seconds to wait for an answer (default 3)")
    add_bus_args(parser)
    args = parser.parse_args(argv)
    with open_session(args) as session:
        # Linked to the services first: a query reaches only the peers this session is linked to.
        await_live_services(session, args.robot, args.timeout)
        status = query_status(session, args.robot, args.service, args.timeout)
    if status is None:
        print(f"{args.service}: no answer on {keys.status(args.robot, args.service)} within {args.timeout} s")
        return 1
    print(f"{args.service}: " + ", ".join(f"{k}={v}" for k, v in status.items()))
    return 0 if status.get("ready") is True else 1


if __name__ == "__main__":
    sys.exit(main())
