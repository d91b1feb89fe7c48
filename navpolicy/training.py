"""Behaviour cloning of the expert: the seed's recipe, seeded and bit-deterministic on the CPU.

No Zenoh: `wary train`, `wary dagger`, `wary reproduce`, `wary bench` and the trainer
service all call `train` and `model_card`, so every model is made by this one recipe.
Read top to bottom: hyperparameters, split, loop, metrics, card.

    data = navpolicy.dataset.load([...])
    result = train(data, TrainConfig(epochs=100), on_epoch=ConsoleProgress(100))
    save_model(path, result.net, model_card(result, data, config, name, command), result.novelty_reference)

Determinism: torch.manual_seed fixes the initial weights, mc_dropout.mask_rng(seed) the
dropout masks, one torch.Generator the split and every epoch's shuffle, a fixed thread
count the order of the reductions, and torch.use_deterministic_algorithms refuses any kernel
that is not reproducible. Same data and config, same weights, bit for bit (on the same torch
build).

Speed (profiled with torch.profiler, docs/performance.md): batches are index tensors into
the whole dataset held in memory (2,100 x 360 float32 is 3 MB), no DataLoader and no
per-sample Python; dropout masks come from mc_dropout.dropout (torch's Bernoulli draw was 15%
of a step); Adam is the fused kernel (the per-parameter loop was 14%); deterministic mode
does not fill new tensors with NaN; two threads. `loader="dataloader"` is the textbook loop
for comparison (benchmarks): torch DataLoader, nn.Dropout, the default Adam.
"""
from __future__ import annotations

import hashlib
import math
import os
import platform
import sys
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass, fields, replace
from typing import Callable

import numpy as np
import torch
from torch import nn

from navpolicy.ensemble import ensemble_forward_batch
from navpolicy.mc_dropout import mask_rng, train_forward
from navpolicy.network import NetConfig, PolicyNet, parameter_count, summarize
from navpolicy.uncertainty import DEFAULT_ESTIMATOR, Calibration, ensemble_quantile
from navpolicy.uncertainty import fit as fit_uncertainty

LOADERS = ("index", "dataloader")
# random: the seed's recipe, a seeded permutation of all samples; runs: whole input files
# (recordings, datasets) held out, so no test sample has a neighbour 0.2 s away in training.
HOLDOUTS = ("random", "runs")
# Type checks of TrainConfig's fields (options arrive from msgpack and the shell): bool is
# not an int here, and an int is a fine float.
_KINDS = {"int": lambda v: isinstance(v, int) and not isinstance(v, bool),
          "float": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
          "str": lambda v: isinstance(v, str)}


class Cancelled(Exception):
    """Training stopped by its should_stop callback."""


@dataclass(frozen=True)
class TrainConfig:
    epochs: int = 100            # the seed's recipe: MSE, Adam, lr 1e-3, batch 32, 100 epochs, 80/20
    batch_size: int = 32
    lr: float = 1e-3
    test_fraction: float = 0.2
    holdout: str = "random"      # random (the seed's) | runs (whole recordings held out)
    seed: int = 0                # weights, dropout masks, split and batch order
    threads: int = 2             # torch threads (this machine's cores); bit-identical only at a fixed count
    loader: str = "index"        # index | dataloader (the textbook loop, for benchmarks)

    def __post_init__(self):
        for f in fields(self):
            if not _KINDS[f.type](getattr(self, f.name)):
                raise ValueError(f"{f.name} must be {'a finite ' if f.type == 'float' else 'an '}{f.type}, "
                                 f"not {getattr(self, f.name)!r}")
        for name in ("epochs", "batch_size", "threads"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, not {getattr(self, name)}")
        if not self.lr > 0:
            raise ValueError(f"lr must be positive, not {self.lr}")
        if not 0 < self.test_fraction < 1:
            raise ValueError(f"test_fraction must be in (0, 1), not {self.test_fraction}")
        if self.loader not in LOADERS:
            raise ValueError(f"loader must be one of {', '.join(LOADERS)}, not {self.loader!r}")
        if self.holdout not in HOLDOUTS:
            raise ValueError(f"holdout must be one of {', '.join(HOLDOUTS)}, not {self.holdout!r}")

    @classmethod
    def from_options(cls, options: dict) -> "TrainConfig":
        """The config from the fields of `options` it names (others ignored); ValueError if bad."""
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in options.items() if k in names})


@dataclass
class Epoch:
    epoch: int          # 1-based
    epochs: int
    train_mse: float    # mean batch loss over the epoch, dropout on
    test_mse: float     # held-out split, dropout off


@dataclass
class Result:
    net: PolicyNet      # eval mode
    curve: list[Epoch]
    metrics: dict
    split: dict
    wall_s: float
    weights_sha256: str
    # The uncertainty estimators' reference and calibration (navpolicy.uncertainty), fitted
    # on the same split: novelty of the held-out scans against the training scans.
    novelty_reference: np.ndarray | None = None
    calibration: Calibration | None = None


def split(n: int, test_fraction: float, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """(train, test) indices: a seeded random permutation, the first `test_fraction` held out."""
    order = torch.randperm(n, generator=generator)
    n_test = max(1, round(n * test_fraction))
    if n - n_test < 1:
        raise ValueError(f"{n} samples cannot be split {1 - test_fraction:.0%}/{test_fraction:.0%}")
    return order[n_test:], order[:n_test]


def split_by_runs(origin: np.ndarray, test_fraction: float,
                  generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """(train, test) indices holding out whole runs: `origin` gives each sample's run (its
    input file); runs are taken in a seeded order until at least `test_fraction` of the
    samples are held out, always leaving one run to train on."""
    runs = np.unique(origin)
    if len(runs) < 2:
        raise ValueError(f"holdout 'runs' needs samples from at least 2 recordings, these come from {len(runs)}: "
                         f"give more recordings or use holdout 'random'")
    order = runs[torch.randperm(len(runs), generator=generator).numpy()]
    held, n_test = [], 0
    for run in order[:-1]:
        held.append(run)
        n_test += int((origin == run).sum())
        if n_test >= test_fraction * len(origin):
            break
    test = np.isin(origin, held)
    return torch.from_numpy(np.flatnonzero(~test)), torch.from_numpy(np.flatnonzero(test))


def held_out(data, config: TrainConfig, generator: torch.Generator) -> tuple[torch.Tensor, torch.Tensor]:
    """(train, test) indices of `data` as `config.holdout` asks (data.origin for 'runs')."""
    if config.holdout == "runs":
        return split_by_runs(np.asarray(data.origin), config.test_fraction, generator)
    return split(len(data.x), config.test_fraction, generator)


def r2(pred: np.ndarray, true: np.ndarray) -> float:
    """Coefficient of determination; NaN when the target does not vary at all. Judged on the
    values themselves: float32 labels that are all equal still differ from their mean by its
    rounding, and that sum of squares, near zero, would make R^2 any huge negative number."""
    if true.size == 0 or np.ptp(true) == 0:
        return float("nan")
    true = true.astype(np.float64)
    total = float(((true - true.mean()) ** 2).sum())
    return float(1.0 - ((pred - true) ** 2).sum() / total)


def r2_text(metrics: dict, name: str) -> str:
    """R^2 of command `name` (v or w) as a summary shows it: n/a where the labels were constant."""
    value = metrics[f"r2_{name}"]
    return f"n/a ({name} constant)" if math.isnan(value) else f"{value:.3f}"


def weights_sha256(net: nn.Module) -> str:
    """Of the weights alone (the model file's hash also covers its card, which has wall time)."""
    h = hashlib.sha256()
    for name, tensor in net.state_dict().items():
        h.update(name.encode())
        h.update(tensor.detach().cpu().contiguous().numpy().tobytes())
    return h.hexdigest()


def _batches(train_idx, x, y, config: TrainConfig, generator: torch.Generator):
    """One epoch's (inputs, targets) batches in a fresh seeded order."""
    if config.loader == "index":
        for batch in train_idx[torch.randperm(len(train_idx), generator=generator)].split(config.batch_size):
            yield x[batch], y[batch]
    else:
        loader = torch.utils.data.DataLoader(torch.utils.data.TensorDataset(x[train_idx], y[train_idx]),
                                             batch_size=config.batch_size, shuffle=True, generator=generator)
        yield from loader


@contextmanager
def deterministic_torch(threads: int):
    """torch set for a bit-deterministic fit on `threads` threads; its settings as they were after."""
    was_threads, was_deterministic = torch.get_num_threads(), torch.are_deterministic_algorithms_enabled()
    fill = torch.utils.deterministic.fill_uninitialized_memory
    torch.set_num_threads(threads)
    torch.use_deterministic_algorithms(True)
    # Every new tensor here is written before it is read; the NaN fill was 8% of a step.
    torch.utils.deterministic.fill_uninitialized_memory = False
    try:
        yield
    finally:
        torch.set_num_threads(was_threads)
        torch.use_deterministic_algorithms(was_deterministic)
        torch.utils.deterministic.fill_uninitialized_memory = fill


def train(data, config: TrainConfig = TrainConfig(), on_epoch: Callable[[Epoch], None] | None = None,
          should_stop: Callable[[], bool] | None = None, net_config: NetConfig = NetConfig()) -> Result:
    """A fresh network fitted to `data` (x, y, prep as navpolicy.dataset.Dataset has them)."""
    t0 = time.perf_counter()
    textbook = config.loader == "dataloader"
    with deterministic_torch(config.threads):
        torch.manual_seed(config.seed)
        net = PolicyNet(net_config, data.prep)
        x, y = torch.from_numpy(np.ascontiguousarray(data.x)), torch.from_numpy(np.ascontiguousarray(data.y))
        if x.shape[1] != net_config.beams:
            raise ValueError(f"samples have {x.shape[1]} beams, the network takes {net_config.beams}")
        generator = torch.Generator().manual_seed(config.seed)
        train_idx, test_idx = held_out(data, config, generator)
        opt = torch.optim.Adam(net.parameters(), lr=config.lr, fused=not textbook)
        masks = mask_rng(config.seed)
        loss_fn = nn.MSELoss()
        curve: list[Epoch] = []
        for epoch in range(1, config.epochs + 1):
            net.train()
            total = 0.0
            for xb, yb in _batches(train_idx, x, y, config, generator):
                if should_stop is not None and should_stop():
                    raise Cancelled(f"stopped in epoch {epoch}")
                loss = loss_fn(net(xb) if textbook else train_forward(net, xb, masks), yb)
                opt.zero_grad()
                loss.backward()
                opt.step()
                total += loss.item() * len(yb)
            net.eval()
            with torch.no_grad():
                test_mse = loss_fn(net(x[test_idx]), y[test_idx]).item()
            curve.append(Epoch(epoch, config.epochs, total / len(train_idx), test_mse))
            if on_epoch is not None:
                on_epoch(curve[-1])

        with torch.no_grad():
            pred_test, pred_train = net(x[test_idx]).numpy(), net(x[train_idx]).numpy()
    metrics = fit_metrics(pred_train, y[train_idx].numpy(), pred_test, y[test_idx].numpy())
    reference, calibration = fit_uncertainty(net, x[train_idx].numpy(), x[test_idx].numpy(), seed=config.seed)
    return Result(net, curve, metrics, split_record(data, config, train_idx, test_idx), time.perf_counter() - t0,
                  weights_sha256(net), reference, calibration)


def fit_metrics(pred_train: np.ndarray, true_train: np.ndarray, pred_test: np.ndarray, true_test: np.ndarray) -> dict:
    sq = (pred_test - true_test) ** 2
    # The targets' spread says how much an R^2 can mean: the expert's v barely varies.
    return {"train_mse": float(((pred_train - true_train) ** 2).mean()), "test_mse": float(sq.mean()),
            "mse_v": float(sq[:, 0].mean()), "mse_w": float(sq[:, 1].mean()),
            "r2_v": r2(pred_test[:, 0], true_test[:, 0]), "r2_w": r2(pred_test[:, 1], true_test[:, 1]),
            "std_v": float(true_test[:, 0].std()), "std_w": float(true_test[:, 1].std())}


def split_record(data, config: TrainConfig, train_idx: torch.Tensor, test_idx: torch.Tensor) -> dict:
    """The split as the model card states it."""
    method = ("seeded random permutation of all samples, first test_fraction held out" if config.holdout == "random"
              else "whole recordings in a seeded order until test_fraction of the samples are held out")
    record = {"method": method, "train": len(train_idx), "test": len(test_idx), "seed": config.seed}
    if config.holdout == "runs":
        record["test_sources"] = sorted({int(i) for i in np.asarray(data.origin)[test_idx.numpy()]})
    return record


@dataclass
class Ensemble:
    first: Result              # member 1; its calibration carries the ensemble's scale
    others: list[PolicyNet]    # members 2..N
    card: dict                 # the model card's ensemble section


def train_ensemble(data, config: TrainConfig, members: int,
                   on_epoch: Callable[[Epoch], None] | None = None) -> Ensemble:
    """`members` networks, member i trained exactly as `train` alone with seed config.seed + i
    (so member 1 is the single model of the same config, bit for bit), and the spread of all
    of them at the calibration quantile of member 1's held-out split: the ensemble's u scale.
    Members 2..N saw up to 80% of those held-out scans in training, which makes the spread
    there smaller and so the scale, if anything, cautious."""
    if members < 2:
        raise ValueError(f"an ensemble needs at least 2 members, got {members}")
    results = [train(data, replace(config, seed=config.seed + i), on_epoch) for i in range(members)]
    _, test_idx = held_out(data, config, torch.Generator().manual_seed(config.seed))
    held = torch.from_numpy(np.ascontiguousarray(data.x))[test_idx]
    spread = np.array([r[4] for r in summarize(ensemble_forward_batch([r.net for r in results], held))])
    first = replace(results[0], calibration=replace(results[0].calibration,
                                                    ensemble_at_quantile=ensemble_quantile(spread)))
    card = {"members": members, "seeds": [config.seed + i for i in range(members)],
            "weights_sha256": [r.weights_sha256 for r in results],
            "scale": "members' spread hypot(sigma_v, sigma_w) at the 90th percentile of member 1's held-out split"}
    return Ensemble(first, [r.net for r in results[1:]], card)


def model_card(result: Result, data, config: TrainConfig, name: str, command: str) -> dict:
    """The card save_model stores with the weights (it adds architecture and parameters)."""
    return {
        "name": name,
        "data": {"sha256": data.sha256(), "samples": len(data), "sources": data.sources,
                 "extraction": data.report.as_dict(),
                 "hash_of": "inputs float32 (N, beams) bytes + labels float32 (N, 2) bytes"},
        "metrics": {**result.metrics, "train_samples": result.split["train"], "test_samples": result.split["test"]},
        "training": {**asdict(config), "loss": "mse", "optimizer": "adam", "split": result.split,
                     "loss_curve": [[e.train_mse, e.test_mse] for e in result.curve],
                     "loss_curve_columns": ["train_mse (dropout on, mean over batches)", "test_mse"],
                     "wall_s": round(result.wall_s, 2), "weights_sha256": result.weights_sha256,
                     "parameters": parameter_count(result.net)},
        "versions": {"python": platform.python_version(), "torch": torch.__version__, "numpy": np.__version__,
                     "machine": f"{platform.machine()}, {os.cpu_count()} CPUs"},
        "command": command,
        **({"uncertainty": result.calibration.as_card(DEFAULT_ESTIMATOR)} if result.calibration else {}),
    }


class ConsoleProgress:
    """on_epoch for a person: a tqdm bar with the running losses on a TTY, a line every
    tenth of the run otherwise (logs, CI)."""

    def __init__(self, epochs: int, stream=None, label: str = "train"):
        self.stream = stream or sys.stderr
        self.epochs = epochs
        self.bar = None
        if self.stream.isatty():
            from tqdm import tqdm
            self.bar = tqdm(total=epochs, desc=label, unit="epoch", file=self.stream, dynamic_ncols=True)

    def __call__(self, e: Epoch) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(f"train {e.train_mse:.5f} test {e.test_mse:.5f}")
            self.bar.update(1)
            if e.epoch == e.epochs:
                self.bar.close()
        elif e.epoch == e.epochs or e.epoch % max(1, e.epochs // 10) == 0:
            print(f"epoch {e.epoch:4d}/{e.epochs}  train mse {e.train_mse:.5f}  test mse {e.test_mse:.5f}",
                  file=self.stream, flush=True)


def summary_line(result: Result) -> str:
    m = result.metrics
    return (f"train mse {m['train_mse']:.5f}  test mse {m['test_mse']:.5f}  R^2 v {r2_text(m, 'v')}  "
            f"R^2 w {r2_text(m, 'w')}  ({result.split['train']}/{result.split['test']} samples, "
            f"{len(result.curve)} epochs in {result.wall_s:.1f} s)")
