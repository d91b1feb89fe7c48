"""A Zenoh router as a process of its own: `python -m common.router [--config FILE] [--listen ENDPOINT]...`.

Two users, one router (the zenoh every service uses, eclipse-zenoh 1.10.2, the official
router's version in compose.yaml):
- compose.local.yaml runs it in place of the eclipse/zenoh image where no image registry can
  be reached: `--listen tcp/0.0.0.0:7447`, multicast scouting off as there;
- `wary up --secure` runs its rendezvous this way, from the router.json5 that `common.secure`
  writes (TLS only, the run's ACL). In its own process the router's routing threads never
  wait for a Python callback of the launcher's, which in the launcher's process every
  message of a client stack would (measured: lockstep at about a third of the plain stack's
  speed). compose.secure.yaml gives the same file to the eclipse/zenoh image's zenohd.

A --config file is the base and --listen replaces its endpoints, as in every service
(common/bus.py). It prints one line once it listens, routes until SIGTERM or SIGINT, then
closes and exits 0.
"""
from __future__ import annotations

import argparse
import json
import signal
import sys
import threading

from common.options import OneLineParser

DEFAULT_LISTEN = "tcp/0.0.0.0:7447"


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(prog="python -m common.router", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--config", metavar="FILE",
                        help="a Zenoh configuration file with mode router (e.g. common.secure's router.json5)")
    parser.add_argument("--listen", action="append", metavar="ENDPOINT",
                        help=f"endpoint to listen on; repeatable (default: the file's, else {DEFAULT_LISTEN})")
    args = parser.parse_args(argv)
    import zenoh

    if args.config is None:
        conf = zenoh.Config()
        conf.insert_json5("mode", '"router"')
        conf.insert_json5("scouting/multicast/enabled", "false")
    else:
        try:
            conf = zenoh.Config.from_file(args.config)
        except Exception as exc:
            print(f"error: --config {args.config}: not a readable Zenoh configuration file ({exc})", file=sys.stderr)
            return 2
        if json.loads(conf.get_json("mode")) != "router":
            print(f"error: --config {args.config}: its mode must be \"router\"", file=sys.stderr)
            return 2
    if args.listen or args.config is None:
        conf.insert_json5("listen/endpoints", json.dumps(args.listen or [DEFAULT_LISTEN]))
    listen = json.loads(conf.get_json("listen/endpoints"))
    stop = threading.Event()
    # As a container's PID 1 the process gets no default action for SIGTERM: without a
    # handler `docker stop` would wait out its grace period and kill it.
    for signum in (signal.SIGTERM, signal.SIGINT):
        signal.signal(signum, lambda *_: stop.set())
    try:
        session = zenoh.open(conf)
    except Exception as exc:   # zenoh raises ZError, its config layer plain exceptions
        print(f"error: router: cannot listen on {', '.join(listen)}: {exc}", file=sys.stderr)
        return 1
    with session:
        print(f"router {session.info.zid()} listening on {', '.join(listen)}", flush=True)
        # A timed wait: a signal handler runs only between the main thread's bytecodes.
        while not stop.wait(0.5):
            pass
    return 0


if __name__ == "__main__":
    sys.exit(main())
