"""How cautious is u `reference` in its own training world under each way of fitting its scales?
(docs/uncertainty.md, "Carried to every new model").

    .venv/bin/python -m wary.bench.uncertainty.carried_scales models/seed-phase2.5.pt runs/dagger_new_world/r0.pt

Each model file's reference scales (its card) and, on the training world's held-out runs that
`wary reference` fits on (seeds 200-203, 250 scans each: spawns no demonstration used), the
published u: its mean and the share above the matrix's thresholds (0.10 medium, 0.15 high).
Give models of the same network whose scales were fitted differently (models/seed-phase2.5.pt:
held-out runs; a model `wary train` or the DAgger bench's round 0 wrote: its held-out split)
to compare the fits alone.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np


def held_out_scans() -> np.ndarray:
    from common.contract import DEFAULT_WORLD
    from wary.reference import HELD_OUT_SEEDS, HELD_OUT_TICKS
    from wary.states import expert_drive
    return np.concatenate([expert_drive(DEFAULT_WORLD, s, HELD_OUT_TICKS)[0] for s in HELD_OUT_SEEDS])


def reference_predictors(doc: str, argv) -> tuple[list[str], list]:
    """(paths, a u `reference` predictor of each) from a command line of model files; a file
    that cannot serve it is one line and exit 2."""
    from navpolicy.inference import ModelError, Predictor

    p = argparse.ArgumentParser(description=doc, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("models", nargs="+", metavar="FILE", help="model files with a reference network")
    args = p.parse_args(argv)
    try:
        return args.models, [Predictor.load(path, estimator="reference", seed=0) for path in args.models]
    except ModelError as exc:
        p.error(str(exc))


def main(argv=None) -> int:
    from common.contract import U_HIGH, U_MEDIUM
    from common.robot import RANGE_MIN

    paths, predictors = reference_predictors(__doc__, argv)
    scans = held_out_scans()
    print(f"{len(scans)} held-out states of the training world\n")
    print("| model | scales fitted on | gap_q | mc_q | novelty_q (kind) | mean u | u > 0.10 | u > 0.15 |")
    print("|---|---|---|---|---|---|---|---|")
    for path, predictor in zip(paths, predictors):
        s = predictor.model.reference_scales
        u = predictor.predict(scans, RANGE_MIN).u
        print(f"| {path} | {predictor.model.card['reference'].get('scales_fitted_on', '?')} | "
              f"{s.gap_at_quantile:.4f} | {s.mc_at_quantile:.4f} | {s.novelty_at_quantile:.4f} ({s.config.novelty}) | "
              f"{u.mean():.3f} | {100 * (u > U_MEDIUM).mean():.1f}% | {100 * (u > U_HIGH).mean():.1f}% |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
