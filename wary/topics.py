"""The keys on a running stack's bus: how many messages each carried, at what rate, and
which service publishes it.

    NAV_CONNECT=<endpoint> wary topics [--seconds 3]

Listens to nav/** for --seconds, then prints one line per key seen. The publisher is the
live service whose status says it publishes that key (every service of this project says
so); a key no live service claims shows `?` (a replacement, a test, a person).
"""
from __future__ import annotations

import argparse
import time

from wary.errors import CommandError, UsageError
from wary.join import add_join_args, join


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seconds", type=float, default=3.0, metavar="S", help="how long to listen")
    add_join_args(p)


def publishers(statuses: dict[tuple[str, str], dict]) -> list[tuple[str, str]]:
    """(declared key, service) for every key a live service says it publishes."""
    return [(key, service) for (_, service), st in statuses.items() for key in st.get("publishes", ())]


def publisher_of(key: str, declared: list[tuple[str, str]]) -> str:
    import zenoh

    names = sorted({service for expr, service in declared if zenoh.KeyExpr(expr).intersects(zenoh.KeyExpr(key))})
    return ",".join(names) or "?"


def run(args: argparse.Namespace) -> int:
    from common.health import query_statuses

    if not args.seconds > 0:
        raise UsageError("--seconds must be positive")
    counts: dict[str, int] = {}

    def seen(sample) -> None:     # only counts: nothing slow inside Zenoh's callback
        key = str(sample.key_expr)
        counts[key] = counts.get(key, 0) + 1

    with join(args) as session:
        sub = session.declare_subscriber("nav/**", seen)
        time.sleep(args.seconds)
        sub.undeclare()
        declared = publishers(query_statuses(session, "*"))
    if not counts:
        raise CommandError(f"no message on nav/** within {args.seconds:g} s")
    width = max(len(k) for k in counts)
    print(f"{'key':<{width}}  {'messages':>8}  {'rate':>9}  publisher")
    for key in sorted(counts):
        print(f"{key:<{width}}  {counts[key]:>8}  {counts[key] / args.seconds:>6.1f} Hz  {publisher_of(key, declared)}")
    return 0
