"""CPU time of every service per lockstep tick, and the ticks per second, for one
`wary up --lockstep` run (docs/performance.md, "Lockstep"). Extra arguments go to wary up:

    .venv/bin/python -m wary.bench.profile.lockstep_cpu 200                      # whole stack, 200 sim s
    .venv/bin/python -m wary.bench.profile.lockstep_cpu 200 --only sim,policy,safety,arbiter

CPU times come from /proc, from the sim's first line of output to its exit, so start-up
imports are not counted. `wary bench` records the same per-service figure (cpu_ms_per_tick).
"""
from __future__ import annotations

import os
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

from wary.compose import ROOT
from wary.stack.processes import process_cpu_seconds

RATE = 5.0   # control periods per simulated second (compose's default)


def _parent(pid: str) -> str | None:
    try:   # /proc/PID/stat: "pid (comm) state ppid ...", comm may hold spaces
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1]
    except (OSError, IndexError):
        return None


def _descends(pid: str, ancestor: int) -> bool:
    while pid not in (None, "0", "1"):
        if pid == str(ancestor):
            return True
        pid = _parent(pid)
    return False


def service_cpu(stack: int) -> dict[str, float]:
    """CPU seconds so far of every `python -m services.NAME` process the stack (the wary up
    process `stack`) started, by NAME: another stack's on the same machine is not this one's."""
    out = {}
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_text().split("\0")
        except OSError:
            continue
        name = next((m.group(1) for c in cmd if (m := re.match(r"services\.(\w+)$", c))), None)
        if name and _descends(pid, stack) and (seconds := process_cpu_seconds(int(pid))) is not None:
            out[name] = seconds
    return out


def main(seconds: str, *up_args: str) -> None:
    proc = subprocess.Popen([str(ROOT / ".venv/bin/wary"), "up", "--lockstep", "--duration", seconds, *up_args],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True).start()
    start = last = None
    while proc.poll() is None:
        now = service_cpu(proc.pid)
        if start is None and any(line.startswith("sim ") and "ready" in line for line in lines):
            start = (time.monotonic(), now)
        if start is not None and "sim" in now:
            last = (time.monotonic(), now)
        elif start is not None and last is not None:
            break
        time.sleep(0.05)
    proc.wait()
    if start is None or last is None:
        raise SystemExit("the sim never became ready:\n" + "".join(lines[-20:]))
    wall, ticks = last[0] - start[0], float(seconds) * RATE
    print(f"{float(seconds) / wall:.1f}x real time, {ticks / wall:.0f} ticks/s, {1e3 * wall / ticks:.2f} ms a tick")
    total = 0.0
    for name in sorted(last[1]):
        used = last[1][name] - start[1].get(name, 0.0)
        total += used
        print(f"  {name:9s} {1e3 * used / ticks:6.2f} ms CPU a tick")
    print(f"  {'all':9s} {1e3 * total / ticks:6.2f} ms CPU a tick")


if __name__ == "__main__":
    main(*(sys.argv[1:] or ["200"]))
