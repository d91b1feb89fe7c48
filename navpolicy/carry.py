"""Carrying a reference into a newly trained model (u `reference`, navpolicy/reference.py).

The reference is a judge trained on a broad expert corpus, independent of the policy, so a
model trained anew (`wary train`, `wary dagger`, the trainer service, a campaign's
Training) takes the reference network of another file as it is: by default the shipped
model's (`wary dagger`: the model it starts from). Only the scales are the new policy's own,
and they must be cheap (the test suite trains many small models): they are fitted on the
training run's held-out split, the in-distribution scans the policy was not trained on, like
the uncertainty section's quantiles (navpolicy.reference.split_scales), the novelty with each
held-out scan's own run left out of the training cells it is measured against
(navpolicy.uncertainty.held_out_run_novelty; data of one run: the plain split). `wary
reference` fits them on held-out expert runs of the training world instead (20 s);
docs/uncertainty.md ("Carried to every new model") compares them.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from navpolicy.modelfile import ModelError, load_model
from navpolicy.network import PolicyNet
from navpolicy.reference import ReferenceConfig, ReferenceScales, split_scales, step_cells
from navpolicy.training import held_out
from navpolicy.uncertainty import NoveltyIndex, held_out_run_novelty, scan_cells

SPLIT_SCALES_NOTE = ("the training run's held-out split ({n} scans): the 90th percentile of the MC-mean "
                     "command's gap to the reference; MC u: the uncertainty section's quantile (the same split); "
                     "novelty ({kind}): its 90th percentile {how}")
DEFAULT_STEP = ReferenceConfig()
RUN_LEFT_OUT = "with each scan's own run left out of the training cells"
ONE_RUN = "against the training split's cells (the data holds one run: none could be left out)"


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


def carried_section(source: ReferenceSource, scales: ReferenceScales, held_out: int, runs_left_out: bool) -> dict:
    """The card's reference section of a model carrying `source`'s network with `scales`."""
    note = SPLIT_SCALES_NOTE.format(n=held_out, kind=scales.config.novelty,
                                    how=RUN_LEFT_OUT if runs_left_out else ONE_RUN)
    return {**source.section, "scales": scales.as_card(), "scales_fitted_on": note}


def held_out_step_novelty(data, train_idx: np.ndarray, test_idx: np.ndarray, calibration,
                          config: ReferenceConfig) -> tuple[np.ndarray, bool]:
    """(each held-out scan's novelty as the step reads it, whether its own run was left out)."""
    cells = step_cells(scan_cells(data.x, calibration.config.cell), config)
    runs = np.asarray(data.origin)
    k = calibration.config.k
    novelty = held_out_run_novelty(cells[train_idx], runs[train_idx], cells[test_idx], runs[test_idx], k)
    if novelty is None:
        return NoveltyIndex(cells[train_idx], k).distance(cells[test_idx]), False
    return novelty, True


def carry(source: ReferenceSource | None, result, data, config, card: dict,
          reference_config: ReferenceConfig = DEFAULT_STEP) -> tuple[dict, PolicyNet | None]:
    """(card, reference network) for save_model of a model trained as `result` on `data` with
    `config` (navpolicy.training): the card with the reference section and `source`'s network,
    its scales fitted on the same held-out split as the calibration, the formula's step as
    `reference_config` says; the card as it is and None without a source or without a
    calibration (no held-out split to fit on)."""
    if source is None or result.calibration is None:
        return card, None
    train_idx, test_idx = (i.numpy() for i in held_out(data, config, torch.Generator().manual_seed(config.seed)))
    x_held = np.ascontiguousarray(data.x)[test_idx]
    novelty, runs_left_out = held_out_step_novelty(data, train_idx, test_idx, result.calibration, reference_config)
    scales = split_scales(result.net, source.net, x_held, novelty, result.calibration, config.seed,
                          config=reference_config)
    return {**card, "reference": carried_section(source, scales, len(x_held), runs_left_out)}, source.net
