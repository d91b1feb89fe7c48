"""Carrying a reference into a newly trained model (u `reference`, navpolicy/reference.py).

The reference is a judge trained on a broad expert corpus, independent of the policy, so a
model trained anew (`wary train`, `wary dagger`, the trainer service, a campaign's
Training) takes the reference network of another file as it is: by default the shipped
model's (`wary dagger`: the model it starts from). Only the scales are the new policy's own,
and they must be cheap (the test suite trains many small models): they are fitted on the
training run's held-out split, the in-distribution scans the policy was not trained on, like
the uncertainty section's quantiles (navpolicy.reference.split_scales). `wary reference`
fits them on held-out expert runs of the training world instead (20 s); docs/uncertainty.md
("Carried to every new model") compares the two.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from navpolicy.modelfile import ModelError, load_model
from navpolicy.network import PolicyNet
from navpolicy.reference import ReferenceScales, split_scales
from navpolicy.training import held_out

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
    _, test_idx = held_out(data, config, torch.Generator().manual_seed(config.seed))
    x_held = np.ascontiguousarray(data.x)[test_idx.numpy()]
    scales = split_scales(result.net, source.net, x_held, result.calibration, config.seed)
    return {**card, "reference": carried_section(source, scales, len(x_held))}, source.net
