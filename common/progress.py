"""Progress on long work, as a person at a terminal and a log file each want it.

- `LiveLine`: one status line. On a terminal it is rewritten in place, and other output
  (`print`) goes above it without tearing it; elsewhere (a pipe, a log) it is written as a
  plain line at most every `every_s` seconds, so logs stay readable.
- `Progress`: a count of `total` steps on a LiveLine: a bar, the count, elapsed time and an
  ETA on a terminal; the same without the bar, now and then, elsewhere; always the last step.
  Everything long uses it: collect, dagger, soak, replay, stress, campaign, bench, reproduce.
  `ticking()` redraws it every second between steps, for work whose steps are minutes apart.
"""
from __future__ import annotations

import contextlib
import shutil
import sys
import threading
import time

CLEAR_LINE = "\r\x1b[K"
BAR = 24
ETA_FROM = 0.01   # share of the (fresh) work done before an ETA is shown


class LiveLine:
    def __init__(self, stream=None, every_s: float = 5.0, clock=time.monotonic):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self.every_s, self.clock = every_s, clock
        self._text = ""
        self._last = -float("inf")
        self._lock = threading.Lock()

    @staticmethod
    def width() -> int:
        """Characters a status line may take on this terminal (the last column left free)."""
        return shutil.get_terminal_size((100, 24)).columns - 1

    def show(self, text: str, force: bool = False) -> None:
        """The status is now `text` (written now on a terminal; elsewhere when due or forced)."""
        with self._lock:
            if self.tty:
                self._text = text[:self.width()]
                self.stream.write(CLEAR_LINE + self._text)
            elif force or self.clock() - self._last >= self.every_s:
                self._last = self.clock()
                self.stream.write(text + "\n")
            self.stream.flush()

    def print(self, line: str, stream=None) -> None:
        """A line of other output; on a terminal above the status line, which is redrawn."""
        out = stream or self.stream
        with self._lock:
            if self.tty and self._text:
                self.stream.write(CLEAR_LINE)
                self.stream.flush()
            out.write(line + "\n")
            out.flush()
            if self.tty and self._text:
                self.stream.write(self._text)
                self.stream.flush()

    def close(self) -> None:
        """End the status line: the terminal's cursor goes to a fresh line."""
        with self._lock:
            if self.tty and self._text:
                self.stream.write("\n")
                self.stream.flush()
            self._text = ""


def _seconds(s: float) -> str:
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class Progress:
    """`total` steps of `what` (e.g. "replay", "runs"), shown on a LiveLine."""

    def __init__(self, what: str, total: float, unit: str = "", stream=None, every_s: float = 5.0,
                 already: float = 0, counted: bool = True, clock=time.monotonic):
        # `already`: steps done by an earlier start (a resumed campaign's journaled runs), left
        # out of the ETA so that they do not make the rest look fast. `counted=False`: the
        # steps are an estimate (the bench's seconds), shown as a percentage only. `clock`:
        # seconds, for the elapsed time and the ETA (a test gives its own).
        self.what, self.total, self.unit, self.done, self.already = what, max(0, total), unit, already, already
        self.counted, self.note = counted, ""
        self.clock = clock
        self.line = LiveLine(stream, every_s, clock)
        self._t0 = clock()
        self._drawn = -float("inf")

    def elapsed(self) -> float:
        return self.clock() - self._t0

    def text(self, note: str = "") -> str:
        elapsed = self.elapsed()
        fresh = self.done - self.already
        # Extrapolated from less than 1% of the work, an ETA is noise (the bench's first
        # microseconds of a section gave "ETA 29:36:43"): none until then.
        eta = elapsed / fresh * (self.total - self.done) if fresh >= ETA_FROM * (self.total - self.already) > 0 else None
        count = f"{self.done:.0f}/{self.total:.0f}" + (f" {self.unit}" if self.unit else "")
        pct = 100 * self.done / self.total if self.total else 100.0
        body = (f"{self.what}: {count + ' (' if self.counted else ''}{pct:.0f}%{')' if self.counted else ''}, "
                f"{_seconds(elapsed)} elapsed, "
                f"ETA {_seconds(eta) if eta is not None else '?'}" + (f"  {note}" if note else ""))
        if not self.line.tty:
            return body
        # The bar gives way before the words: on an 80-column terminal the ETA still shows.
        bar = max(4, min(BAR, self.line.width() - len(body) - 3))
        filled = int(bar * self.done / self.total) if self.total else bar
        return f"[{'#' * filled}{'.' * (bar - filled)}] {body}"

    def step(self, n: int = 1, note: str = "") -> None:
        self.update(self.done + n, note)

    def update(self, done: float, note: str = "") -> None:
        """`done` of the total steps are done (a count, or e.g. simulated seconds)."""
        self.done, self.note = min(done, self.total), note
        last = self.done >= self.total
        # On a terminal at most ten redraws a second: a fast loop must not spend its time drawing.
        if self.line.tty and not last and self.clock() - self._drawn < 0.1:
            return
        self._drawn = self.clock()
        self.line.show(self.text(note), force=last)
        if last:
            self.line.close()

    @contextlib.contextmanager
    def ticking(self, done_now=None, every_s: float = 1.0):
        """Redraw every `every_s` seconds until the block ends (the elapsed time and ETA move
        between steps); `done_now()`, if given, says how far the work is at each redraw."""
        stop = threading.Event()

        def tick() -> None:
            while not stop.wait(every_s):
                if self.done < self.total:
                    self.update(done_now() if done_now is not None else self.done, self.note)

        thread = threading.Thread(target=tick, name="progress-ticker", daemon=True)
        thread.start()
        try:
            yield self
        finally:
            stop.set()
            thread.join()

    def print(self, line: str) -> None:
        """A line of the command's own output (on stdout), above the bar."""
        self.line.print(line, sys.stdout)

    def close(self) -> None:
        self.line.close()
