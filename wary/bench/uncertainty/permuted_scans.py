"""What the heading-free novelty cannot see: a scan whose cells are reordered.

    .venv/bin/python -m wary.bench.uncertainty.permuted_scans models/seed-phase2.5.pt [OTHER.pt ...]

The reference's step reads each scan's 90 cells sorted (docs/uncertainty.md), so a taught
place seen at another heading is familiar: and so is any reordering of a taught scan, such as
a room laid out differently from the same distances. The expert drives the training world
from held-out spawns (seed 200, 200 scans); each model's u `reference` is measured on the
scans as driven, turned by 90 degrees (a familiar place at a new heading), and with their
cells shuffled (ranges the robot knows, in an order no training scan had). Where the step is
blind, u rests on the reference's gap and MC spread; a file whose card says `cells` shows
what the scan-cell step made of the same scans.
"""
from __future__ import annotations

import sys

import numpy as np


def variants(scans: np.ndarray, seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    cells = scans.reshape(len(scans), 90, -1)
    shuffled = np.stack([c[rng.permutation(len(c))] for c in cells]).reshape(scans.shape)
    return {"as driven": scans, "turned 90 degrees": np.roll(scans, scans.shape[1] // 4, axis=1),
            "cells shuffled": shuffled}


def main(argv=None) -> int:
    from common.contract import DEFAULT_WORLD, U_HIGH
    from common.robot import RANGE_MIN
    from wary.bench.uncertainty.carried_scales import reference_predictors
    from wary.states import expert_drive

    paths, predictors = reference_predictors(__doc__, argv)
    scans = expert_drive(DEFAULT_WORLD, 200, 200)[0]
    print("| model | step's novelty | scans | mean u | u > 0.15 | novelty / q (median) | gap / q (median) |")
    print("|---|---|---|---|---|---|---|")
    for path, predictor in zip(paths, predictors):
        scales = predictor.model.reference_scales
        for name, x in variants(scans).items():
            pred = predictor.predict(x, RANGE_MIN)
            c = pred.components
            print(f"| {path} | {scales.config.novelty} | {name} | {pred.u.mean():.3f} | "
                  f"{100 * (pred.u > U_HIGH).mean():.0f}% | {np.median(c['novelty']) / scales.novelty_at_quantile:.2f} | "
                  f"{np.median(c['reference_gap']) / scales.gap_at_quantile:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
