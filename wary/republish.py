"""`wary replay --into-stack`: a recording back onto the bus, for a stack to answer.

The recorded payloads go out byte for byte on their recorded keys: at the recorded pace
times --speed, or with --speed 0 in lockstep: after each scan it waits (up to
--answer-timeout) for the stack's --answer message with that scan's seq.
"""
from __future__ import annotations

import sys
import threading
import time
from pathlib import Path

from common.progress import Progress
from wary.errors import CommandError


class Answers:
    """The seqs seen on the answering topic, filled by a Zenoh callback, awaited by the replay."""

    def __init__(self):
        self._cond = threading.Condition()
        self._seen: dict[str, set[int]] = {}

    def on_sample(self, sample) -> None:
        import msgpack
        try:
            seq = msgpack.unpackb(sample.payload.to_bytes()).get("seq")
        except Exception:
            return
        robot = str(sample.key_expr).split("/")[1]
        with self._cond:
            self._seen.setdefault(robot, set()).add(seq)
            self._cond.notify_all()

    def wait(self, robot: str, seq: int, timeout: float) -> bool:
        with self._cond:
            return self._cond.wait_for(lambda: seq in self._seen.get(robot, ()), timeout)


def into_stack(path: Path, args, zenoh_endpoints: list[str]) -> int:
    import msgpack
    import zenoh

    from common.bus import await_live_services, is_client, open_session
    from common.rosbag import read_run
    args.connect = zenoh_endpoints or None
    keys = args.keys or "nav/*/scan"
    records = list(read_run(path, keys, args.start, args.end))
    if not records:
        raise CommandError(f"{path}: no messages on {keys}")
    answers, missed = Answers(), 0
    with open_session(args) as session:
        pubs = {}
        subs = []
        if args.speed == 0:
            subs.append(session.declare_subscriber(f"nav/*/{args.answer}", answers.on_sample))
        for key in sorted({r.key for r in records}):
            pubs[key] = session.declare_publisher(key, congestion_control=zenoh.CongestionControl.BLOCK)
        _await_subscribers(pubs.values())
        for robot in sorted({r.key.split("/")[1] for r in records}):
            await_live_services(session, robot, timeout=10.0, client=is_client(args))
        progress = Progress("into the stack", len(records), "messages")
        t0, first = time.monotonic(), records[0].log_time
        for rec in records:
            if args.speed > 0:
                delay = t0 + (rec.log_time - first) / 1e9 / args.speed - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            pubs[rec.key].put(rec.data)
            if args.speed == 0 and rec.key.endswith("/scan"):
                try:
                    seq = msgpack.unpackb(rec.data)["seq"]
                except Exception:
                    seq = None
                if seq is not None and not answers.wait(rec.key.split("/")[1], seq, args.answer_timeout):
                    missed += 1
            progress.step()
        for sub in subs:
            sub.undeclare()
    note = f"; {missed} scans not answered on {args.answer} within {args.answer_timeout} s" if missed else ""
    print(f"republished {progress.done} messages on {len(pubs)} keys in {progress.elapsed():.1f} s{note}",
          file=sys.stderr)
    return 0


def _await_subscribers(publishers, timeout: float = 10.0) -> None:
    """Until every publisher has a subscriber (what is put before is lost), or the timeout."""
    end = time.monotonic() + timeout
    waiting = list(publishers)
    while waiting and time.monotonic() < end:
        waiting = [p for p in waiting if not p.matching_status.matching]
        if waiting:
            time.sleep(0.05)
    for p in waiting:
        print(f"warning: nothing subscribes to {p.key_expr}: its messages go nowhere", file=sys.stderr)

