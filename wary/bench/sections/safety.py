"""The shield's cost per scan (its sweep on real scans of turtlebot3_world, where points are
near) and the policy's whole per-scan cost with each uncertainty estimator: mc (the seed's),
combined (the stack's before issue 26) and reference (compose.yaml's now), and what the
reference costs a scan over combined, paired round by round (`reference_over_combined_ms`;
issue 26 allows 1.5 ms)."""
from __future__ import annotations

import time

from wary.bench.harness import Bench
from wary.bench.stats import stats


def measure(bench: Bench) -> dict:
    plan, progress = bench.plan, bench.progress
    import torch

    from common.robot import RANGE_MIN
    from navpolicy.inference import Predictor
    from navsim.core import ANGLE_INCREMENT, ANGLE_MIN
    from services.arbiter.shield import shield_command
    from wary.states import expert_drive

    torch.set_num_threads(1)
    scans, labels = expert_drive("turtlebot3_world", 7, 64)
    # The policy service's whole pass for one scan (Predictor.predict: the MC passes, the
    # collapse check, the novelty distance, the sensor's score and the bands), by estimator.
    mc = Predictor.load(seed=0)
    combined, reference = mc.like("combined"), mc.like("reference")

    paths = {"shield_ms": lambda k: shield_command(float(labels[k][0]) + 0.05, float(labels[k][1]), scans[k],
                                                   ANGLE_MIN, ANGLE_INCREMENT),
             "policy_u_mc_ms": lambda k: mc.predict(scans[k][None], RANGE_MIN),
             "policy_u_combined_ms": lambda k: combined.predict(scans[k][None], RANGE_MIN),
             "policy_u_reference_ms": lambda k: reference.predict(scans[k][None], RANGE_MIN)}
    times = {name: [] for name in paths}
    for k in range(len(scans)):
        for f in paths.values():
            f(k)
    rounds = max(200, plan.inference_rounds // 2)
    for i in range(rounds):
        for name, f in paths.items():
            t0 = time.perf_counter()
            f(i % len(scans))
            times[name].append((time.perf_counter() - t0) * 1e3)
        if i % 200 == 0:
            progress.step(f"{i}/{rounds} rounds")
    figures = {name: stats(v, "ms") for name, v in times.items()}
    figures["reference_over_combined_ms"] = stats(
        [r - c for r, c in zip(times["policy_u_reference_ms"], times["policy_u_combined_ms"])], "ms")
    return figures
