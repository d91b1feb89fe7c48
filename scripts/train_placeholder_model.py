#!/usr/bin/env python3
"""Train the placeholder policy shipped as models/default.pt, reproducibly, on the CPU.

    .venv/bin/python scripts/train_placeholder_model.py [--runs 20] [--out models/default.pt] ...

Data: the scripted expert (services.expert.controller.command_from_scan) driving the sim
core (services.sim.core.Simulation) in turtlebot3_world at 5 Hz, one (scan, (v, w)) pair per
control period, the expert's own command driving. Run 0 starts at the world's default spawn
(the seed's), run k > 0 at random_spawn(world, default_rng(k)), sim noise seed k: many short
runs rather than the seed's one 197 s run, because the expert settles into a loop, and a
model trained on long runs from few starts does not carry over to a new start (README).
Training is the seed's recipe: MSE, Adam lr 1e-3, batch 32, 100 epochs, a seeded 80/20
split, dropout on while training; the split holds out whole runs, since samples 0.2 s apart
are near-duplicates that would flatter a random split. Same arguments, same bytes out.

It stands in until the trainer service ships a model trained on recorded demonstrations.
"""
from __future__ import annotations

import argparse
import hashlib
import shlex
import sys
import time
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
import torch
from torch import nn

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from common import robot as tb3  # noqa: E402
from services.expert.controller import ExpertParams, command_from_scan  # noqa: E402
from services.policy.modelfile import save_model  # noqa: E402
from services.policy.network import NetConfig, PolicyNet, Preprocessing, parameter_count, preprocess  # noqa: E402
from services.sim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, random_spawn  # noqa: E402


@dataclass
class Args:
    world: str = "turtlebot3_world"
    runs: int = 20                   # run 0 from the default spawn, then seeded random spawns
    run_seconds: float = 21.0        # 20 x 105 samples at 5 Hz: 2,100, the seed's data set size
    seed: int = 0                    # weights, split and batch order
    epochs: int = 100
    batch_size: int = 32
    lr: float = 1e-3
    test_fraction: float = 0.2
    name: str = "placeholder-expert-tb3world"
    out: str = str(ROOT / "models" / "default.pt")


def parse_args() -> Args:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    for f in fields(Args):
        ap.add_argument("--" + f.name.replace("_", "-"), type=type(f.default), default=f.default)
    return Args(**vars(ap.parse_args()))


def demonstrations(args: Args):
    """(ranges (N, 360) float32, actions (N, 2) float32, runs) of the expert driving."""
    expert = ExpertParams()
    scans, actions, runs = [], [], []
    for k in range(args.runs):
        spawn = None if k == 0 else random_spawn(args.world, np.random.default_rng(k))
        sim = Simulation(args.world, spawn=spawn, seed=k)
        hits = []
        for _ in range(round(args.run_seconds * sim.rate)):
            scan = sim.scan()
            v, w = command_from_scan(scan, ANGLE_MIN, ANGLE_INCREMENT, tb3.RANGE_MIN, tb3.RANGE_MAX, expert)
            scans.append(scan)
            actions.append((v, w))
            hits += sim.step(v, w)
        runs.append({"spawn": list(sim.spawn), "sim_seed": k, "seconds": args.run_seconds,
                     "samples": round(args.run_seconds * sim.rate), "collisions": len(hits)})
    return np.stack(scans), np.asarray(actions, np.float32), runs


def r2(pred: np.ndarray, true: np.ndarray) -> float:
    return float(1.0 - ((pred - true) ** 2).sum() / ((true - true.mean()) ** 2).sum())


def main() -> None:
    args = parse_args()
    # Bit-reproducible on the CPU: one thread fixes the reduction order.
    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    torch.manual_seed(args.seed)
    t0 = time.time()

    ranges, actions, runs = demonstrations(args)
    data_sha = hashlib.sha256(ranges.tobytes() + actions.tobytes()).hexdigest()
    print(f"{len(ranges)} samples from {args.runs} run(s) in {time.time() - t0:.1f} s, "
          f"collisions {[r['collisions'] for r in runs]}, data sha256 {data_sha[:12]}")

    net = PolicyNet(NetConfig(), Preprocessing())
    x = torch.from_numpy(preprocess(ranges, tb3.RANGE_MIN, net.prep))
    y = torch.from_numpy(actions)
    g = torch.Generator().manual_seed(args.seed)
    run_of = torch.repeat_interleave(torch.arange(len(runs)), torch.tensor([r["samples"] for r in runs]))
    test_runs = torch.randperm(len(runs), generator=g)[:round(len(runs) * args.test_fraction)]
    is_test = torch.isin(run_of, test_runs)
    test, train = is_test.nonzero().squeeze(1), (~is_test).nonzero().squeeze(1)
    n_test = len(test)

    opt = torch.optim.Adam(net.parameters(), lr=args.lr)
    loss_fn = nn.MSELoss()
    for epoch in range(args.epochs):
        net.train()
        total = 0.0
        for batch in train[torch.randperm(len(train), generator=g)].split(args.batch_size):
            loss = loss_fn(net(x[batch]), y[batch])
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(batch)
        if (epoch + 1) % 10 == 0:
            net.eval()
            with torch.no_grad():
                test_mse = loss_fn(net(x[test]), y[test]).item()
            print(f"epoch {epoch + 1:3d}  train mse {total / len(train):.5f}  test mse {test_mse:.5f}")

    net.eval()
    with torch.no_grad():
        pred = net(x[test]).numpy()
    true = y[test].numpy()
    sq = (pred - true) ** 2
    # The spread of the targets says how much an R^2 can mean (the expert's v barely varies).
    metrics = {"test_mse": float(sq.mean()), "r2_v": r2(pred[:, 0], true[:, 0]), "r2_w": r2(pred[:, 1], true[:, 1]),
               "mse_v": float(sq[:, 0].mean()), "mse_w": float(sq[:, 1].mean()),
               "std_v": float(true[:, 0].std()), "std_w": float(true[:, 1].std()),
               "split": f"whole runs held out: {sorted(test_runs.tolist())}",
               "train_samples": len(train), "test_samples": n_test}
    card = {
        "name": args.name,
        "data": {"sha256": data_sha, "samples": len(ranges), "world": args.world, "runs": runs,
                 "expert": "services.expert.controller.command_from_scan (ExpertParams defaults)",
                 "hash_of": "ranges float32 (N, 360) bytes + actions float32 (N, 2) bytes"},
        "metrics": metrics,
        "training": {k: getattr(args, k) for k in ("seed", "epochs", "batch_size", "lr", "test_fraction")}
                    | {"loss": "mse", "optimizer": "adam"},
        "command": "python scripts/train_placeholder_model.py " + shlex.join(sys.argv[1:]),
    }
    sha = save_model(args.out, net, card)
    print(f"test mse {metrics['test_mse']:.5f}  R^2 v {metrics['r2_v']:.3f}  R^2 w {metrics['r2_w']:.3f}  "
          f"({parameter_count(net)} parameters, {time.time() - t0:.0f} s)")
    print(f"wrote {args.out} sha256 {sha}")


if __name__ == "__main__":
    main()
