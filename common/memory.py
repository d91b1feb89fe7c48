"""glibc's malloc told to keep the memory a batched pass frees, instead of handing it back.

A T = 20 pass over a batch of scans allocates activations of several MiB and frees them
at the end of the pass. glibc serves an allocation above its mmap threshold (128 KiB at
start, raised dynamically up to 32 MiB) with a fresh mmap, and returns freed memory at the
top of the heap to the kernel once more than the trim threshold (128 KiB) is free: so every
pass maps its buffers again and touches each new page once, a minor page fault per 4 KiB.
Measured on this project's machine (AMD EPYC, 2 cores, under load; `wary bench` reports it):
2,229 page faults and 23 ms of CPU per 8-robot pass with glibc's defaults, 4 faults and 11 ms
with the thresholds below (`python -m wary.bench.profile.malloc_cost` reruns it).

The price is memory: a process keeps up to TRIM_THRESHOLD of freed heap mapped (its peak
stays its RSS), which is what a service that runs the same pass five times a second wants.
"""
from __future__ import annotations

import ctypes
import ctypes.util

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
