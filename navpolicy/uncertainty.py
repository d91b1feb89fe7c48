"""How unsure the policy is of a scan: several estimators, all on the arbiter's u scale.

- `mc` (the seed's): u = hypot(sigma_v, sigma_w) over T MC-dropout passes. It measures how
  much the masks move the output, not how far the scan is from the data: measured on the
  shipped model it is *lower* in worlds the model never saw (AUROC 0.38 to 0.42 against
  held-out states of the training world), though it ranks errors well inside that world.
- `novelty`: how far the scan is from every scan the model was trained on, the mean
  Euclidean distance to its k nearest training scans (preprocessed, min-pooled to cells of
  4 beams so an obstacle is never averaged away). The reference scans are stored in the
  model file at training time. It tells unfamiliar worlds apart almost perfectly.
- `combined`: the largest of the two, each divided by its value at the calibration quantile
  (the 90th percentile over the held-out split of the training data), and of the sensor's
  score. Any one alone raises u.
- `reference` (navpolicy/reference.py): a learned error estimate, the gap between the
  policy's command and a reference network's trained on a broad expert corpus, with MC
  spread, a novelty step and the sensor's score. It ranks the policy's own errors inside
  unfamiliar worlds, where the others do not. Needs a model file that holds a reference
  (`wary reference`).
- `ensemble` (Lakshminarayanan et al. 2017): N networks trained alike from N seeds, dropout
  off; the command is their mean and u their spread hypot(sigma_v, sigma_w), divided by its
  value at the calibration quantile. Needs a model file that holds the members
  (`wary train --ensemble N`).

The sensor's score says whether the scan looks like any the LiDAR gave in training: the
roughness of neighbouring in-range beams (median absolute difference: five times the range
noise doubles it), the share of neighbouring in-range beams with identical readings (a
stuck sector) and the share of NaN beams (none in training; 2% is allowed). Each is divided
by its largest value over the held-out split, so every training-like scan scores at most 1.
Distances to the training scans miss all three: noise and dropped beams move a scan by
less than the spread between training scans.

`novelty` and `combined` are published on the scale of the seed's matrix: a held-out
training-world state at the calibration quantile of the estimator's score gets u = 0.10
(the matrix's medium threshold), one 1.5 times beyond it u = 0.15 (high). The quantiles are
fitted when the model is trained and recorded in its card (`uncertainty`), so the matrix's
thresholds keep their meaning for any model.

A collapsed representation is an alarm, not confidence: when every hidden unit of the
deterministic pass is off, all T passes agree and MC dropout reports u near 0 exactly where
the network has nothing to go on. Such a state, or one whose MC u is below the floor the card
records (a tenth of the held-out split's 1st percentile), is `collapsed` and its u is raised
to the matrix's high threshold.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import torch

from common.contract import U_HIGH, U_MEDIUM  # the scale every estimator publishes on
from navpolicy.mc_dropout import mask_rng, mc_forward_batch
from navpolicy.modelcard import ESTIMATORS
from navpolicy.network import PolicyNet, summarize
from navpolicy.reference import ReferenceScales, reference_u

# Chosen by `wary calibrate` (README, "Uncertainty"): what a model trained now records.
DEFAULT_ESTIMATOR = "combined"
# The least a calibration quantile may be: far below any real spread or distance.
MIN_SCALE = 1e-6


@dataclass(frozen=True)
class NoveltyConfig:
    cell: int = 4            # beams min-pooled into one feature (360 beams -> 90)
    k: int = 5               # nearest training scans averaged
    quantile: float = 0.90   # held-out quantile that maps to U_MEDIUM
    floor_fraction: float = 0.1   # of the held-out 1st percentile of MC u: the collapse floor


def scan_cells(x: np.ndarray, cell: int) -> np.ndarray:
    """Preprocessed scans (B, beams) min-pooled into (B, beams // cell) float32."""
    x = np.asarray(x, dtype=np.float32)
    return x.reshape(x.shape[0], -1, cell).min(axis=2)


class NoveltyIndex:
    """Nearest-neighbour distance of scans to a fixed reference set of scan cells."""

    def __init__(self, reference: np.ndarray, k: int):
        self.reference = np.ascontiguousarray(reference, dtype=np.float32)
        self.k = min(k, len(self.reference))
        self._norms = (self.reference ** 2).sum(axis=1)

    def distance(self, cells: np.ndarray) -> np.ndarray:
        """(B,) mean distance of each row of cells (B, D) to its k nearest reference rows.

        One product a row: BLAS sums a (B, D) x (D, N) product in an order that depends on
        B, so a batched product would give a scan a distance (and a --fleet robot a u) that
        changes in the 7th digit with the scans beside it."""
        cells = np.asarray(cells, dtype=np.float32)
        products = np.concatenate([row @ self.reference.T for row in cells.reshape(len(cells), 1, -1)]) \
            if len(cells) else np.zeros((0, len(self.reference)), np.float32)
        sq = (cells ** 2).sum(axis=1)[:, None] - 2.0 * products + self._norms[None, :]
        nearest = np.partition(np.maximum(sq, 0.0), self.k - 1, axis=1)[:, :self.k]
        return np.sqrt(nearest).mean(axis=1).astype(np.float64)


def held_out_run_novelty(train_cells: np.ndarray, train_runs: np.ndarray, held_cells: np.ndarray,
                         held_runs: np.ndarray, k: int) -> np.ndarray | None:
    """(B,) each held-out row's novelty against the training rows of *other* runs; None when
    the training rows come from fewer than two runs (then no row has another run to be far from).

    A scan held out at random has a neighbour 0.2 s away in its own run, so the plain split's
    quantile is that of near-duplicates: every place of a world the robot was not driven
    through lies past it (measured after DAgger in a new world: the step full on 77-100% of
    the states from unused spawns). Leaving the run out asks how far a place the robot was not
    driven through lies from the rest of what it was taught."""
    if len(np.unique(train_runs)) < 2:
        return None
    out = np.empty(len(held_cells))
    for run in np.unique(held_runs):
        rows = held_runs == run
        out[rows] = NoveltyIndex(train_cells[train_runs != run], k).distance(held_cells[rows])
    return out


# NaN beams a training-like scan may have: the simulated LiDAR always returns a reading.
NAN_ALLOWANCE = 0.02
# The least repeat share a scan may score against (a held-out split with no repeats at all
# would otherwise make one coincidence an alarm).
REPEATS_ALLOWANCE = 0.02


def sensor_stats(x: np.ndarray) -> np.ndarray:
    """(B, 2): roughness and repeat share of neighbouring in-range beams of preprocessed scans."""
    x = np.asarray(x, dtype=np.float32)
    diff = np.abs(np.roll(x, -1, axis=1) - x)
    pair = (x < 1.0) & (np.roll(x, -1, axis=1) < 1.0)     # both beams within range (ring order)
    out = np.zeros((x.shape[0], 2))
    # Row by row: a median over the pairs of one scan (nanmedian over the batch costs 5x more).
    for i, (d, p) in enumerate(zip(diff, pair)):
        d = d[p]
        if d.size:
            out[i] = np.median(d), np.count_nonzero(d == 0) / d.size
    return out


@dataclass(frozen=True)
class Calibration:
    """What the card records: the quantiles that put each score on the matrix's scale."""
    mc_at_quantile: float
    novelty_at_quantile: float
    collapse_floor: float
    held_out: int
    config: NoveltyConfig = NoveltyConfig()
    roughness_max: float = MIN_SCALE
    repeats_max: float = REPEATS_ALLOWANCE
    ensemble_at_quantile: float | None = None     # a model file with ensemble members only

    def as_card(self, estimator: str) -> dict:
        extra = {} if self.ensemble_at_quantile is None else {"ensemble_at_quantile": self.ensemble_at_quantile}
        return {"estimator": estimator, "estimators": list(ESTIMATORS), **extra,
                "mc_at_quantile": self.mc_at_quantile, "novelty_at_quantile": self.novelty_at_quantile,
                "collapse_floor": self.collapse_floor, "held_out": self.held_out,
                "roughness_max": self.roughness_max, "repeats_max": self.repeats_max,
                "novelty": asdict(self.config),
                "fitted_on": "the training run's held-out split: novelty against the training split's scans"}

    def sensor_score(self, x: np.ndarray, nan_share: np.ndarray) -> np.ndarray:
        """(B,) how unlike the training LiDAR's scans each is: <= 1 for every held-out one."""
        stats = sensor_stats(x)
        return np.maximum.reduce([stats[:, 0] / self.roughness_max, stats[:, 1] / self.repeats_max,
                                  np.asarray(nan_share, dtype=np.float64) / NAN_ALLOWANCE])

    @classmethod
    def from_card(cls, card: dict) -> "Calibration":
        cal = cls(float(card["mc_at_quantile"]), float(card["novelty_at_quantile"]),
                  float(card["collapse_floor"]), int(card["held_out"]), NoveltyConfig(**card["novelty"]),
                  float(card["roughness_max"]), float(card["repeats_max"]),
                  None if card.get("ensemble_at_quantile") is None else float(card["ensemble_at_quantile"]))
        for name in ("mc_at_quantile", "novelty_at_quantile", "roughness_max", "repeats_max", "ensemble_at_quantile"):
            value = getattr(cal, name)
            if value is None:
                continue
            if not (math.isfinite(value) and value >= MIN_SCALE):
                raise ValueError(f"{name} must be a finite number >= {MIN_SCALE}, got {value}")
        if not (math.isfinite(cal.collapse_floor) and cal.collapse_floor >= 0):
            raise ValueError(f"collapse_floor must be a finite number >= 0, got {cal.collapse_floor}")
        return cal


@torch.inference_mode()
def hidden_collapsed(net: PolicyNet, x: torch.Tensor) -> np.ndarray:
    """(B,) True where every unit of the deterministic pass's hidden layer is off."""
    return (net.hidden(net.block2(net.block1(x))) <= 0).all(dim=1).numpy()


# Every hidden unit off makes the T passes agree, so u_mc is near zero exactly there: the
# hidden layer (one more forward pass) is only looked at for scans this close to the floor.
HIDDEN_CHECK_FACTOR = 10.0


def collapsed_states(net: PolicyNet, x: torch.Tensor, u_mc: np.ndarray,
                     calibration: "Calibration | None") -> np.ndarray:
    """(B,) True for a collapsed state: MC u at or below the card's floor, or every hidden
    unit of the deterministic pass off."""
    u_mc = np.asarray(u_mc)
    if calibration is None:
        return hidden_collapsed(net, x)
    collapsed = u_mc <= calibration.collapse_floor
    suspect = np.flatnonzero(u_mc <= HIDDEN_CHECK_FACTOR * calibration.collapse_floor)
    if suspect.size:
        collapsed[suspect] |= hidden_collapsed(net, x[torch.from_numpy(suspect)])
    return collapsed


def mc_u(net: PolicyNet, x: np.ndarray, samples: int, seed: int) -> np.ndarray:
    out = summarize(mc_forward_batch(net, torch.from_numpy(np.asarray(x, np.float32)), samples, mask_rng(seed)))
    return np.array([r[4] for r in out])


def fit(net: PolicyNet, x_train: np.ndarray, x_held: np.ndarray, seed: int,
        config: NoveltyConfig = NoveltyConfig(), samples: int = 20) -> tuple[np.ndarray, Calibration]:
    """(reference cells, calibration) of a trained net, from its training and held-out scans."""
    reference = scan_cells(x_train, config.cell)
    novelty = NoveltyIndex(reference, config.k).distance(scan_cells(x_held, config.cell))
    u = mc_u(net, x_held, samples, seed)
    floor = config.floor_fraction * float(np.quantile(u, 0.01))
    stats = sensor_stats(x_held)
    # A scale of zero (a network whose passes always agree) would divide by zero: such a net
    # is collapsed everywhere, which the hidden-layer check reports; its scores stay finite.
    return reference, Calibration(max(float(np.quantile(u, config.quantile)), MIN_SCALE),
                                  max(float(np.quantile(novelty, config.quantile)), MIN_SCALE),
                                  floor, len(x_held), config,
                                  max(float(stats[:, 0].max()), MIN_SCALE),
                                  max(float(stats[:, 1].max()), REPEATS_ALLOWANCE))


def ensemble_quantile(spread_held: np.ndarray, config: NoveltyConfig = NoveltyConfig()) -> float:
    """The ensemble's spread at the calibration quantile of held-out scans: its u = U_MEDIUM there."""
    return max(float(np.quantile(spread_held, config.quantile)), MIN_SCALE)


def publish_u(estimator: str, spread: np.ndarray, novelty: np.ndarray | None, sensor: np.ndarray | None,
              calibration: Calibration | None, gap: np.ndarray | None = None,
              scales: ReferenceScales | None = None) -> np.ndarray:
    """The u the arbiter's thresholds apply to, for each scan. `spread` is hypot(sigma_v,
    sigma_w) of the estimator's own passes: MC dropout's, or the ensemble members'. `gap` and
    `scales`: the policy's gap to its reference network and their scales (`reference` only)."""
    if estimator == "reference":
        return reference_u(gap, spread, novelty, sensor, scales)
    if estimator == "mc":
        return np.asarray(spread, dtype=np.float64)
    if estimator == "ensemble":
        return U_MEDIUM * np.asarray(spread, dtype=np.float64) / calibration.ensemble_at_quantile
    u_mc = spread
    novelty_scaled = np.asarray(novelty) / calibration.novelty_at_quantile
    if estimator == "novelty":
        return U_MEDIUM * novelty_scaled
    return U_MEDIUM * np.maximum.reduce([np.asarray(u_mc) / calibration.mc_at_quantile, novelty_scaled,
                                         np.asarray(sensor)])


def raise_collapsed(u: np.ndarray, collapsed: np.ndarray) -> np.ndarray:
    """u with every collapsed state raised to at least the matrix's high threshold."""
    return np.where(collapsed, np.maximum(u, U_HIGH), u)
