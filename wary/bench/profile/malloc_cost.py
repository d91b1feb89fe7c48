"""What glibc's malloc defaults cost a batched pass: page faults and CPU per pass of the
policy's whole answer (Predictor.predict, T = 20, the shipped u) over a fleet's scans, in a
fresh process with glibc's defaults and in one with common.process.keep_freed_memory(), as
the policy service runs (docs/performance.md, "Memory churn"):

    .venv/bin/python -m wary.bench.profile.malloc_cost [--robots 8] [--rounds 40] [--estimator reference]
                                                    [--model models/seed-phase2.5.pt]

The default model is the one docs/performance.md measured this with: the pretrained driver's
larger novelty reference (its corpus's cells) allocates large buffers first, and glibc's
dynamic mmap threshold then rises above the pass's buffers, so its default arm faults far
less (0-90 page faults a pass against thousands).

The two kinds of process take turns (default, kept, default, kept), so a busy machine slows
both alike.
"""
from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

ARMS = ("default", "kept")
SEED_MODEL = Path(__file__).resolve().parents[3] / "models" / "seed-phase2.5.pt"
WARM_UP_PASSES = 5   # torch's first calls pick kernels and grow the heap: not counted


def one_arm(arm: str, robots: int, rounds: int, estimator: str, model: str) -> dict:
    """Page faults and CPU ms a pass, in this process, with glibc's defaults or kept memory."""
    if arm == "kept":
        from common.process import keep_freed_memory
        if not keep_freed_memory():
            raise SystemExit("error: this C library has no mallopt (it is not glibc): nothing to compare")
    import numpy as np
    import torch

    from common.robot import RANGE_MIN
    from navpolicy.inference import Predictor

    torch.set_num_threads(1)
    predictor = Predictor.load(model, estimator=estimator, seed=0)
    names = [f"tb3_{i}" for i in range(robots)]
    scans = np.random.default_rng(robots).uniform(0.2, 3.5, (robots, 360)).astype(np.float32)
    for _ in range(WARM_UP_PASSES):
        predictor.predict(scans, RANGE_MIN, names)
    faults0, cpu0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt, time.process_time()
    for _ in range(rounds):
        predictor.predict(scans, RANGE_MIN, names)
    faults1, cpu1 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt, time.process_time()
    return {"faults_per_pass": (faults1 - faults0) / rounds, "cpu_ms_per_pass": 1e3 * (cpu1 - cpu0) / rounds,
            "max_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--robots", type=int, default=8, help="scans a pass (default 8: one fleet chunk)")
    p.add_argument("--rounds", type=int, default=40, help="passes measured in each process (default 40)")
    p.add_argument("--estimator", default="reference", help="the policy's u (default reference, compose's)")
    p.add_argument("--model", default=str(SEED_MODEL), help="the model file (default the seed's one-world model)")
    p.add_argument("--arm", choices=ARMS, help=argparse.SUPPRESS)   # the child process's part
    args = p.parse_args()
    if args.arm:
        print(json.dumps(one_arm(args.arm, args.robots, args.rounds, args.estimator, args.model)))
        return
    for arm in ARMS * 2:
        child = subprocess.run([sys.executable, "-m", "wary.bench.profile.malloc_cost", "--arm", arm,
                                "--robots", str(args.robots), "--rounds", str(args.rounds),
                                "--estimator", args.estimator, "--model", args.model], capture_output=True, text=True, check=True)
        got = json.loads(child.stdout.strip().splitlines()[-1])
        print(f"{arm:8s} {args.robots} robots, {args.estimator}: {got['faults_per_pass']:.1f} page faults, "
              f"{got['cpu_ms_per_pass']:.1f} ms CPU a pass, max RSS {got['max_rss_mib']:.0f} MiB")


if __name__ == "__main__":
    main()
