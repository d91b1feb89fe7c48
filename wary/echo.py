"""Print the messages on a key of a running stack, decoded, one per line.

    NAV_CONNECT=<endpoint> wary echo nav/tb3/cmd_vel --count 3
    NAV_CONNECT=<endpoint> wary echo 'nav/tb3/*' --count 20     (several keys: each line names its key)

Each message is decoded as the contract's message for its key (other keys as a plain map)
and printed as one JSON object. A scan's ranges (float32 beams, CONTRACT.md) are shown as
{"beams", "min", "max"} of the finite ones, and every beam with --ranges (null where a beam
is NaN, Infinity and -Infinity where no return was in range); other byte fields by their
length. A payload that breaks the contract is a line on stderr, and echoing goes on.

It says on stderr that it waits; when nothing has come on KEY for a few seconds it names the
keys that are live on nav/** (wary topics shows their rates). It runs until --count
messages were printed, Ctrl-C (status 130), or --timeout seconds pass without a message on
KEY (status 1, naming the live keys).
"""
from __future__ import annotations

import argparse
import json
import queue
import sys
import time

from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.join import add_join_args, join


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("key", metavar="KEY", help="a key or key expression, e.g. nav/tb3/cmd_vel or 'nav/tb3/*'")
    p.add_argument("--count", type=int, default=0, metavar="N", help="stop after N messages (0: until Ctrl-C)")
    p.add_argument("--timeout", type=float, default=0.0, metavar="S",
                   help="give up, with status 1, when S seconds pass without a message on KEY (0: wait until Ctrl-C)")
    p.add_argument("--ranges", action="store_true", help="a scan's every beam, not only their count, min and max")
    add_join_args(p)


# How long echo waits in silence before it names the keys that are live.
HINT_S = 3.0
# How many live keys a line names before it leaves the rest to `wary topics`.
SHOWN_KEYS = 12


def scan_summary(msg: dict, every_beam: bool) -> dict:
    """A decoded scan with its ranges as numbers: how many beams, the least and greatest
    finite range (null when none is), and with `every_beam` each beam (NaN as null)."""
    import numpy as np

    from common.messages import scan_ranges

    beams = scan_ranges(msg)
    finite = beams[np.isfinite(beams)]
    shown = {"beams": int(beams.size), "min": float(finite.min()) if finite.size else None,
             "max": float(finite.max()) if finite.size else None}
    if every_beam:
        shown["values"] = [None if np.isnan(b) else float(b) for b in beams]
    return {**msg, "ranges": shown}


def line(key: str, payload: bytes, name_key: bool, every_beam: bool = False) -> tuple[str, bool]:
    """(the line for one sample, whether it is a message); a malformed one is its error."""
    from common.messages import SCAN, MessageError, message_for_key
    from common.recording import decode

    try:
        msg = decode(key, payload)
    except MessageError as exc:
        return f"{key}: rejected: {exc}", False
    if message_for_key(key) is SCAN:
        msg = scan_summary(msg, every_beam)
    text = json.dumps(msg, default=lambda v: f"<{len(v)} bytes>" if isinstance(v, bytes) else repr(v))
    return (f"{key} {text}" if name_key else text), True


def live_keys(seen: set[str]) -> str:
    """What is live on nav/** (what echo heard there while it waited), for a line that says
    KEY is silent."""
    if not seen:
        return "nothing is live on nav/** either: is the stack running? (wary topics lists the live keys)"
    keys = sorted(seen)
    more = f" and {len(keys) - SHOWN_KEYS} more" if len(keys) > SHOWN_KEYS else ""
    return f"live on nav/**: {', '.join(keys[:SHOWN_KEYS])}{more} (wary topics shows their rates)"


def echo(args: argparse.Namespace, inbox: queue.SimpleQueue, seen: set[str], name_key: bool) -> int:
    """Print what comes into `inbox` until --count; the number printed. Past HINT_S of
    silence, a line naming the live keys; past --timeout, CommandError naming them; at a
    signal, Interrupted saying how many were printed."""
    printed, hinted, last = 0, False, time.monotonic()
    while not args.count or printed < args.count:
        silent = time.monotonic() - last
        waits = [t - silent for t, due in ((HINT_S, not hinted), (args.timeout, args.timeout > 0)) if due]
        try:
            got = inbox.get(timeout=max(0.0, min(waits))) if waits else inbox.get()
        except KeyboardInterrupt as exc:
            raise Interrupted(signal_of(exc), f"{printed} message(s) printed") from None
        except queue.Empty:
            if args.timeout > 0 and time.monotonic() - last >= args.timeout:
                raise CommandError(f"no message on {args.key} within {args.timeout:g} s; {live_keys(seen)}") from None
            if not hinted:
                print(f"wary echo: nothing on {args.key} for {HINT_S:g} s; {live_keys(seen)}", file=sys.stderr,
                      flush=True)
                hinted = True
            continue
        last = time.monotonic()
        text, ok = line(*got, name_key, args.ranges)
        print(text, file=sys.stdout if ok else sys.stderr, flush=True)
        printed += ok
    return printed


def run(args: argparse.Namespace) -> int:
    import zenoh

    if args.count < 0:
        raise UsageError("--count must be 0 (until Ctrl-C) or more")
    if not args.timeout >= 0:
        raise UsageError("--timeout must be 0 (wait until Ctrl-C) or a number of seconds")
    try:
        expr = zenoh.KeyExpr(args.key)
    except zenoh.ZError as exc:
        raise UsageError(f"{args.key!r} is not a key expression: {exc}") from None
    name_key = any(c in args.key for c in "*$")
    inbox: queue.SimpleQueue = queue.SimpleQueue()
    seen: set[str] = set()
    with join(args) as session:
        # The callbacks only queue and note: no printing, no decoding inside Zenoh's thread.
        sub = session.declare_subscriber(expr, lambda s: inbox.put((str(s.key_expr), s.payload.to_bytes())))
        live = session.declare_subscriber("nav/**", lambda s: seen.add(str(s.key_expr)))
        print(f"wary echo: waiting for messages on {args.key} (Ctrl-C stops)", file=sys.stderr, flush=True)
        try:
            echo(args, inbox, seen, name_key)
        finally:
            live.undeclare()
            sub.undeclare()
    return 0
