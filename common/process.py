"""How a wary process starts and ends: two things the interpreter's defaults get wrong for it.

keep_freed_memory: glibc's malloc told to keep the memory a batched pass frees, instead of
handing it back.

A T = 20 pass over a batch of scans allocates activations of several MiB and frees them
at the end of the pass. glibc serves an allocation above its mmap threshold (128 KiB at
start, raised dynamically up to 32 MiB) with a fresh mmap, and returns freed memory at the
top of the heap to the kernel once more than the trim threshold (128 KiB) is free: so every
pass maps its buffers again and touches each new page once, a minor page fault per 4 KiB.
Measured on this project's machine (AMD EPYC, 2 cores, under load; `wary bench` reports it):
2,238-2,543 page faults and 19-23 ms of CPU per 8-robot pass with glibc's defaults, 0.1 faults
and 12 ms with the thresholds below (docs/performance.md, "Memory churn";
`python -m wary.bench.profile.malloc_cost` reruns it).

The price is memory: a process keeps up to TRIM_THRESHOLD of freed heap mapped (its peak
stays its RSS), which is what a service that runs the same pass five times a second wants.

exit_without_teardown: the end of a program whose work is done, without the second that
torch's teardown takes.
"""
from __future__ import annotations

import atexit
import ctypes
import ctypes.util
import logging
import os
import signal
import sys
import threading

# mallopt's parameter numbers (glibc's malloc.h).
M_TRIM_THRESHOLD = -1
M_MMAP_THRESHOLD = -3
# Allocations up to 32 MiB (glibc's largest mmap threshold on 64-bit) come from the heap...
MMAP_THRESHOLD = 32 << 20
# ... and up to 256 MiB of freed heap stays mapped for the next pass.
TRIM_THRESHOLD = 256 << 20


def keep_freed_memory() -> bool:
    """Set this process's malloc thresholds (above); False where the C library is not glibc
    (musl, macOS), which is left as it is."""
    name = ctypes.util.find_library("c")
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError, TypeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))


def exit_on_stop_until_ready() -> None:
    """Until a service's runtime takes SIGTERM and SIGINT over, either one ends the process at
    once with the contract's status 0 and no output: nothing is open yet (no session, no file)
    that such an exit could lose. Without it a service stopped in its first seconds (a stack
    whose run ended first; torch's import alone takes 2-4 s on a busy machine) died of the
    signal (status -15) or printed a KeyboardInterrupt traceback (-2), and `wary up` counted
    the run failed. Called before the service's own imports."""
    stops = (signal.SIGTERM, signal.SIGINT)
    # Both in at once as the world sees it: a stop sent between the two installs stays pending
    # (blocked) until the second is in, instead of meeting what the process inherited (a
    # pytest-xdist worker's children ignore SIGINT; a shell's child would print a traceback).
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, stops)
    try:
        for sig in stops:
            signal.signal(sig, _stop_before_ready)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)


def _stop_before_ready(signum, frame) -> None:
    os._exit(0)


def handler_after_runtime(handler):
    """The handler a service's runtime restores when it ends: the one it found, but never the
    start-up one, as the process now has files to finish (a second signal then ends it as
    the signal would)."""
    return signal.SIG_DFL if handler is _stop_before_ready else handler


def exit_without_teardown(status: int | None = 0) -> None:
    """End a program whose main has returned, its sessions closed and its files written, as
    the interpreter would (wait for its non-daemon threads, run the atexit handlers, flush)
    but without the interpreter's teardown. With torch loaded that teardown (its libraries'
    static destructors) took 1.1-1.2 s after the last atexit handler (AMD EPYC, 2 cores,
    load 4; 0.01 s without torch), and a policy's exit 2.2 s under load 8: more than the
    contract's 2 s from SIGTERM to exit, for a service whose own shutdown took 40 ms."""
    for thread in threading.enumerate():
        if thread is not threading.main_thread() and not thread.daemon:
            thread.join()
    atexit._run_exitfuncs()
    logging.shutdown()
    if isinstance(status, str):   # what sys.exit("message") does
        sys.stderr.write(status + "\n")
        status = 1
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # its reader is gone (a launcher killed), or it is closed
            pass
    os._exit(status or 0)
