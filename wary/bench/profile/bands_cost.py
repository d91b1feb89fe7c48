"""What the conformal bands cost a scan: the policy's whole pass (Predictor.predict, one scan,
T = 20) with the shipped model's bands and without them, interleaved on the same scans so a
busy machine slows both alike (docs/uncertainty.md, "Conformal bands"):

    .venv/bin/python -m wary.bench.profile.bands_cost [--estimator combined] [--rounds 300]

The bands need the reference gap, one deterministic pass of the reference network, which
`--uncertainty reference` pays already; under the other estimators it is the bands' cost.
"""
from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from common.robot import RANGE_MIN
from navpolicy.inference import Predictor
from wary.states import expert_drive


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--estimator", default="combined")
    p.add_argument("--rounds", type=int, default=300)
    args = p.parse_args()
    torch.set_num_threads(1)
    scans = expert_drive("turtlebot3_world", 100, 20)[0]
    banded = Predictor.load(estimator=args.estimator, seed=0)
    plain = banded.like(args.estimator)
    plain.bands = None
    paths = {"with bands": banded, "without": plain}
    times = {k: [] for k in paths}
    for i in range(args.rounds + 20):
        for name, predictor in paths.items():
            t0 = time.perf_counter()
            predictor.predict(scans[i % len(scans)][None], RANGE_MIN)
            if i >= 20:      # the first passes pick kernels and fill caches
                times[name].append((time.perf_counter() - t0) * 1e3)
    for name, t in times.items():
        print(f"{args.estimator} {name:10s}: median {np.median(t):.2f} ms, 10th percentile {np.quantile(t, 0.1):.2f} ms")
    extra = np.quantile(times["with bands"], 0.1) - np.quantile(times["without"], 0.1)
    print(f"the bands: +{extra:.2f} ms a scan (10th percentiles)")


if __name__ == "__main__":
    main()
