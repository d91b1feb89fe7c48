"""The CLI's one error convention (docs/cli.md): what a command raises, and the exit status
wary/cli.py's main() turns it into, with one line `wary <command>: error: ...` on stderr.

    UsageError    2    the command line, or a file or place it names, cannot be used; nothing was done
    CommandError  1    the run failed
    Interrupted   130  SIGINT (Ctrl-C), 143 SIGTERM: the command stopped, kept what it had and says where

A command may still return its exit status itself; these exist so that none has to print
and count the same way on its own.
"""
from __future__ import annotations

import contextlib
import signal
import sys
import warnings


class CommandError(Exception):
    """A run that failed; the message is one line. Exit status 1."""
    exit_status = 1


class UsageError(CommandError):
    """Options, or what they name, that cannot be used, found before any work. Exit status 2."""
    exit_status = 2


def signal_exit_status(signum: int) -> int:
    """The shell's status for a process ended by `signum`: 130 for SIGINT, 143 for SIGTERM."""
    return 128 + signum


class Interrupted(Exception):
    """A command that stopped on a signal after closing its files: `kept` says what was kept
    and where (and, for a resumable command, how to go on)."""

    def __init__(self, signum: int, kept: str):
        super().__init__(kept)
        self.signum, self.kept = signum, kept

    @property
    def exit_status(self) -> int:
        return signal_exit_status(self.signum)

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread as Ctrl-C raises KeyboardInterrupt, so that every
    `except KeyboardInterrupt` and `finally` cleans up after either the same way."""


def signal_of(interrupt: KeyboardInterrupt) -> int:
    """The signal a KeyboardInterrupt stands for: SIGTERM for Terminated, else SIGINT."""
    return signal.SIGTERM if isinstance(interrupt, Terminated) else signal.SIGINT


@contextlib.contextmanager
def warnings_as_lines(prog: str):
    """Python warnings while a command runs (a cut recording's TruncatedRecordingWarning, a
    library's) shown as one line each, `PROG: warning: ...`, once, not as Python's file:line
    and a line of code. Yields the lines shown so far, for a command that words an error by
    whether its input warned. A cut recording warns every time it is read (a command reads
    it more than once), so that what it said is never lost to Python's once-per-place filter."""
    from common.recording import TruncatedRecordingWarning

    shown: list[str] = []

    def show(message, *_, **__) -> None:
        text = (str(message).strip().splitlines() or [""])[0]
        if text not in shown:
            shown.append(text)
            print(f"{prog}: warning: {text}", file=sys.stderr, flush=True)

    with warnings.catch_warnings():
        warnings.simplefilter("always", TruncatedRecordingWarning)
        warnings.showwarning = show
        yield shown
