"""wary pretrain: the driver for any building, taught in many generated ones.

The seed's study trains in one world, and a model taught there is safe and useless in a
building it never saw: its u is high everywhere and it crawls, or pushes at what is in front of
it. A network of the same architecture and recipe taught on many buildings drives them. This
command makes that network, the model `wary up` runs (models/driver.pt):

1. **A corpus of generated buildings in several styles** (STYLES: the generator's apartments,
   corridors, open plans, rooms of legs and thin posts, tight clutter; worlds/params.py), plus
   the seed's training world. In each, the scripted expert drives some runs, its mirror image
   some (the other way round a circuit), and a simulated teleop person some: every scan is
   labelled with the scripted expert's command, so the people widen the states seen and never
   the labels taught.
2. **DAgger on the corpus** (Ross et al. 2011): a broad network drives every world itself and
   the expert labels where it went, the states a learner's own mistakes lead to; the driver is
   trained, from scratch, on everything. The learner is the reference network of
   `--learner-from` (by default models/seed-phase2.5.pt's, which `wary reference` taught on the
   training world and 35 generated apartments: a network of the driver's architecture that
   already drives), so no round of training is spent on making one; `--learner-from none`
   trains one on (1) first.
3. **Its reference network**: a second network of the same recipe on the same corpus with
   another seed, the reference of u `reference` (navpolicy/reference.py): where the two
   disagree, the command is likely wrong. The scales are measured on the corpus's held-out runs (navpolicy/carry.py).

The generator seeds start at FIRST_WORLD, far from those any other command draws; no world of
the held-out judge (worlds/README.md) is ever taught.

  wary pretrain --out models/driver.pt               # the shipped driver (models/README.md)
  wary pretrain --out /tmp/d.pt --quick              # the pipeline in a couple of minutes
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from dataclasses import asdict, dataclass, fields, replace
from pathlib import Path

from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.places import add_overwrite_arg

# Generator seeds of the corpus: far past every seed another command draws worlds from
# (calibrate, stress and the study 0-6, reference 5-39, reference_study --judge 1000-1004).
FIRST_WORLD = 5000


def corpus_styles() -> dict:
    """The generator's parameters of each style the corpus holds, by name."""
    from worlds.params import IndoorParams

    return {
        "apartment": IndoorParams(),
        "corridors": IndoorParams(width=(6.0, 9.0), rooms=(3, 6), corridor_probability=1.0,
                                  corridor_width=(0.8, 1.2)),
        "open_plan": IndoorParams(width=(7.0, 10.0), depth=(5.0, 8.0), rooms=(1, 2), clutter_density=(0.4, 0.9)),
        "legs": IndoorParams(clutter_mix=(0.15, 0.25, 0.6), clutter_density=(0.4, 0.8),
                             cylinder_radius=(0.03, 0.12)),
        "tight": IndoorParams(door_width=(0.5, 0.65), clutter_density=(0.7, 1.0), box_side=(0.12, 0.4)),
    }


@dataclass(frozen=True)
class PretrainConfig:
    """The pretraining recipe; the defaults made models/driver.pt."""
    worlds_per_style: int = 10    # generated worlds of each style in the corpus
    scripted_runs: int = 2        # runs a world the scripted expert drives
    mirrored_runs: int = 1        # runs a world the expert's mirror image drives
    person_runs: int = 1          # runs a world the simulated teleop person drives
    dagger_runs: int = 2          # runs a world the round-0 driver drives, the expert labelling
    ticks: int = 300              # scans a run (5 Hz: 60 s)
    keep_every: int = 2           # keep one scan in this many: neighbours 0.2 s apart teach the same
    epochs: int = 20              # each network's epochs
    batch_size: int = 256
    lr: float = 2e-3
    seed: int = 0                 # the driver's weights, masks, split; spawns and the person
    reference_seed: int = 1       # the reference network's
    learner_from: str = "models/seed-phase2.5.pt"   # whose reference network drives the DAgger runs ("none": train one)
    # What unfamiliar surroundings add to u's e (navpolicy/reference.py's step). A one-world
    # model must slow down where it was not taught; a driver taught on many buildings is
    # judged by its reference network's disagreement alone, its familiarity published beside u.
    novelty_step: float = 0.0

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            if f.type == "str":
                continue
            least = 1 if f.name in ("ticks", "keep_every", "epochs", "batch_size", "worlds_per_style") else 0
            if f.type == "float":
                if not (value > 0 or (f.name == "novelty_step" and value == 0)):
                    raise ValueError(f"--{f.name.replace('_', '-')} must be positive, not {value}")
            elif not (isinstance(value, int) and value >= least):
                raise ValueError(f"--{f.name.replace('_', '-')} must be an integer of at least {least}, not {value!r}")
        if self.scripted_runs + self.mirrored_runs + self.person_runs < 1:
            raise ValueError("the expert must drive at least one run a world (--scripted-runs, --mirrored-runs, "
                             "--person-runs)")

    @classmethod
    def quick(cls) -> "PretrainConfig":
        return cls(worlds_per_style=1, scripted_runs=1, mirrored_runs=0, person_runs=1, dagger_runs=1,
                   ticks=100, epochs=2)


class NetDriver:
    """A network driving: its command (dropout off) for each scan."""

    def __init__(self, net):
        self.net = net

    def __call__(self, ranges):
        import torch

        from common.robot import RANGE_MIN
        from navpolicy.network import deterministic_forward
        from navpolicy.preprocess import preprocess

        x = torch.from_numpy(preprocess(ranges[None, :], RANGE_MIN, self.net.prep))
        with torch.no_grad():
            v, w = deterministic_forward(self.net, x)[0].tolist()
        return v, w


def corpus_worlds(config: PretrainConfig, folder: Path) -> list[tuple[str, str]]:
    """(name, MJCF path) of every world taught: the training world, then each style's."""
    from worlds.generate import write_world

    out = [("turtlebot3_world", "turtlebot3_world")]
    for k, (style, params) in enumerate(corpus_styles().items()):
        for i in range(config.worlds_per_style):
            seed = FIRST_WORLD + 100 * k + i
            out.append((f"{style}_{seed}", str(write_world(seed, folder / f"{style}_{seed}.xml", params))))
    return out


def expert_runs(world: str, config: PretrainConfig, salt: int) -> list:
    """The expert's, its mirror's and the person's runs in one world: [(scans, labels)]."""
    from common.robot import RANGE_MAX, RANGE_MIN
    from navsim.core import ANGLE_INCREMENT, ANGLE_MIN
    from services.expert.person import PersonLikeExpert
    from wary.states import expert_drive

    base = 10_000 * salt + 100 * config.seed
    runs = [expert_drive(world, base + k, config.ticks) for k in range(config.scripted_runs)]
    runs += [expert_drive(world, base + 20 + k, config.ticks, mirrored=True) for k in range(config.mirrored_runs)]
    for k in range(config.person_runs):
        person = PersonLikeExpert(seed=base + 40 + k)
        runs.append(expert_drive(world, base + 40 + k, config.ticks, driver=lambda r, p=person: p.command(
            r, ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX)))
    return [(s[::config.keep_every], y[::config.keep_every]) for s, y in runs]


def learner_runs(world: str, config: PretrainConfig, salt: int, net) -> list:
    from wary.states import expert_drive

    base = 10_000 * salt + 100 * config.seed + 60
    runs = [expert_drive(world, base + k, config.ticks, driver=NetDriver(net)) for k in range(config.dagger_runs)]
    return [(s[::config.keep_every], y[::config.keep_every]) for s, y in runs if len(s)]


def as_dataset(runs: list, names: list[str]):
    """The runs as one Dataset, each run its own source, so that whole runs are held out."""
    import numpy as np

    from common.robot import RANGE_MIN
    from navpolicy.dataset import Dataset
    from navpolicy.preprocess import Preprocessing, preprocess

    prep = Preprocessing()
    x = preprocess(np.concatenate([s for s, _ in runs]), RANGE_MIN, prep)
    y = np.concatenate([labels for _, labels in runs]).astype(np.float32)
    origin = np.concatenate([np.full(len(s), i, np.int32) for i, (s, _) in enumerate(runs)])
    n = len(y)
    sources = [{"path": name, "samples": len(s)} for name, (s, _) in zip(names, runs)]
    return Dataset(x, y, np.full(n, np.nan, np.float32), np.arange(n), np.zeros(n), origin, sources, prep)


# A network whose every output is the same constant has collapsed (its ReLUs died in
# training: seen once, the first reference network of the corpus, seed 1 at lr 2e-3, a constant command
# for every scan); its spread of commands over the held-out scans is then 0.
COLLAPSED_BELOW = 1e-3
# Seeds tried past the first when a network collapses: seed + SEED_STRIDE k.
RETRIES, SEED_STRIDE = 3, 100


def collapsed(net, x) -> bool:
    """Whether the network gives the same command for every scan of x (preprocessed)."""
    import torch

    from navpolicy.network import deterministic_forward

    with torch.no_grad():
        out = deterministic_forward(net, torch.from_numpy(x[:2000]))
    return bool(out.std(dim=0).max() < COLLAPSED_BELOW)


def fit(data, config: PretrainConfig, seed: int, what: str):
    """(Result, TrainConfig) of a network trained on `data`; a collapsed one is trained again
    with the next seed (the TrainConfig says which seed made the one returned)."""
    from navpolicy.training import ConsoleProgress, TrainConfig, train

    for attempt in range(RETRIES + 1):
        train_config = TrainConfig(epochs=config.epochs, batch_size=config.batch_size, lr=config.lr,
                                   seed=seed + SEED_STRIDE * attempt, holdout="runs")
        print(f"wary pretrain: training {what} on {len(data)} scans ({config.epochs} epochs, seed "
              f"{train_config.seed}) ...", file=sys.stderr, flush=True)
        result = train(data, train_config, on_epoch=ConsoleProgress(config.epochs, label=what))
        if not collapsed(result.net, data.x):
            return result, train_config
        print(f"wary pretrain: {what} collapsed (the same command for every scan): again with another seed",
              file=sys.stderr, flush=True)
    raise CommandError(f"{what} collapsed with seeds {seed}..{train_config.seed}: try another --seed or a lower --lr")


def collect(config: PretrainConfig, worlds: list, learner=None) -> tuple[list, list]:
    """(runs, their names) of every world: the experts', or with `learner` the learner's."""
    import torch

    from common.progress import Progress

    # One scan at a time: one thread is several times faster than two on a busy host.
    torch.set_num_threads(1)

    progress = Progress("dagger rollouts" if learner is not None else "expert corpus", len(worlds), "worlds")
    runs, names = [], []
    for salt, (name, path) in enumerate(worlds):
        these = expert_runs(path, config, salt) if learner is None else learner_runs(path, config, salt, learner)
        runs += these
        names += [f"{name} {'learner' if learner is not None else 'expert'} run {k}" for k in range(len(these))]
        progress.step(note=name)
    return runs, names


def learner_net(config: PretrainConfig):
    """The network that drives the DAgger runs, when another file gives it (else None)."""
    from navpolicy.inference import ModelError, load

    if config.learner_from == "none":
        return None
    from wary.compose import ROOT

    path = Path(config.learner_from)
    # The default names the shipped file: found from any folder a user runs in.
    path = path if path.exists() or path.is_absolute() else ROOT / path
    try:
        model = load(path)
    except ModelError as exc:
        raise UsageError(f"--learner-from: {exc}") from None
    if model.reference is None:
        raise UsageError(f"--learner-from {config.learner_from} holds no reference network: name a file "
                         f"`wary reference` or `wary pretrain` wrote, or none")
    return model.reference


def pretrain(config: PretrainConfig, out: str, name: str, command: str) -> str:
    """Write the driver's model file; returns its sha256."""
    import torch

    from navpolicy.carry import ReferenceSource, carry
    from navpolicy.modelfile import save_model
    from navpolicy.reference import ReferenceConfig
    from navpolicy.training import model_card, summary_line

    threads = torch.get_num_threads()
    learner = learner_net(config)
    with tempfile.TemporaryDirectory(prefix="wary-pretrain-") as folder:
        worlds = corpus_worlds(config, Path(folder))
        runs, names = collect(config, worlds)
        if config.dagger_runs and learner is None:
            learner = fit(as_dataset(runs, names), config, config.seed, "round 0")[0].net
        if config.dagger_runs:
            more, more_names = collect(config, worlds, learner=learner)
            runs, names = runs + more, names + more_names
    torch.set_num_threads(threads)
    data = as_dataset(runs, names)
    driver, train_config = fit(data, config, config.seed, "the driver")
    second, reference_config = fit(data, config, config.reference_seed, "its reference network")
    corpus = {"worlds": [w for w, _ in worlds], "styles": list(corpus_styles()), "first_world": FIRST_WORLD,
              "samples": len(data), "recipe": asdict(config)}
    card = {**model_card(driver, data, train_config, name, command), "pretraining": corpus}
    source = ReferenceSource(second.net, {"corpus": corpus, "training": {
        "epochs": config.epochs, "seed": reference_config.seed, "batch_size": config.batch_size, "lr": config.lr,
        "test_mse": second.metrics["test_mse"], "weights_sha256": second.weights_sha256}})
    card, reference = carry(source, driver, data, train_config, card,
                            ReferenceConfig(step_height=config.novelty_step))
    sha = save_model(out, driver.net, card, driver.novelty_reference, [], reference)
    print(f"wary pretrain: {summary_line(driver)}\nwary pretrain: wrote {out} ({name}, sha256 {sha})")
    return sha


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", required=True, metavar="FILE", help="the model file to write")
    add_overwrite_arg(p, "--out's model")
    p.add_argument("--name", help="the model's name, published as policy.model (default: the file's stem)")
    p.add_argument("--quick", action="store_true", help="a corpus of 5 small worlds and 2 epochs: the pipeline in "
                                                         "minutes, not a driver")
    for f in fields(PretrainConfig):
        kind = {"float": float, "int": int, "str": str}[f.type]
        p.add_argument(f"--{f.name.replace('_', '-')}", type=kind, default=None, help=f"default {f.default}")


def run(args: argparse.Namespace) -> int:
    from wary.places import MODEL_BYTES, check_output_place, refuse_writing_over_inputs
    from wary.train import command_line

    given = {f.name: getattr(args, f.name) for f in fields(PretrainConfig) if getattr(args, f.name) is not None}
    try:
        config = replace(PretrainConfig.quick() if args.quick else PretrainConfig(), **given)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    # The file holds the corpus's scan cells for the novelty (models/driver.pt: 9 MB).
    check_output_place(args.out, folder=False, need_bytes=8 * MODEL_BYTES, overwrite=args.overwrite)
    refuse_writing_over_inputs([config.learner_from], [args.out])
    try:
        pretrain(config, args.out, args.name or Path(args.out).stem, command_line())
    except KeyboardInterrupt as exc:
        raise Interrupted(signal_of(exc), f"nothing written: {args.out} is written only once training ends") from None
    return 0
