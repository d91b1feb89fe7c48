"""The pool's tasks: one stack run, a fleet of runs, one training (wary/campaign/pool.py runs them).

Each is a frozen dataclass (picklable, its repr its parameters) whose `run` executes in a
worker process. Both give what they would give run alone: a StackRun is `wary.stack.one_run`
(a stack of its own on a private rendezvous socket, every seed from its StackConfig), a
Training is `navpolicy.training.train` (seeded, a fixed thread count: the same weights bit
for bit as `wary train` with the same data and config).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from wary.stack import StackConfig


@dataclass(frozen=True)
class StackRun:
    """One run of the stack to its duration; its folder holds the logs, summary.json, run.mcap.

    Result: the run's summary figures (wary/summary.py) and `wall_s`."""
    name: str
    config: StackConfig
    folder: Path

    def run(self, folder: Path | None) -> dict:
        from wary.stack import one_run

        result = one_run(self.config, folder)
        return {**result.figures, "wall_s": round(result.wall_s, 3)}


@dataclass(frozen=True)
class FleetRun:
    """Several rows in one fleet stack (`wary.stack.fleet.fleet_run`: one --fleet sim, policy,
    safety and arbiter; a recorder each), row `names[i]` into `<folder>/<names[i]>`; each
    row's figures are those of its StackRun, bit for bit (tests/test_fleet_stack.py).

    Result: {"runs": {name: that row's summary figures and `wall_s` (the fleet's)}}."""
    name: str
    names: tuple[str, ...]
    configs: tuple[StackConfig, ...]
    folder: Path

    def run(self, folder: Path | None) -> dict:
        from wary.stack.fleet import fleet_run

        results = fleet_run(list(self.configs), [folder / n for n in self.names], folder)
        for name, result in zip(self.names, results):
            if not result.ok or not result.recording.exists():
                raise RuntimeError(f"the fleet's run {name} failed ({result.failure or result.exit_codes}); "
                                   f"its logs are in {folder}")
        return {"runs": {name: {**r.figures, "wall_s": round(r.wall_s, 3)} for name, r in zip(self.names, results)}}


@dataclass(frozen=True)
class Training:
    """One model trained by the seed's recipe on `inputs` (recordings, folders of them, .npz
    datasets, as `wary train` takes them) and saved to `out` (atomically, with its card).

    Result: the model's path, file and weights sha256, samples, metrics and `wall_s`.
    `config` is a navpolicy.training.TrainConfig (None: the seed's recipe), `extract` a
    navpolicy.dataset.ExtractOptions (None: its defaults). The model carries the reference
    network of `reference_from` (None: the shipped model's) unless `no_reference`, as
    `wary train` does."""
    name: str
    inputs: tuple[str, ...]
    out: Path
    config: object = None
    extract: object = None
    model_name: str | None = None     # the model's name on the bus (None: the file's stem)
    command: str = "wary campaign"    # recorded in the card
    cache: str | None = None          # extraction cache (None: navpolicy.dataset's default)
    folder: None = None               # the model file is written atomically by save_model
    reference_from: str | None = None  # the model file whose reference network it carries (None: the shipped)
    no_reference: bool = False        # carry none

    def run(self, folder: None) -> dict:
        from navpolicy import dataset
        from navpolicy.carry import carry, reference_source
        from navpolicy.modelcard import DEFAULT_MODEL
        from navpolicy.modelfile import save_model
        from navpolicy.network import NetConfig
        from navpolicy.training import TrainConfig, model_card, train

        config = self.config or TrainConfig()
        data = dataset.load(list(self.inputs), self.extract or dataset.ExtractOptions(),
                            cache=self.cache or dataset.DEFAULT_CACHE)
        source = None if self.no_reference else reference_source(
            self.reference_from or DEFAULT_MODEL, NetConfig(), data.prep, explicit=self.reference_from is not None)[0]
        result = train(data, config)
        name = self.model_name or Path(self.out).stem
        card, judge = carry(source, result, data, config, model_card(result, data, config, name, self.command))
        sha = save_model(self.out, result.net, card, result.novelty_reference, (), judge)
        return {"model": str(self.out), "sha256": sha, "weights_sha256": result.weights_sha256,
                "samples": len(data), "metrics": result.metrics, "wall_s": round(result.wall_s, 3)}
