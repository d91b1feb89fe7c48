"""wary conformal: give a model file its conformal bands (band_v, band_w in the policy's messages).

Split conformal calibration (navpolicy/conformal.py) on the held-out runs of the training
world that `wary reference` measures its scales on (wary/reference.py HELD_OUT_SEEDS: spawns
and LiDAR seeds no training run, no `wary calibrate` set and no corpus run used; the
expert's labels): the policy's command and its normaliser (the reference gap, or MC
dropout's spread for a model without a reference) on each state, the quantile of the
normalised residuals with the (n + 1) correction, one per command source (`mc`, the MC
mean, T = 20 with masks seeded --seed; `ensemble`, the members' mean, for a file with
members). The network, its card's other sections, the novelty reference, the members and
the reference network are copied unchanged: the weights' sha256 stays.

  wary conformal --model models/seed-phase2.5.pt --out models/seed-phase2.5.pt.new   # ~1 minute
  wary calibrate --model models/seed-phase2.5.pt.new                          # coverage per set
"""
from __future__ import annotations

import argparse

from wary.errors import UsageError
from wary.places import add_overwrite_arg, write_model_copy


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", required=True, metavar="FILE", help="the model file to calibrate")
    p.add_argument("--out", required=True, metavar="FILE", help="the model file to write (never --model itself)")
    add_overwrite_arg(p, "--out's model")
    p.add_argument("--coverage", type=float, default=0.90, help="each band's coverage, 1 - alpha")
    p.add_argument("--seed", type=int, default=0, help="the MC-dropout masks' seed")
    p.add_argument("--ticks", type=int, default=None, metavar="N",
                   help="scans in each held-out run (default: wary reference's, 250)")


def calibration_states(ticks: int) -> tuple:
    """(scans, expert labels) of wary reference's held-out runs of the training world."""
    import numpy as np

    from common.contract import DEFAULT_WORLD
    from wary.reference import HELD_OUT_SEEDS
    from wary.states import expert_drive
    parts = [expert_drive(DEFAULT_WORLD, s, ticks) for s in HELD_OUT_SEEDS]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def fit_sources(model, scans, labels, coverage: float, seed: int) -> dict:
    """Each command source's Bands (navpolicy.conformal.fit) on the calibration states."""
    from common.robot import RANGE_MIN
    from navpolicy import conformal
    from navpolicy.inference import Predictor, mask_rng
    sources = {"mc": "mc"} | ({"ensemble": "ensemble"} if model.members else {})
    normaliser = "reference_gap" if model.reference is not None else "spread"
    fitted = {}
    for source, estimator in sources.items():
        predictor = Predictor(model, estimator, seed=seed)
        x = predictor.prepare(scans, RANGE_MIN)
        out = predictor.summary(x, rng=mask_rng(seed))
        norm = predictor.band_normaliser(x, out[:, :2], out[:, 4], normaliser)
        fitted[source] = conformal.fit(out[:, :2], labels, norm, normaliser, coverage)
    return fitted


def attach(args) -> str:
    from navpolicy.inference import ModelError, calibrated_weights, load
    from navpolicy.modelfile import save_model
    from wary.reference import HELD_OUT_SEEDS, HELD_OUT_TICKS

    try:
        model = load(args.model)
    except ModelError as exc:
        raise UsageError(str(exc)) from None
    ticks = HELD_OUT_TICKS if args.ticks is None else args.ticks
    scans, labels = calibration_states(ticks)
    fitted = fit_sources(model, scans, labels, args.coverage, args.seed)
    section = {"coverage": args.coverage, "samples": 20, "seed": args.seed, "weights_sha256": calibrated_weights(model),
               "fitted_on": f"the training world's held-out runs, seeds {HELD_OUT_SEEDS.start}-"
                            f"{HELD_OUT_SEEDS.stop - 1} ({ticks} scans each, the expert's labels), as wary reference's "
                            "scales",
               "command": f"wary conformal --model {args.model} --out {args.out} --coverage {args.coverage} "
                          f"--seed {args.seed}" + ("" if args.ticks is None else f" --ticks {args.ticks}"),
               "sources": {source: bands.as_card() for source, bands in fitted.items()}}
    card = {**model.card, "conformal": section}
    novelty = None if model.novelty is None else model.novelty.reference
    return save_model(args.out, model.net, card, novelty, model.members[1:], model.reference)


def run(args: argparse.Namespace) -> int:
    if not 0.0 < args.coverage < 1.0:
        raise UsageError(f"--coverage must be between 0 and 1, not {args.coverage}")
    if args.ticks is not None and args.ticks < 10:
        raise UsageError(f"--ticks must be at least 10, not {args.ticks}")
    return write_model_copy(args, attach, "wary conformal", "the policy publishes band_v, band_w with it")
