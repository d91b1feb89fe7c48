"""Inference, the one path: a model file in, commands, u and u's components out, batched.

    predictor = Predictor.load("models/seed-phase2.5.pt", estimator="combined", seed=0)
    p = predictor.predict(scans, range_min)          # scans (B, beams) as the LiDAR gave them
    p.commands  (B, 2) v, w     p.sigma (B, 2)    p.u (B,) or None (--deterministic)
    p.components  {"u_mc", "collapsed", "novelty", "sensor", "reference_gap", "band_v", "band_w"}:
                  each (B,), present where the estimator and the model file give it

The policy service (a Zenoh shell over this), `wary stress`, `wary calibrate`, `wary bench`
and the study's offline questions all infer through a Predictor; model files are read here
(navpolicy/modelfile.py `load_model`) and, for writing, by the commands that edit them.

What a prediction is (navpolicy/uncertainty.py for each estimator's u):
- the command is the mean of T MC-dropout passes (`mc`, `novelty`, `combined`, `reference`),
  the mean of an ensemble's members (`ensemble`), or one pass with dropout off
  (`deterministic`: sigma 0, u None, no components);
- u is the estimator's, a collapsed state's raised to the matrix's high threshold (not
  under `ensemble`: independently trained members share no dead representation);
- the bands (navpolicy/conformal.py) come from the card's `conformal` section for the
  command's source; a model without one, or with a bad one, predicts without bands and
  `band_problem` says why in one line.

Masks: one generator for the predictor (mask_rng(seed)), or under `robots=` one stream per
robot (robot_stream(seed, name), or mask_rng(SEED) for a robot given its own seed), so a
robot's results are those it gets alone whatever shares its batch (tests/test_policy_fleet.py);
a row's result does not depend on its batch's size either (network.rows_alike, MIN_ROWS).
"""
from __future__ import annotations

import os
import secrets
from dataclasses import dataclass, field

import numpy as np
import torch

from navpolicy.conformal import Bands
from navpolicy.ensemble import ensemble_forward_batch
from navpolicy.mc_dropout import mask_rng, mc_forward_batch, robot_stream
from navpolicy.modelcard import DEFAULT_MODEL, estimator_problem
from navpolicy.modelfile import Model, ModelError, load_model
from navpolicy.network import deterministic_forward, summarize
from navpolicy.preprocess import preprocess
from navpolicy.reference import reference_gap, step_cells, unfamiliarity
from navpolicy.uncertainty import ESTIMATORS, collapsed_states, publish_u, raise_collapsed, scan_cells

__all__ = ["DEFAULT_MODEL", "Model", "ModelError", "Prediction", "Predictor", "available", "check_estimator", "load",
           "mask_rng"]


def load(path: str | os.PathLike | None = None, sha256: str | None = None) -> Model:
    """The model file at `path` (the shipped default when None), checked (ModelError)."""
    return load_model(DEFAULT_MODEL if path is None else path, sha256)


def check_estimator(requested: str, model: Model) -> str:
    """`requested`, checked against `model`: ModelError when the model lacks what it needs."""
    problem = estimator_problem(requested, model.name, model.path, calibrated=model.calibration is not None,
                                reference=model.reference is not None, ensemble=bool(model.members))
    if problem is not None:
        raise ModelError(problem)
    return requested


def bands_of(model: Model, source: str) -> tuple[Bands | None, str | None]:
    """(the card's bands for command source `source`, None) or (None, why there are none)."""
    section = model.card.get("conformal")
    if section is None:
        return None, f"model {model.name} has no conformal calibration (`wary conformal` adds one): no bands"
    try:
        bands = Bands.from_card(section["sources"][source])
        if bands.normaliser == "reference_gap" and model.reference is None:
            raise ValueError("its normaliser is the reference gap and the file holds no reference network")
        if section["weights_sha256"] != calibrated_weights(model):
            raise ValueError("it was fitted for other weights (the network or its reference changed since "
                             "`wary conformal`)")
    except (KeyError, TypeError, ValueError) as exc:
        detail = f"no {exc} entry" if isinstance(exc, KeyError) else str(exc)
        return None, f"model {model.name}: bad conformal calibration for {source} commands ({detail}): no bands"
    return bands, None


def calibrated_weights(model: Model) -> dict:
    """The weights a conformal calibration holds for: the network's and its reference's
    (navpolicy.training.weights_sha256), recorded by `wary conformal` and checked here, so a
    file given a new reference network (or new weights) under an old card loses its bands."""
    from navpolicy.training import weights_sha256
    return {"policy": weights_sha256(model.net),
            "reference": None if model.reference is None else weights_sha256(model.reference)}


@dataclass
class Prediction:
    commands: np.ndarray                 # (B, 2) float64: v, w
    sigma: np.ndarray                    # (B, 2) the spread of the passes (0 deterministic)
    u: np.ndarray | None                 # (B,) the estimator's; None deterministic
    components: dict[str, np.ndarray] = field(default_factory=dict)

    def rows(self) -> list[tuple[float, float, float, float, float | None]]:
        """(v, w, sigma_v, sigma_w, u) a scan, as Python floats (u None when deterministic)."""
        u = [None] * len(self.commands) if self.u is None else self.u.tolist()
        return [(v, w, sv, sw, ui) for (v, w), (sv, sw), ui in zip(self.commands.tolist(), self.sigma.tolist(), u)]

    def fields(self, i: int) -> dict:
        """Scan i's components as a message's fields (Python types)."""
        return {k: (bool(v[i]) if v.dtype == bool else float(v[i])) for k, v in self.components.items()}


class Predictor:
    """A model file's network and estimator, its mask streams, and its bands."""

    def __init__(self, model: Model, estimator: str = "mc", samples: int = 20, seed: int | None = None,
                 deterministic: bool = False, robot_seeds: dict[str, int] | None = None):
        self.estimator = check_estimator(estimator, model)
        self.samples = 1 if deterministic else samples
        self.deterministic = deterministic
        self.seed = seed if seed is not None else secrets.randbits(63)
        self.rng = mask_rng(self.seed)
        self.robot_seeds = dict(robot_seeds or {})
        self.streams: dict[str, np.random.Generator] = {}    # robot -> its own masks
        self._install(model)

    @classmethod
    def load(cls, path: str | os.PathLike | None = None, sha256: str | None = None, **options) -> "Predictor":
        return cls(load(path, sha256), **options)

    def _install(self, model: Model) -> None:
        self.model = model
        self.source = "ensemble" if self.estimator == "ensemble" else "mc"
        self.bands, self.band_problem = (None, None) if self.deterministic else bands_of(model, self.source)

    def swap(self, model: Model) -> None:
        """Take `model` (same estimator, masks go on); ModelError if it lacks the estimator."""
        check_estimator(self.estimator, model)
        self._install(model)

    # -- masks ---------------------------------------------------------------------------
    def masks(self, robots: list[str] | None = None):
        """The predictor's one generator, or one stream per robot of `robots`."""
        if robots is None:
            return self.rng
        for robot in robots:
            if robot not in self.streams:
                seed = self.robot_seeds.get(robot)
                self.streams[robot] = robot_stream(self.seed, robot) if seed is None else mask_rng(seed)
        return [self.streams[robot] for robot in robots]

    # -- inference -----------------------------------------------------------------------
    def warm_up(self) -> None:
        """One pass over the scan of a 3 m square room, with masks of its own. A process's first
        pass costs 4-10 times a later one (20-51 against 5 ms on 2 AMD EPYC cores), and more
        than the arbiter's deadline on a busy machine: paid here, before the first scan, it
        cannot turn that scan's command into a stale stop. A scan of one range takes a shorter
        path and warms less. The mask streams are untouched, so a seeded predictor answers
        the same with or without it."""
        bearing = np.linspace(0.0, 2 * np.pi, self.model.net.config.beams, endpoint=False)
        room = 1.5 / np.maximum(np.abs(np.cos(bearing)), np.abs(np.sin(bearing)))
        self.predict(room[None].astype(np.float32), [0.12], rng=mask_rng(0))

    def prepare(self, scans: np.ndarray, range_min) -> torch.Tensor:
        """Scans (B, beams) as the LiDAR gave them -> the network's input (B, beams)."""
        return torch.from_numpy(preprocess(scans, range_min, self.model.net.prep))

    def passes(self, x: torch.Tensor, robots: list[str] | None = None, rng=None) -> torch.Tensor:
        """(B, T, 2): T MC-dropout passes of each preprocessed scan (masks: `rng` when given,
        else the predictor's), or each ensemble member's output under `ensemble`."""
        if self.estimator == "ensemble":
            return ensemble_forward_batch(self.model.members, x)
        return mc_forward_batch(self.model.net, x, self.samples, self.masks(robots) if rng is None else rng)

    def summary(self, x: torch.Tensor, robots: list[str] | None = None, rng=None) -> np.ndarray:
        """(B, 5) v, w, sigma_v, sigma_w, hypot(sigma) of each scan's passes (network.summarize)."""
        return np.array(summarize(self.passes(x, robots, rng)), dtype=np.float64).reshape(-1, 5)

    def predict(self, scans: np.ndarray, range_min, robots: list[str] | None = None, rng=None) -> Prediction:
        """Each scan's command, u and components, in one batched pass."""
        scans = np.asarray(scans)
        nan_share = np.array([float(np.isnan(r).mean()) for r in scans])
        return self.predict_prepared(self.prepare(scans, range_min), nan_share, robots, rng)

    def predict_prepared(self, x: torch.Tensor, nan_share, robots: list[str] | None = None, rng=None) -> Prediction:
        """predict for preprocessed scans x (B, beams) and each one's share of NaN beams."""
        if self.deterministic:
            commands = np.array(deterministic_forward(self.model.net, x).tolist(), dtype=np.float64)
            return Prediction(commands.reshape(-1, 2), np.zeros((len(commands), 2)), None)
        out = self.summary(x, robots, rng)
        return self.judge(x, nan_share, out[:, :2], out[:, 2:4], out[:, 4])

    def judge(self, x: torch.Tensor, nan_share, commands: np.ndarray, sigma: np.ndarray, spread: np.ndarray,
              estimator: str | None = None) -> Prediction:
        """The Prediction of passes whose mean is `commands` (B, 2), spread per component
        `sigma` (B, 2) and hypot(sigma) `spread` (B,) (any float dtype, kept), by `estimator`
        (the predictor's when None)."""
        estimator = estimator or self.estimator
        model, cal = self.model, self.model.calibration
        ensemble = estimator == "ensemble"
        collapsed = np.zeros(len(spread), bool) if ensemble else collapsed_states(model.net, x, spread, cal)
        components: dict[str, np.ndarray] = {}
        if not ensemble:
            components.update(u_mc=spread, collapsed=np.asarray(collapsed, bool))
        novelty = sensor = gap = None
        if cal is not None:
            cells = scan_cells(x.numpy(), cal.config.cell)
            # `novelty` is the distance the estimator's u reads: the reference's step may read
            # another (heading-free) one than the cells the other estimators compare.
            novelty = model.step_novelty.distance(step_cells(cells, model.reference_scales.config)) \
                if estimator == "reference" else model.novelty.distance(cells)
            sensor = cal.sensor_score(x.numpy(), nan_share)
            components.update(novelty=novelty, sensor=sensor)
        need_gap = estimator == "reference" or (self.bands is not None and self.bands.normaliser == "reference_gap")
        if need_gap and model.reference is not None:
            gap = reference_gap(model.reference, x, commands)
            if estimator == "reference":
                components["reference_gap"] = gap
                components["familiarity"] = 1.0 - unfamiliarity(novelty, model.reference_scales)
        u = raise_collapsed(publish_u(estimator, spread, novelty, sensor, cal, gap, model.reference_scales), collapsed)
        if self.bands is not None:
            norm = self.band_normaliser(x, commands, spread, self.bands.normaliser, gap)
            components["band_v"], components["band_w"] = self.bands.half_widths(norm)
        return Prediction(commands, sigma, u, components)

    def band_normaliser(self, x: torch.Tensor, commands: np.ndarray, spread: np.ndarray, kind: str,
                        gap: np.ndarray | None = None) -> np.ndarray:
        """(B,) what the bands scale with: the commands' reference gap (`reference_gap`;
        `gap` when already computed) or the passes' spread (`spread`)."""
        if kind == "spread":
            return np.asarray(spread, dtype=np.float64)
        return reference_gap(self.model.reference, x, commands) if gap is None else gap

    def every_estimator(self, scans: np.ndarray, range_min, rng=None) -> dict[str, Prediction]:
        """Each estimator the model gives, on the same MC passes (`wary calibrate`): its own
        predictor's judgement of them; `ensemble` from its members' pass."""
        x = self.prepare(scans, range_min)
        nan_share = np.isnan(np.asarray(scans)).mean(axis=1)
        out = np.array(summarize(mc_forward_batch(self.model.net, x, self.samples, self.rng if rng is None else rng)))
        results = {}
        for name in available(self.model):
            judge = self.like(name)
            own = np.array(summarize(judge.passes(x))) if name == "ensemble" else out
            results[name] = judge.judge(x, nan_share, own[:, :2], own[:, 2:4], own[:, 4])
        return results

    def like(self, estimator: str) -> "Predictor":
        """A predictor of the same model and masks for another estimator."""
        other = Predictor.__new__(Predictor)
        other.__dict__.update(self.__dict__)
        other.estimator = check_estimator(estimator, self.model)
        other._install(self.model)
        return other


def available(model: Model) -> tuple[str, ...]:
    """The estimators `model`'s file holds what they need for."""
    return tuple(e for e in ESTIMATORS if (e == "mc" or model.calibration is not None)
                 and (e != "ensemble" or model.members) and (e != "reference" or model.reference is not None))
