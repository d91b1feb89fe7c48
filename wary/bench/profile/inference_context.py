"""The shipped model's MC-dropout pass (T = 20) in three settings, and a 50-robot fleet pass
per thread count (docs/performance.md, "Lockstep" and "Fleet"):

    .venv/bin/python -m wary.bench.profile.inference_context

hot: back to back; cold: 16 MB of other memory touched between passes; idle: 5 ms asleep
between passes, as the policy waits between lockstep ticks.
"""
from __future__ import annotations

import time

import numpy as np
import torch

from navpolicy.inference import Predictor
from navpolicy.network import summarize


def main() -> None:
    predictor = Predictor.load(seed=0)      # the policy's passes: masks from mask_rng(0)
    rng = np.random.default_rng(0)
    scans = predictor.prepare(rng.uniform(0.12, 3.5, (50, 360)), 0.12)
    other = np.ones(16 * 2**20 // 8)
    torch.set_num_threads(1)
    for setting in ("hot", "cold", "idle"):
        times = []
        for i in range(600):
            if setting == "cold":
                other += 1.0
            elif setting == "idle":
                time.sleep(0.005)
            t0 = time.perf_counter()
            predictor.passes(scans[i % 50:i % 50 + 1])
            times.append(time.perf_counter() - t0)
        print(f"one scan, {setting:4s}: p50 {1e3 * np.median(times):.3f} ms, min {1e3 * min(times):.3f} ms")
    for threads in (1, 2):
        torch.set_num_threads(threads)
        for _ in range(10):
            summarize(predictor.passes(scans))
        times = []
        for _ in range(30):
            t0 = time.perf_counter()
            summarize(predictor.passes(scans))
            times.append(time.perf_counter() - t0)
        print(f"50 robots, {threads} thread(s): p50 {1e3 * np.median(times):.1f} ms")


if __name__ == "__main__":
    main()
