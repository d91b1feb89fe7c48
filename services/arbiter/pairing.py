"""Pairs each scan with its policy and risk by seq, under a wall-clock deadline. Pure, no Zenoh.

A scan opens a tick that closes when both inputs for its seq are there (at once, no waiting
for the deadline) or when the deadline passes (then with whatever is missing as None).
Inputs may come before their scan: they wait in a bounded buffer per input. Every store is
bounded, so a flood of any input cannot grow memory:

- early inputs beyond `early_capacity` per input are evicted oldest first (`dropped_seqs`);
- open ticks beyond `tick_capacity` are closed at once, oldest first, as stale;
- inputs for a seq already closed are dropped (`late`); closed seqs are remembered for the
  last `closed_memory` ticks only. The newest `early_capacity` of them are held back for one
  case: a restarted sim's seq 0 whose policy and risk beat both its episode start and its scan
  to the arbiter (each comes over its own link). The first scan of a restart takes such an
  input only if no scan came between them, so an old episode's late answer never becomes a
  new scan's command.

Times are `time.monotonic()` seconds supplied by the caller, so tests need no clock.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field


@dataclass
class Tick:
    seq: int
    stamp: float
    deadline: float
    policy: dict | None = None
    risk: dict | None = None
    scan: dict | None = None     # the decoded scan itself, for the shield
    # Simulated seconds since the previous scan when that one was seq - 1: a command holds
    # until the next scan's, so the shield must assume at least this much latency.
    period: float | None = None

    @property
    def complete(self) -> bool:
        return self.policy is not None and self.risk is not None


@dataclass
class Pairing:
    deadline_s: float
    early_capacity: int = 32
    tick_capacity: int = 32
    closed_memory: int = 256
    dropped_seqs: int = 0
    late: int = 0
    duplicate_scans: int = 0
    _open: "OrderedDict[int, Tick]" = field(default_factory=OrderedDict)
    _early: dict = field(default_factory=lambda: {"policy": OrderedDict(), "risk": OrderedDict()})
    _closed: "OrderedDict[int, None]" = field(default_factory=OrderedDict)
    # Inputs for closed seqs: (msg, scans seen when it came), for a restart's first scan.
    _held: dict = field(default_factory=lambda: {"policy": OrderedDict(), "risk": OrderedDict()})
    _scans: int = 0
    _restarted: bool = False
    _last_scan: int | None = None
    _last_stamp: float = 0.0

    @property
    def open_ticks(self) -> int:
        return len(self._open)

    @property
    def early_inputs(self) -> int:
        return sum(len(buf) for buf in self._early.values())

    def next_deadline(self) -> float | None:
        # Ticks open in scan order and all share one deadline length, so the first is earliest.
        return next(iter(self._open.values())).deadline if self._open else None

    def scan(self, seq: int, stamp: float, t: float, scan: dict | None = None) -> list[Tick]:
        """A scan arrived at time t: open its tick; returns the ticks this closes."""
        if seq in self._open:
            self.duplicate_scans += 1
            return []
        # Seqs going back mean a restarted sim, even when its episode start never reached
        # us (it can beat the new sim's link to this process): the tick it will cost at most
        # is the one whose inputs came before this scan, and that one fails safe, as stale.
        if self._last_scan is not None and seq < self._last_scan:
            self.new_episode()
        period = stamp - self._last_stamp if self._last_scan == seq - 1 else None
        self._last_scan, self._last_stamp = seq, stamp
        # A closed seq that comes again is a new scan (a restarted sim counts from 0 again).
        self._closed.pop(seq, None)
        tick = Tick(seq, stamp, t + self.deadline_s, self._early_input("policy", seq),
                    self._early_input("risk", seq), scan, period)
        self._scans += 1
        self._restarted = False
        for buf in self._held.values():
            buf.pop(seq, None)
        if tick.complete:
            self._remember(seq)
            return [tick]
        closed = []
        if len(self._open) >= self.tick_capacity:
            closed.append(self._close(next(iter(self._open))))
        self._open[seq] = tick
        return closed

    def policy(self, msg: dict) -> list[Tick]:
        return self._input("policy", msg)

    def risk(self, msg: dict) -> list[Tick]:
        return self._input("risk", msg)

    def expire(self, now: float) -> list[Tick]:
        """Close, incomplete, every tick whose deadline is at or before `now`."""
        closed = []
        while self._open:
            seq, tick = next(iter(self._open.items()))
            if tick.deadline > now:
                break
            closed.append(self._close(seq))
        return closed

    def _input(self, name: str, msg: dict) -> list[Tick]:
        seq = msg["seq"]
        tick = self._open.get(seq)
        if tick is not None:
            setattr(tick, name, msg)
            return [self._close(seq)] if tick.complete else []
        if seq in self._closed:
            self.late += 1
            held = self._held[name]
            held.pop(seq, None)
            held[seq] = (msg, self._scans)
            if len(held) > self.early_capacity:
                held.popitem(last=False)
            return []
        buf = self._early[name]
        buf.pop(seq, None)
        buf[seq] = msg
        if len(buf) > self.early_capacity:
            buf.popitem(last=False)
            self.dropped_seqs += 1
        return []

    def new_episode(self) -> None:
        """A sim (re)started: its seqs count from 0 again, so closed seqs mean nothing now.
        Without this, a policy or risk that beats its scan to the arbiter would be taken
        for a late answer to the previous episode's tick of the same seq."""
        self._closed.clear()
        self._restarted = True

    def _early_input(self, name: str, seq: int) -> dict | None:
        """The input kept for a scan of `seq` now arriving: an early one, or, for a restart's
        first scan, one taken for late that came after the last scan (it was this one's)."""
        msg = self._early[name].pop(seq, None)
        if msg is None and self._restarted:
            held, scans = self._held[name].pop(seq, (None, None))
            if scans == self._scans:
                self.late -= 1
                return held
        return msg

    def _close(self, seq: int) -> Tick:
        self._remember(seq)
        return self._open.pop(seq)

    def _remember(self, seq: int) -> None:
        self._closed[seq] = None
        if len(self._closed) > self.closed_memory:
            self._closed.popitem(last=False)
