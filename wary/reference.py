"""wary reference: give a model file the learned error estimate (u `reference`).

A reference network of the model's own architecture is trained by the same recipe to imitate
the scripted expert on a broad corpus: WORLDS procedural indoor worlds (worlds/generate.py,
seeds FIRST...) and the training world, the expert driving RUNS runs of TICKS scans in each.
Each term of the estimate (the policy's gap to the reference, MC dropout's spread, the novelty
distance) is then measured on held-out runs of the training world from spawns no training
run used, and its 90th percentile recorded as its scale (navpolicy/reference.py has the
formula). The model's own network, calibration and members are copied unchanged.

  wary reference --model models/seed-phase2.5.pt --out models/seed-phase2.5.pt.new   # ~35 worlds: minutes
  wary calibrate --model models/seed-phase2.5.pt.new                          # then judge it
  wary reference --model retrained.pt --reference-from models/seed-phase2.5.pt --out r.pt   # seconds

--reference-from takes the reference network of another file as it is (no corpus, no
training) and measures only the scales for --model's network: a model retrained on more data
(DAgger) keeps the same judge.

The defaults are the ones docs/uncertainty.md measured: seeds 5-39 (0-4 stay unseen for
`wary calibrate` and the study), 4 runs of 250 scans each.
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

from wary.errors import UsageError
from wary.places import add_overwrite_arg, write_model_copy

# Spawn and LiDAR seeds of the held-out runs the scales are measured on: none of the
# collection's (0...), calibrate's (100...) or the corpus's (100... in other worlds).
HELD_OUT_SEEDS = range(200, 204)
HELD_OUT_TICKS = 250


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", required=True, metavar="FILE", help="the model file to judge (needs an uncertainty section)")
    p.add_argument("--out", required=True, metavar="FILE", help="the model file to write (never --model itself)")
    add_overwrite_arg(p, "--out's model")
    p.add_argument("--worlds", type=int, default=35, metavar="N", help="procedural indoor worlds in the corpus")
    p.add_argument("--first-world", type=int, default=5, metavar="SEED", help="the first world's generator seed")
    p.add_argument("--runs", type=int, default=4, metavar="N", help="expert runs in each world")
    p.add_argument("--ticks", type=int, default=250, metavar="N", help="scans in each run (5 Hz: 50 s)")
    p.add_argument("--epochs", type=int, default=25, help="training epochs of the reference")
    p.add_argument("--seed", type=int, default=1, help="the reference's weights, masks and split")
    p.add_argument("--reference-from", metavar="FILE",
                   help="take this model file's reference network instead of training one (the scales are "
                        "measured anew for --model)")


def corpus(args, progress) -> tuple:
    """(scans, labels) of the expert driving every world of the corpus, the training world first."""
    import numpy as np

    from wary.calibrate import training_states
    from wary.states import expert_drive
    from worlds.generate import write_world

    parts = [training_states(args.runs, args.ticks)]
    progress.step(note="turtlebot3_world")
    with tempfile.TemporaryDirectory(prefix="wary-reference-") as folder:
        for seed in range(args.first_world, args.first_world + args.worlds):
            world = str(write_world(seed, Path(folder) / f"indoor_{seed}.xml"))
            parts += [expert_drive(world, 100 + k, args.ticks) for k in range(args.runs)]
            progress.step(note=f"indoor_{seed}")
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]).astype(np.float32)


def held_out_terms(model, reference, ticks: int) -> tuple:
    """(gap, u_mc, novelty as the step reads it) of the policy on held-out runs of the training world."""
    import numpy as np
    import torch

    from common.contract import DEFAULT_WORLD
    from common.robot import RANGE_MIN
    from navpolicy.mc_dropout import mask_rng, mc_forward_batch
    from navpolicy.network import summarize
    from navpolicy.preprocess import preprocess
    from navpolicy.reference import ReferenceConfig, reference_gap, step_cells
    from navpolicy.uncertainty import NoveltyIndex, scan_cells
    from wary.states import expert_drive

    scans = np.concatenate([expert_drive(DEFAULT_WORLD, s, ticks)[0] for s in HELD_OUT_SEEDS])
    x = preprocess(scans, RANGE_MIN, model.net.prep)
    out = np.array(summarize(mc_forward_batch(model.net, torch.from_numpy(x), 20, mask_rng(0))))
    gap = reference_gap(reference, torch.from_numpy(x), out[:, :2])
    step = NoveltyIndex(step_cells(model.novelty.reference, ReferenceConfig()), model.novelty.k)
    return gap, out[:, 4], step.distance(step_cells(scan_cells(x, model.calibration.config.cell), ReferenceConfig()))


def attach(args) -> str:
    from navpolicy.modelfile import ModelError, load_model, save_model
    from navpolicy.reference import fit_scales

    try:
        model = load_model(args.model)
    except ModelError as exc:
        raise UsageError(str(exc)) from None
    if model.novelty is None:
        raise UsageError(f"{args.model} has no uncertainty section (novelty reference): train it with `wary train`")
    if args.reference_from is not None:
        reference, section = reused_reference(args.reference_from, model)
    else:
        reference, section = trained_reference(args, model)
    scales = fit_scales(*held_out_terms(model, reference, HELD_OUT_TICKS))
    card = {**model.card, "reference": {
        **section, "scales": scales.as_card(),
        "scales_fitted_on": f"the training world's held-out runs, seeds {HELD_OUT_SEEDS.start}-"
                            f"{HELD_OUT_SEEDS.stop - 1} ({HELD_OUT_TICKS} scans each): each term's 90th percentile"}}
    return save_model(args.out, model.net, card, model.novelty.reference, model.members[1:], reference)


def reused_reference(path: str, model) -> tuple:
    """The reference network of another model file, and its card section (corpus, training)."""
    from navpolicy.modelfile import ModelError, load_model

    try:
        source = load_model(path)
    except ModelError as exc:
        raise UsageError(str(exc)) from None
    if source.reference is None:
        raise UsageError(f"--reference-from {path} holds no reference network (`wary reference` writes one)")
    if source.reference.config != model.net.config or source.reference.prep != model.net.prep:
        raise UsageError(f"--reference-from {path}: its reference's architecture or preprocessing is not --model's")
    section = {k: v for k, v in source.card["reference"].items() if k in ("corpus", "training")}
    return source.reference, {**section, "taken_from": f"{path} (sha256 {source.sha256})"}


def trained_reference(args, model) -> tuple:
    """A reference network trained on the corpus, and its card section."""
    import numpy as np

    from common.progress import Progress
    from common.robot import RANGE_MIN
    from navpolicy.dataset import Dataset
    from navpolicy.preprocess import preprocess
    from navpolicy.training import TrainConfig, train

    x_raw, y = corpus(args, Progress("reference corpus", 1 + args.worlds, "worlds"))
    x, n = preprocess(x_raw, RANGE_MIN, model.net.prep), len(y)
    data = Dataset(x, y, np.full(n, np.nan, np.float32), np.arange(n), np.zeros(n), np.zeros(n, np.int32),
                   [{"path": f"expert corpus: turtlebot3_world + indoor_{args.first_world}..."
                             f"{args.first_world + args.worlds - 1}", "samples": n}], model.net.prep)
    print(f"wary reference: {n} expert-labelled scans; training the reference ({args.epochs} epochs) ...",
          file=sys.stderr, flush=True)
    config = TrainConfig(epochs=args.epochs, seed=args.seed, batch_size=256, lr=2e-3)
    result = train(data, config, net_config=model.net.config)
    worlds = ["turtlebot3_world"] + [f"indoor_{s}" for s in range(args.first_world, args.first_world + args.worlds)]
    return result.net, {
        "corpus": {"worlds": worlds, "runs_per_world": args.runs, "ticks_per_run": args.ticks, "samples": n},
        "training": {"epochs": args.epochs, "seed": args.seed, "batch_size": 256, "lr": 2e-3,
                     "test_mse": result.metrics["test_mse"], "weights_sha256": result.weights_sha256}}


def run(args: argparse.Namespace) -> int:
    for name in ("worlds", "runs", "ticks", "epochs"):
        if getattr(args, name) < 1:
            raise UsageError(f"--{name} must be at least 1, not {getattr(args, name)}")
    if args.reference_from is not None and not Path(args.reference_from).is_file():
        raise UsageError(f"--reference-from {args.reference_from}: no such file")
    return write_model_copy(args, attach, "wary reference", "use it with --uncertainty reference",
                            [args.reference_from] if args.reference_from else [])
