"""What machine a measurement ran on, recorded beside every benchmark, study and stress run."""
from __future__ import annotations

import os
import platform
import subprocess


def machine() -> dict:
    """CPU model, cores, threads per core, platform, Python and the load average at the start
    (other work on the machine skews every timing)."""
    try:
        lscpu = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=10).stdout
    except (OSError, subprocess.SubprocessError):
        lscpu = ""
    fields = dict(line.split(":", 1) for line in lscpu.splitlines() if ":" in line)
    return {"cpu": fields.get("Model name", "").strip() or platform.processor() or platform.machine(),
            "cores": os.cpu_count(), "threads_per_core": fields.get("Thread(s) per core", "").strip() or None,
            "platform": platform.platform(), "python": platform.python_version(),
            "load_at_start": [round(x, 2) for x in os.getloadavg()]}


def describe(m: dict) -> str:
    """One line for a report: `<cpu>, <n> cores`."""
    return f"{m['cpu']}, {m['cores']} cores"
