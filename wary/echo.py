"""Print the messages on a key of a running stack, decoded, one per line.

    NAV_CONNECT=<endpoint> wary echo nav/tb3/cmd_vel --count 3
    NAV_CONNECT=<endpoint> wary echo 'nav/tb3/*' --count 20     (several keys: each line names its key)

Each message is decoded as the contract's message for its key (other keys as a plain map)
and printed as one JSON object; byte fields (a scan's ranges) are shown by their length.
A payload that breaks the contract is a line on stderr, and echoing goes on. It runs until
--count messages were printed, or Ctrl-C.
"""
from __future__ import annotations

import argparse
import json
import queue
import sys

from wary.errors import Interrupted, UsageError, signal_of
from wary.join import add_join_args, join


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("key", metavar="KEY", help="a key or key expression, e.g. nav/tb3/cmd_vel or 'nav/tb3/*'")
    p.add_argument("--count", type=int, default=0, metavar="N", help="stop after N messages (0: until Ctrl-C)")
    add_join_args(p)


def line(key: str, payload: bytes, name_key: bool) -> tuple[str, bool]:
    """(the line for one sample, whether it is a message); a malformed one is its error."""
    from common.messages import MessageError
    from common.recording import decode

    try:
        msg = decode(key, payload)
    except MessageError as exc:
        return f"{key}: rejected: {exc}", False
    text = json.dumps(msg, default=lambda v: f"<{len(v)} bytes>" if isinstance(v, bytes) else repr(v))
    return (f"{key} {text}" if name_key else text), True


def run(args: argparse.Namespace) -> int:
    import zenoh

    if args.count < 0:
        raise UsageError("--count must be 0 (until Ctrl-C) or more")
    try:
        expr = zenoh.KeyExpr(args.key)
    except zenoh.ZError as exc:
        raise UsageError(f"{args.key!r} is not a key expression: {exc}") from None
    name_key = any(c in args.key for c in "*$")
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    printed = 0
    with join(args) as session:
        # The callback only queues: no printing, no decoding inside Zenoh's thread.
        sub = session.declare_subscriber(expr, lambda s: inbox.put((str(s.key_expr), s.payload.to_bytes())))
        try:
            while not args.count or printed < args.count:
                text, ok = line(*inbox.get(), name_key)
                print(text, file=sys.stdout if ok else sys.stderr, flush=True)
                printed += ok
        except KeyboardInterrupt as exc:
            raise Interrupted(signal_of(exc), f"{printed} message(s) printed") from None
        finally:
            sub.undeclare()
    return 0
