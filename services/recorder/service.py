"""The recorder: every message on the bus that matches --keys, into an MCAP file.

    python -m services.recorder --out DIR [--keys EXPR] [--rotate-per-episode] [bus options]

Lossless by design: its subscription blocks Zenoh when its queue is full (backpressure on
BLOCK publishers) instead of dropping. The chunk in progress is written every
--flush-interval seconds, so a SIGKILL loses at most that much; SIGTERM or SIGINT finishes
the file (summary and footer) and exits 0. See README.md beside this file.
"""
from __future__ import annotations

import argparse
import json
import os
import queue
import sys
import threading
import time
from dataclasses import replace

import msgpack
import zenoh

from common import keys, options
from common.bus import add_bus_args, open_session
from common.runtime import FIFO, Input, Node, ServiceRuntime, setup_logging
from services.recorder.config import DEFAULT_KEYS, RecorderConfig
from services.recorder.recorder import Recorder

# Samples the recorder may hold before Zenoh is made to wait: about 25 MB of scans.
CAPACITY = 16384
# Of the contract's 2 s for SIGTERM, what may go to writing samples still queued.
DRAIN_S = 0.7
QUERY_TIMEOUT_S = 0.5

# Every payload kept as it came, valid or not: the input is raw, and --keys moves it.
NODE = Node("recorder", inputs={"bus": Input(DEFAULT_KEYS, None, capacity=CAPACITY, overflow=FIFO)})


def parse_args(argv=None) -> tuple[RecorderConfig, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(RecorderConfig, prog="python -m services.recorder", description=__doc__)
    add_bus_args(parser)
    return options.parse(RecorderConfig, parser, argv)


def node_for(key_exprs: list[str]) -> Node:
    """The recorder reading each of these key expressions, one FIFO input apiece."""
    bus = NODE.inputs["bus"]
    return replace(NODE, inputs={("bus" if i == 0 else f"bus{i + 1}"): replace(bus, key=k)
                                 for i, k in enumerate(key_exprs)})


def run_config(path: str | None) -> dict | None:
    """--run-config's map; SystemExit with one line naming the file when it is not one."""
    if path is None:
        return None
    try:
        config = json.loads(open(path).read())
    except (OSError, ValueError) as exc:
        raise SystemExit(f"error: --run-config {path}: {getattr(exc, 'strerror', None) or exc}") from None
    if not isinstance(config, dict):
        raise SystemExit(f"error: --run-config {path}: not a JSON map")
    return config


class StatusQuerier:
    """Asks the stack's status queryables on a thread of its own, never on a Zenoh callback
    or the writer: a get waits up to its timeout, and the writer must keep draining."""

    def __init__(self, session: zenoh.Session, log):
        self._session, self._log = session, log
        self.answers: queue.SimpleQueue = queue.SimpleQueue()
        self._threads: list[threading.Thread] = []

    def ask(self, robot: str, reason: str) -> None:
        thread = threading.Thread(target=self._ask, args=(robot, reason), daemon=True,
                                  name=f"status-{reason}")
        self._threads = [t for t in self._threads if t.is_alive()] + [thread]
        thread.start()

    def join(self) -> None:
        """Wait for the gets in flight: a thread still inside Zenoh when the session closes
        and the interpreter exits can abort the process ("exception not rethrown")."""
        for thread in self._threads:
            thread.join(QUERY_TIMEOUT_S)

    def _ask(self, robot: str, reason: str) -> None:
        try:
            # No consolidation, and each answer handed on as it comes: a service that is slow
            # to close its query must not hold back the others' answers.
            for reply in self._session.get(keys.status(robot, "*"), timeout=QUERY_TIMEOUT_S,
                                           consolidation=zenoh.ConsolidationMode.NONE):
                if reply.ok is None:
                    continue
                try:
                    st = msgpack.unpackb(reply.ok.payload.to_bytes(), raw=False)
                except Exception:
                    continue
                if isinstance(st, dict):
                    self.answers.put((robot, reason, {str(reply.ok.key_expr).split("/")[-2]: st}))
        except Exception as exc:  # the session may close under us at shutdown
            self._log.debug("status query failed: %s", exc)


def main(argv=None) -> int:
    config, args = parse_args(argv)
    log = setup_logging("recorder")
    rec = Recorder(config.out, ", ".join(config.keys), args.robot, config.rotate_per_episode, config.name,
                   run_config(config.run_config))
    try:
        rec.open()
    except OSError as exc:
        print(f"error: cannot write recordings to {config.out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    log.info("recording %s into %s", ", ".join(config.keys), rec.file.path)
    try:
        session = open_session(args)
    except SystemExit:
        # The bus refused the start (e.g. --connect unreachable): leave no empty file behind.
        rec.close()
        for path in rec.files:
            os.remove(path)
        raise
    try:
        with session, \
                ServiceRuntime(node_for(config.keys), args.robot, session,
                               status_extra=rec.status) as rt:
            querier = StatusQuerier(session, log)
            querier.ask(args.robot, "start")
            rt.set_ready()
            run(rt, rec, querier, config.flush_interval)
            end = time.monotonic() + DRAIN_S
            while time.monotonic() < end:
                sample = rt.next_sample(0, after_stop=True)
                if sample is None:
                    break
                handle(rt, rec, querier, sample)
            querier.join()
            write_answers(rec, querier)
            left = rt.inbox.pending()
            if left:
                log.warning("stopped with %d samples still queued: not recorded", left)
            rec.close()
    except OSError as exc:
        log.error("cannot write %s: %s", rec.file.path if rec.file else config.out, exc)
        return 1
    log.info("wrote %d messages into %s", rec.written, ", ".join(rec.files))
    return 0


def handle(rt, rec: Recorder, querier: StatusQuerier, sample) -> None:
    start = rec.record(sample.key, sample.payload, sample.t_recv)
    rt.last_seq = rec.last_seq
    if start is not None:
        querier.ask(sample.key.split("/")[1], "episode")


def write_answers(rec: Recorder, querier: StatusQuerier) -> None:
    while not querier.answers.empty():
        rec.services(*querier.answers.get())


def run(rt, rec: Recorder, querier: StatusQuerier, flush_interval: float) -> None:
    next_flush = time.monotonic() + flush_interval
    while rt.running:
        sample = rt.next_sample(max(0.0, min(0.1, next_flush - time.monotonic())))
        if sample is not None:
            handle(rt, rec, querier, sample)
        write_answers(rec, querier)
        if time.monotonic() >= next_flush:
            rec.flush_if_dirty()
            next_flush = time.monotonic() + flush_interval
