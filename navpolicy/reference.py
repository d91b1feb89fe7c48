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
    sensor: the scan's sensor score where it is above 1 (rougher, more stuck or blinder than
            every held-out training scan: a faulty LiDAR), else 0

with gap_q, mc_q, novelty_q each term's 90th percentile over held-out runs of the training
world (recorded in the card), so a held-out training-world state at the quantile gets
u = U_MEDIUM as with every estimator. The novelty term is a step, not a ramp: past the
training data, *how* far a scan is says nothing of the error (inside the house its rank
correlation is negative), but *that* it is far should keep the robot cautious; the step lifts
an unfamiliar world as a whole and leaves the ranking inside it to e. The sensor's score counts
only past 1: below, every scan is one the LiDAR gave in training, and its roughness says
nothing of the error (letting it in cost 0.10 of Spearman inside the training world). The step's defaults were
chosen by `bench/uncertainty/reference_study.py` (docs/uncertainty.md has its table).
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import torch

from common.contract import U_MEDIUM
from navpolicy.network import PolicyNet, deterministic_forward


@dataclass(frozen=True)
class ReferenceConfig:
    step_height: float = 3.0    # novelty step: what full unfamiliarity adds to e (u = 0.4 at e = 1)
    step_start: float = 0.8     # of the novelty quantile: where the step starts
    step_width: float = 0.4     # of the novelty quantile: how far it takes to climb
    quantile: float = 0.90      # of held-out training-world states: each term's scale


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
                     float(card["novelty_at_quantile"]), ReferenceConfig(**card["config"]))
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


def novelty_step(novelty: np.ndarray, scales: ReferenceScales) -> np.ndarray:
    c = scales.config
    return c.step_height * np.clip((np.asarray(novelty) / scales.novelty_at_quantile - c.step_start)
                                   / c.step_width, 0.0, 1.0)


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


# --- Carrying a reference into a newly trained model -------------------------------------
#
# The reference is a judge trained on a broad expert corpus, independent of the policy, so a
# model trained anew (`wary train`, `wary dagger`, the trainer service, a campaign's
# Training) takes the reference network of another file as it is: by default the shipped
# model's (DAGGER: the model it starts from). Only the scales are the new policy's own, and
# they must be cheap (the test suite trains many small models): they are fitted on the
# training run's held-out split, the in-distribution scans the policy was not trained on,
# like the uncertainty section's quantiles. `wary reference` fits them on held-out expert
# runs of the training world instead (20 s); docs/uncertainty.md compares the two.

SPLIT_SCALES_NOTE = ("the training run's held-out split ({n} scans): the 90th percentile of the MC-mean "
                     "command's gap to the reference; MC u and novelty: the uncertainty section's quantiles "
                     "(the same split)")


@dataclass(frozen=True)
class ReferenceSource:
    """The reference network a new model will carry, and where it came from."""
    net: PolicyNet
    section: dict          # the source card's corpus and training, and taken_from


def reference_source(path, net_config, prep, explicit: bool) -> tuple[ReferenceSource | None, str | None]:
    """(source, None) for the reference network of model file `path`, checked against the
    architecture and preprocessing the new model will have; (None, why) when it cannot be
    used and `explicit` is False (the default source: the new model then holds none), a
    ValueError naming the fix when it was asked for."""
    from navpolicy.modelfile import ModelError, load_model

    try:
        model = load_model(path)
        if model.reference is None:
            raise ModelError(f"{path} holds no reference network (`wary reference` writes one)")
        if model.reference.config != net_config or model.reference.prep != prep:
            raise ModelError(f"the reference network of {path} has another architecture or preprocessing "
                             f"than the model being trained")
    except ModelError as exc:
        if explicit:
            raise ValueError(f"--reference-from: {exc}") from None
        return None, f"{exc}: the new model holds no reference network (--uncertainty reference will refuse it)"
    section = {k: v for k, v in model.card["reference"].items() if k in ("corpus", "training")}
    return ReferenceSource(model.reference, {**section, "taken_from": f"{path} (sha256 {model.sha256})"}), None


def split_scales(net: PolicyNet, reference: PolicyNet, x_held: np.ndarray, calibration, seed: int,
                 samples: int = 20, config: ReferenceConfig = ReferenceConfig()) -> ReferenceScales:
    """The scales of `net` on its held-out split x_held (preprocessed): the gap of its MC-mean
    command (`samples` passes, masks mask_rng(seed), as the calibration draws them) to the
    reference at the quantile; MC u and novelty at the calibration's (navpolicy.uncertainty.fit,
    the same split and masks)."""
    from navpolicy.mc_dropout import mask_rng, mc_forward_batch
    from navpolicy.network import summarize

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
    q = max(float(np.quantile(gap, config.quantile)), 1e-6)
    return ReferenceScales(q, calibration.mc_at_quantile, calibration.novelty_at_quantile, config)


def carried_section(source: ReferenceSource, scales: ReferenceScales, held_out: int) -> dict:
    """The card's reference section of a model carrying `source`'s network with `scales`."""
    return {**source.section, "scales": scales.as_card(), "scales_fitted_on": SPLIT_SCALES_NOTE.format(n=held_out)}


def carry(source: ReferenceSource | None, result, data, config, card: dict) -> tuple[dict, PolicyNet | None]:
    """(card, reference network) for save_model of a model trained as `result` on `data` with
    `config` (navpolicy.training): the card with the reference section and `source`'s network,
    its scales fitted on the same held-out split as the calibration; the card as it is and
    None without a source or without a calibration (no held-out split to fit on)."""
    if source is None or result.calibration is None:
        return card, None
    from navpolicy.training import held_out

    _, test_idx = held_out(data, config, torch.Generator().manual_seed(config.seed))
    x_held = np.ascontiguousarray(data.x)[test_idx.numpy()]
    scales = split_scales(result.net, source.net, x_held, result.calibration, config.seed)
    return {**card, "reference": carried_section(source, scales, len(x_held))}, source.net
