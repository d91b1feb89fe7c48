"""The service runtime shared by every service.

It owns what the contract asks of every service besides its own job: the liveliness token
`nav/<robot>/alive/<service>`, the status queryable `nav/<robot>/<service>/status` with the
contract's counters, SIGTERM/SIGINT handling (stop the worker, close the session, exit 0
within 2 s), and the hand-off of samples from Zenoh's threads to the service's one worker.

Each service declares, at its top, the keys it reads and writes (a `Node`, as a dora-rs node
declares its inputs and outputs): for each input its message, queue size and overflow
policy. The runtime subscribes from that declaration, and its worker-side reads decode each
payload, count and reject the malformed ones (`rejected`), and hand the service only
decoded messages; its publishers encode and validate what the service sends.

Zenoh runs subscriber callbacks on its own threads. A callback here only appends the raw
payload to a bounded per-input queue (the Inbox) and returns; all decoding, maths and
publishing happen on the worker (the main thread). Each input chooses what happens when
its queue is full:

- `RING` (drop oldest): for control inputs. A command computed from an old scan is
  worse than none, so when the worker falls behind the oldest samples go (and are counted
  in `dropped`); the arbiter then stops the robot as `stale`.
- `FIFO` (block): for inputs where every sample matters (the recorder). The callback
  waits for room, which pushes back on Zenoh and, with a BLOCK publisher, on the sender.

Typical service:

    NODE = Node("safety", inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=16)},
                outputs={"risk": Output("nav/{robot}/risk", RISK)})

    with open_session(args) as session, ServiceRuntime(NODE, args.robot, session) as rt:
        risk = rt.publisher("risk")
        rt.set_ready()
        for sample in rt.samples():
            risk.put({"seq": sample.msg["seq"], ...})
"""
from __future__ import annotations

import collections
import itertools
import logging
import os
import queue
import signal
import sys
import threading
import time
from dataclasses import dataclass, field, replace
from typing import Callable, Iterator

import zenoh

from common import keys
from common.messages import Message, MessageError, pack_map
from common.process import handler_after_runtime

# A worker waiting for input wakes at least this often to notice a stop request.
_WAKE_S = 0.1
# An input's overflow policy: a ring drops its oldest sample, a FIFO blocks the producer.
RING, FIFO = "drop_oldest", "block"
# Requests a declared queryable holds before Zenoh's thread waits.
REQUEST_QUEUE = 16


@dataclass(frozen=True)
class Input:
    key: str                  # key expression; "{robot}" stands for the robot served
    message: Message | None   # what each payload must be; None: kept raw (the recorder)
    capacity: int
    overflow: str = RING


@dataclass(frozen=True)
class Output:
    key: str                  # "{robot}" stands for the robot served
    message: Message


@dataclass(frozen=True)
class Node:
    """What a service reads and writes. Queryables are request/reply keys beyond status."""
    service: str
    inputs: dict[str, Input] = field(default_factory=dict)
    outputs: dict[str, Output] = field(default_factory=dict)
    queryables: dict[str, str] = field(default_factory=dict)

    def only(self, *names: str) -> "Node":
        """The node reading only these of its inputs (an option picks among alternatives)."""
        unknown = set(names) - set(self.inputs)
        if unknown:
            raise KeyError(f"{self.service} declares no input {', '.join(sorted(unknown))}")
        return replace(self, inputs={n: self.inputs[n] for n in names})

    def with_key(self, name: str, key: str) -> "Node":
        """The node reading input `name` on another key expression (the recorder's --keys)."""
        return replace(self, inputs={**self.inputs, name: replace(self.inputs[name], key=key)})


def setup_logging(service: str) -> logging.Logger:
    logging.basicConfig(stream=sys.stderr, level=os.environ.get("NAV_LOG", "INFO").upper(),
                        format=f"%(asctime)s {service} %(levelname)s %(message)s", datefmt="%H:%M:%S")
    return logging.getLogger(service)


@dataclass
class Sample:
    input: str          # the input's name in the node's declaration
    key: str            # the key the sample arrived on
    payload: bytes
    t_recv: float       # time.monotonic() when Zenoh handed it over
    msg: dict | None = None   # the decoded message (None for an input declared raw)


class Inbox:
    """Bounded per-input queues filled by Zenoh callbacks, drained in arrival order by one worker."""

    def __init__(self, stop: threading.Event | None = None):
        self._stop = stop or threading.Event()   # set: get() returns None at once
        self._cond = threading.Condition()
        self._queues: dict[str, collections.deque] = {}
        self._capacity: dict[str, int] = {}
        self._overflow: dict[str, str] = {}
        self._order = itertools.count()
        self.dropped = 0
        self.closed = False

    def add_input(self, name: str, capacity: int, overflow: str) -> None:
        if overflow not in (RING, FIFO):
            raise ValueError(f"overflow must be {RING} or {FIFO}, not {overflow!r}")
        self._queues[name] = collections.deque()
        self._capacity[name] = capacity
        self._overflow[name] = overflow

    def put(self, name: str, key: str, payload: bytes) -> None:
        item = (next(self._order), Sample(name, key, payload, time.monotonic()))
        q, cap = self._queues[name], self._capacity[name]
        with self._cond:
            if len(q) >= cap:
                if self._overflow[name] == RING:
                    q.popleft()
                    self.dropped += 1
                else:
                    while len(q) >= cap and not self.closed:
                        self._cond.wait(_WAKE_S)
                    if self.closed:
                        return
            q.append(item)
            self._cond.notify_all()

    def get(self, timeout: float | None) -> Sample | None:
        """The oldest sample over all inputs, or None after `timeout` s, on stop or on close."""
        end = None if timeout is None else time.monotonic() + timeout
        with self._cond:
            while not self.closed and not self._stop.is_set():
                sample = self._pop_oldest()
                if sample is not None:
                    return sample
                left = _WAKE_S if end is None else min(_WAKE_S, end - time.monotonic())
                if left <= 0:
                    return None
                self._cond.wait(left)
            return None

    def get_nowait(self) -> Sample | None:
        """The oldest sample, even after a stop (for draining), or None when all are empty."""
        with self._cond:
            return self._pop_oldest()

    def _pop_oldest(self) -> Sample | None:
        heads = [q for q in self._queues.values() if q]
        if not heads:
            return None
        sample = min(heads, key=lambda d: d[0][0]).popleft()[1]
        self._cond.notify_all()   # room for a producer blocked on a full FIFO input
        return sample

    def pending(self) -> int:
        with self._cond:
            return sum(len(q) for q in self._queues.values())

    def close(self) -> None:
        with self._cond:
            self.closed = True
            self._cond.notify_all()


class Publisher:
    """A Zenoh publisher of one declared output: encodes (and so validates) each message and
    counts it in the service's `published`."""

    def __init__(self, runtime: "ServiceRuntime", key: str, message: Message):
        self.key, self.message = key, message
        self._rt = runtime
        self._pub = runtime.session.declare_publisher(
            key, congestion_control=zenoh.CongestionControl.BLOCK, express=True)

    def put(self, msg: dict) -> None:
        payload = self.message.encode(msg)
        # Counted first, so a status query racing the subscriber never sees it missing.
        self._rt.published += 1
        self._pub.put(payload)


# Robots a --fleet service serves at most: a sample on the key of one robot more is rejected,
# so that a flood of made-up robot names cannot grow its per-robot state without bound.
FLEET_ROBOTS = 1024

# Seconds after SIGTERM/SIGINT after which a service that has not exited is ended.
FORCED_EXIT_S = 3.0


class RobotPublishers:
    """A --fleet service's publishers of one output, one per robot, each made on first use:
    `pubs.for_key(sample.key)` is the publisher of the robot that sample came from."""

    def __init__(self, runtime: "ServiceRuntime", output: str):
        self._rt, self._output = runtime, output
        self.by_robot: dict[str, Publisher] = {}

    def for_key(self, key: str) -> Publisher:
        return self.for_robot(keys.robot_of(key))

    def for_robot(self, robot: str) -> Publisher:
        if robot not in self.by_robot:
            self.by_robot[robot] = self._rt.publisher(self._output, robot)
        return self.by_robot[robot]


def _forced_exit(service: str) -> None:
    os.write(2, f"{service}: still running {FORCED_EXIT_S:g} s after the stop signal; exiting now\n".encode())
    os._exit(1)


class ServiceRuntime:
    def __init__(self, node: Node, robot: str, session: zenoh.Session,
                 status_extra: Callable[[], dict] | None = None):
        self.node, self.service, self.robot, self.session = node, node.service, robot, session
        self.log = setup_logging(self.service)
        self.status_extra = status_extra
        self.stop_requested = threading.Event()
        self.inbox = Inbox(self.stop_requested)
        self.ready = False
        self.received = self.published = self.rejected = 0
        self.last_seq: int | None = None
        self._subscribers: list = []
        self._served: list[tuple] = []   # (queryable, its request thread)
        self._old_handlers: dict = {}
        self._token = None
        self._robots: set[str] = set()    # the robots admitted (admit)
        self._last_reject_log = 0.0
        self._rejects_unlogged = 0
        # Zenoh's callback only queues the query; the status thread replies. It waits on a
        # Python queue, not inside Zenoh (a thread inside Zenoh at exit can abort the
        # process) and not by polling (100 wake-ups a second in every service cost CPU).
        self._queries: queue.SimpleQueue = queue.SimpleQueue()
        self._queryable = session.declare_queryable(keys.status(robot, self.service), self._queries.put)
        self._status_done = threading.Event()
        self._status_thread = threading.Thread(target=self._serve_status, name="status", daemon=True)
        self._status_thread.start()
        for name, spec in node.inputs.items():
            self._subscribe(name, spec)

    # -- lifecycle ---------------------------------------------------------------------
    def __enter__(self) -> "ServiceRuntime":
        self._old_handlers = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
        return self

    def __exit__(self, *exc) -> None:
        for sig, handler in self._old_handlers.items():
            signal.signal(sig, handler_after_runtime(handler))
        self.inbox.close()
        if self._token is not None:
            self._token.undeclare()
        for sub in self._subscribers:
            sub.undeclare()
        for queryable, thread in self._served:
            queryable.undeclare()
            thread.join(1.0)
        self._status_done.set()
        self._queries.put(None)   # wakes the status thread
        self._status_thread.join(1.0)
        self._queryable.undeclare()
        while True:   # queries that came during shutdown: finalised unanswered
            try:
                query = self._queries.get_nowait()
            except queue.Empty:
                break
            if query is not None:
                query.drop()

    def _on_signal(self, signum, frame) -> None:
        # Only a flag: the worker sees it within _WAKE_S, and what is still queued stays
        # there for a service that drains before it exits (the recorder).
        if signum is not None and not self.stop_requested.is_set():
            # The contract gives a service 2 s to exit. One whose session cannot close (its
            # router or launcher is gone) must not outlive the stack: it exits anyway.
            timer = threading.Timer(FORCED_EXIT_S, _forced_exit, args=(self.service,))
            timer.daemon = True
            timer.start()
        self.stop_requested.set()

    @property
    def running(self) -> bool:
        return not self.stop_requested.is_set()

    def stop(self) -> None:
        self._on_signal(None, None)

    def set_ready(self) -> None:
        """Declare the liveliness token: the service now processes input."""
        self.ready = True
        self._token = self.session.liveliness().declare_token(keys.alive(self.robot, self.service))
        self.log.info("ready (robot %s)", self.robot)

    # -- inputs and outputs ------------------------------------------------------------
    def key(self, template: str, robot: str | None = None) -> str:
        # Not str.format: a recorder's --keys may hold braces of its own.
        return template.replace("{robot}", robot or self.robot)

    def _subscribe(self, name: str, spec: Input) -> None:
        self.inbox.add_input(name, spec.capacity, spec.overflow)
        inbox = self.inbox

        def on_sample(sample: zenoh.Sample) -> None:
            inbox.put(name, str(sample.key_expr), sample.payload.to_bytes())

        self._subscribers.append(self.session.declare_subscriber(self.key(spec.key), on_sample))

    def publisher(self, output: str, robot: str | None = None) -> Publisher:
        """A publisher of the declared output, on `robot`'s key (default the robot served)."""
        spec = self.node.outputs[output]
        return Publisher(self, self.key(spec.key, robot), spec.message)

    def samples(self, timeout: float | None = None) -> Iterator[Sample | None]:
        """Decoded samples in arrival order until a stop; with a timeout, None when none
        came in time."""
        while self.running:
            sample = self.next_sample(timeout)
            if sample is not None:
                yield sample
            elif timeout is not None and self.running:
                yield None

    def next_sample(self, timeout: float | None, after_stop: bool = False) -> Sample | None:
        """The next decoded sample within `timeout` s (None: until a stop); malformed ones
        on the way are rejected. `after_stop` lets a draining service read on."""
        end = None if timeout is None else time.monotonic() + timeout
        while True:
            if after_stop:
                sample = self.inbox.get_nowait()
            else:
                sample = self.inbox.get(None if end is None else max(0.0, end - time.monotonic()))
            if sample is None:
                return None
            self.received += 1
            message = self.node.inputs[sample.input].message
            if message is None:
                return sample
            try:
                sample.msg = message.decode(sample.payload, sample.key)
            except MessageError as exc:
                self.reject(exc)
                continue
            return sample

    def serve(self, queryable: str, answer: Callable[[bytes], dict]) -> None:
        """Answer the declared queryable on a thread of its own: `answer(payload)` gives the
        reply's map, or raises ValueError, which is rejected and replied as {"error": ...}.
        A request is counted in `received` whatever becomes of it."""
        key = self.key(self.node.queryables[queryable])
        handle = self.session.declare_queryable(key, zenoh.handlers.FifoChannel(REQUEST_QUEUE))

        def serve_requests() -> None:
            try:
                for query in handle.handler:
                    try:
                        self.received += 1
                        payload = query.payload.to_bytes() if query.payload is not None else b""
                        try:
                            reply = answer(payload)
                        except ValueError as exc:
                            self.reject(f"{key}: {exc}")
                            query.reply_err(pack_map({"error": str(exc)}))
                        else:
                            query.reply(key, pack_map(reply))
                    except Exception as exc:   # a reply that fails must not end the thread
                        self.log.warning("request on %s failed: %s", key, exc)
                    finally:
                        query.drop()
            except Exception:
                pass   # the queryable or the session closed: the service is stopping

        thread = threading.Thread(target=serve_requests, name=f"requests-{queryable}", daemon=True)
        self._served.append((handle, thread))
        thread.start()

    def admit(self, key: str) -> str | None:
        """The robot a sample's key belongs to, or None (the sample rejected) when it would be
        robot FLEET_ROBOTS + 1 of this service."""
        robot = keys.robot_of(key)
        if robot not in self._robots:
            if len(self._robots) >= FLEET_ROBOTS:
                self.reject(f"{key}: this service already serves {FLEET_ROBOTS} robots, the most it takes")
                return None
            self._robots.add(robot)
        return robot

    def reject(self, error: MessageError | str) -> None:
        """Count a payload that broke the contract; log it, at most once a second."""
        self.rejected += 1
        now = time.monotonic()
        if now - self._last_reject_log >= 1.0:
            more = f" (and {self._rejects_unlogged} more since the last report)" if self._rejects_unlogged else ""
            self.log.warning("rejected %s%s", error, more)
            self._last_reject_log, self._rejects_unlogged = now, 0
        else:
            self._rejects_unlogged += 1

    # -- status ------------------------------------------------------------------------
    def status(self) -> dict:
        st = {"service": self.service, "ready": self.ready, "received": self.received,
              "published": self.published, "rejected": self.rejected, "last_seq": self.last_seq,
              "dropped": self.inbox.dropped, "pending": self.inbox.pending(), "pid": os.getpid(),
              # What it publishes, so that a tool joining the bus can name each key's publisher.
              "publishes": sorted(self.key(o.key) for o in self.node.outputs.values())}
        if self.status_extra is not None:
            st.update(self.status_extra())
        return st

    def _serve_status(self) -> None:
        key = keys.status(self.robot, self.service)
        while True:
            query = self._queries.get()
            if query is None or self._status_done.is_set():
                if query is not None:
                    query.drop()
                return
            try:
                query.reply(key, pack_map(self.status()))
            except Exception as exc:  # a status reply must never take the service down
                self.log.warning("status reply failed: %s", exc)
            finally:
                query.drop()   # finalises the query now, so the asker's get returns at once
