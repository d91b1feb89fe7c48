"""The learned error estimate: a reference model of the expert, and u from the policy's gap to it.

MC dropout and the novelty distance tell *where* the policy is (measured: AUROC 0.99-1.00 for
unfamiliar worlds), not *whether it is wrong* there: inside an unfamiliar house their rank
correlation with the policy's error is 0.04 and -0.23 (docs/uncertainty.md). The error there
is mostly a turn the expert makes and the policy does not (|w_expert| alone ranks it at 0.65).

So the estimate learns the policy's mistakes directly, in the form of DEUP (Lahlou et al.
2021, "direct epistemic uncertainty prediction"): a second network of the policy's own
architecture, the *reference*, is trained by the same recipe to imitate the expert on a broad
corpus (generated indoor worlds plus the training world, the scripted expert driving each),
and the predicted error of a command is its distance to the reference's command,

    gap = |v - v_ref| + |w - w_ref|

Where the policy extrapolates and the reference has seen something alike, the gap is the
policy's error; where both agree they are both right or wrong alike, and novelty says which.
The reference never drives: a policy trained on the user's own demonstrations stays the
policy, as in the seed, and the reference only judges it.

The published score (estimator `reference`), on the matrix's scale, is

    u = U_MEDIUM * max(e + step(novelty), sensor)
    e = max(gap / gap_q, u_mc / mc_q)
    step(n) = height * clip((n / novelty_q - start) / width, 0, 1)
    n: the nearest-neighbour distance of the scan's cells to the training scans' cells, each
       row of cells sorted first (`heading_free`): what ranges lie around the robot, not which
       way it faces, so a taught place seen at another heading or a few metres on is not new
    sensor: the scan's sensor score where it is above 1 (rougher, more stuck or blinder than
            every held-out training scan: a faulty LiDAR), else 0

with gap_q, mc_q, novelty_q each term's 90th percentile over held-out runs (recorded in the
card: `wary reference` drives them in the training world; a newly trained model takes its
held-out split, each scan's own run left out of the novelty's training cells), so a held-out training-world state at the quantile gets
u = U_MEDIUM as with every estimator. The novelty term is a step, not a ramp: past the
training data, *how* far a scan is says nothing of the error (inside the house its rank
correlation is negative), but *that* it is far should keep the robot cautious; the step lifts
an unfamiliar world as a whole and leaves the ranking inside it to e. The sensor's score counts
only past 1: below, every scan is one the LiDAR gave in training, and its roughness says
nothing of the error (letting it in cost 0.10 of Spearman inside the training world). The step's defaults were
chosen by `wary/bench/uncertainty/reference_study.py` (docs/uncertainty.md has its table).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from common.contract import U_MEDIUM
from navpolicy.mc_dropout import mask_rng, mc_forward_batch
from navpolicy.network import PolicyNet, deterministic_forward, summarize

NOVELTY_KINDS = ("cells", "heading_free")


@dataclass(frozen=True)
class ReferenceConfig:
    step_height: float = 3.0    # novelty step: what full unfamiliarity adds to e (u = 0.4 at e = 1)
    step_start: float = 0.8     # of the novelty quantile: where the step starts
    step_width: float = 0.4     # of the novelty quantile: how far it takes to climb
    quantile: float = 0.90      # of held-out training-world states: each term's scale
    # The distance the step reads: "heading_free" (each scan's cells sorted) or "cells" (the
    # uncertainty section's own, what a card written before this field meant).
    novelty: str = "heading_free"


@dataclass(frozen=True)
class ReferenceScales:
    """What the card records: each term's value at the quantile, and the step."""
    gap_at_quantile: float
    mc_at_quantile: float
    novelty_at_quantile: float
    config: ReferenceConfig = ReferenceConfig()

    def as_card(self) -> dict:
        return {"gap_at_quantile": self.gap_at_quantile, "mc_at_quantile": self.mc_at_quantile,
                "novelty_at_quantile": self.novelty_at_quantile, "config": asdict(self.config)}

    @classmethod
    def from_card(cls, card: dict) -> "ReferenceScales":
        scales = cls(float(card["gap_at_quantile"]), float(card["mc_at_quantile"]),
                     float(card["novelty_at_quantile"]), ReferenceConfig(**{"novelty": "cells", **card["config"]}))
        if scales.config.novelty not in NOVELTY_KINDS:
            raise ValueError(f"config.novelty must be one of {', '.join(NOVELTY_KINDS)}, got {scales.config.novelty!r}")
        for name in ("gap_at_quantile", "mc_at_quantile", "novelty_at_quantile"):
            value = getattr(scales, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value}")
        if not scales.config.step_width > 0:
            raise ValueError(f"step_width must be > 0, got {scales.config.step_width}")
        return scales


@torch.inference_mode()
def reference_gap(reference: PolicyNet, x: torch.Tensor, command: np.ndarray) -> np.ndarray:
    """(B,) |v - v_ref| + |w - w_ref| of commands (B, 2) for preprocessed scans x (B, beams);
    a scan's gap is the same in any batch (a --fleet robot's u is the one it gets alone)."""
    return np.abs(np.asarray(command, dtype=np.float64) - deterministic_forward(reference, x).numpy()).sum(axis=1)


def step_cells(cells: np.ndarray, config: ReferenceConfig) -> np.ndarray:
    """The features the novelty step compares, of scan cells (B, D): sorted along each row
    under `heading_free` (a scan turned by any angle gives the same row), else as they are."""
    return np.sort(cells, axis=1) if config.novelty == "heading_free" else np.asarray(cells)


def unfamiliarity(novelty: np.ndarray, scales: ReferenceScales) -> np.ndarray:
    """How far up the step a scan's novelty is: 0 below its start (a place like those taught),
    1 past its top (a place unlike any)."""
    c = scales.config
    return np.clip((np.asarray(novelty) / scales.novelty_at_quantile - c.step_start) / c.step_width, 0.0, 1.0)


def novelty_step(novelty: np.ndarray, scales: ReferenceScales) -> np.ndarray:
    return scales.config.step_height * unfamiliarity(novelty, scales)


def reference_u(gap: np.ndarray, u_mc: np.ndarray, novelty: np.ndarray, sensor: np.ndarray,
                scales: ReferenceScales) -> np.ndarray:
    """The estimator's u for each scan (the formula in this module's docstring)."""
    e = np.maximum(np.asarray(gap) / scales.gap_at_quantile, np.asarray(u_mc) / scales.mc_at_quantile)
    sensor = np.asarray(sensor, dtype=np.float64)
    return U_MEDIUM * np.maximum(e + novelty_step(novelty, scales), np.where(sensor > 1.0, sensor, 0.0))


def fit_scales(gap: np.ndarray, u_mc: np.ndarray, novelty: np.ndarray,
               config: ReferenceConfig = ReferenceConfig()) -> ReferenceScales:
    """Each term's quantile over held-out training-world states (never below 1e-6)."""
    q = [max(float(np.quantile(v, config.quantile)), 1e-6) for v in (gap, u_mc, novelty)]
    return ReferenceScales(*q, config)


def split_scales(net: PolicyNet, reference: PolicyNet, x_held: np.ndarray, novelty_held: np.ndarray, calibration,
                 seed: int, samples: int = 20, config: ReferenceConfig = ReferenceConfig()) -> ReferenceScales:
    """The scales of `net` on its held-out split x_held (preprocessed): the gap of its MC-mean
    command (`samples` passes, masks mask_rng(seed), as the calibration draws them) to the
    reference at the quantile; MC u at the calibration's (navpolicy.uncertainty.fit, the same
    split and masks); novelty at the quantile of `novelty_held`, the split's distances as the
    step reads them (navpolicy.carry: each scan's own run left out)."""
    x = torch.from_numpy(np.ascontiguousarray(x_held, dtype=np.float32))
    threads = torch.get_num_threads()
    # One thread, as the policy service runs: the same bits on any machine of this torch build,
    # and on a busy 2-core host 8x faster than two (measured: 1.7 s against 14 s for 421 scans).
    torch.set_num_threads(1)
    try:
        out = np.array(summarize(mc_forward_batch(net, x, samples, mask_rng(seed))))
        gap = reference_gap(reference, x, out[:, :2])
    finally:
        torch.set_num_threads(threads)
    q = [max(float(np.quantile(v, config.quantile)), 1e-6) for v in (gap, novelty_held)]
    return ReferenceScales(q[0], calibration.mc_at_quantile, q[1], config)
