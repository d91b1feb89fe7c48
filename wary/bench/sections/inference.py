"""1 inference: MC dropout T=20 on one core, the service's batched pass vs 20 plain passes."""
from __future__ import annotations

import time

import numpy as np

from wary.bench.harness import Bench
from wary.bench.plan import BEAMS
from wary.bench.stats import stats, value


def measure(bench: Bench) -> dict:
    plan, progress = bench.plan, bench.progress
    import torch

    from navpolicy.inference import Predictor
    from navpolicy.mc_dropout import mc_forward_plain
    from navpolicy.network import deterministic_forward

    torch.set_num_threads(1)
    predictor = Predictor.load(seed=0)     # the shipped model; its MC passes are the policy's
    net = predictor.model.net
    rng = np.random.default_rng(0)
    scans = [predictor.prepare(rng.uniform(0.12, 3.5, (1, BEAMS)), 0.12) for _ in range(16)]
    paths = {"mc_t20_ms": lambda x: predictor.passes(x), "naive_t20_ms": lambda x: mc_forward_plain(net, x, 20),
             "one_pass_ms": lambda x: deterministic_forward(net, x)}
    times = {k: [] for k in paths}
    for x in scans:   # warm-up: first calls allocate and pick kernels
        for f in paths.values():
            f(x)
    for i in range(plan.inference_rounds):
        x = scans[i % len(scans)]
        for name, f in paths.items():   # interleaved, same input: drift hits all three alike
            t0 = time.perf_counter()
            f(x)
            times[name].append((time.perf_counter() - t0) * 1e3)
        if i % 200 == 0:
            progress.step(f"{i}/{plan.inference_rounds} rounds")
    figures = {k: stats(v, "ms") for k, v in times.items()}
    figures["speedup"] = value(figures["naive_t20_ms"]["median"] / figures["mc_t20_ms"]["median"], "x",
                               note="median naive loop / median batched pass")
    return figures
