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

from navpolicy.mc_dropout import mask_rng, mc_forward, mc_forward_batch
from navpolicy.modelfile import DEFAULT_MODEL, load_model
from navpolicy.network import summarize
from navpolicy.preprocess import preprocess


def main() -> None:
    net = load_model(str(DEFAULT_MODEL)).net
    rng, masks = np.random.default_rng(0), mask_rng(0)
    scans = torch.from_numpy(preprocess(rng.uniform(0.12, 3.5, (50, 360)), 0.12, net.prep))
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
            mc_forward(net, scans[i % 50], 20, masks)
            times.append(time.perf_counter() - t0)
        print(f"one scan, {setting:4s}: p50 {1e3 * np.median(times):.3f} ms, min {1e3 * min(times):.3f} ms")
    for threads in (1, 2):
        torch.set_num_threads(threads)
        for _ in range(10):
            summarize(mc_forward_batch(net, scans, 20, masks))
        times = []
        for _ in range(30):
            t0 = time.perf_counter()
            summarize(mc_forward_batch(net, scans, 20, masks))
            times.append(time.perf_counter() - t0)
        print(f"50 robots, {threads} thread(s): p50 {1e3 * np.median(times):.1f} ms")


if __name__ == "__main__":
    main()
