"""A deep ensemble as the uncertainty source: N independently initialised networks, dropout off.

Pure module (no Zenoh), the alternative to MC dropout that the seed's future-work list names.
Each member is a PolicyNet trained with its own seed; the command is the members' mean and
u = hypot(sigma_v, sigma_w) of their spread, exactly as `network.summarize` defines it for
MC dropout, so the arbiter's thresholds read both the same way.

    outs = ensemble_forward_batch(nets, xs)       # (B, N, 2)
    v, w, sv, sw, u = summarize(outs)[0]
"""
from __future__ import annotations

import torch

from navpolicy.network import PolicyNet


@torch.inference_mode()
def ensemble_forward_batch(nets: list[PolicyNet], xs: torch.Tensor) -> torch.Tensor:
    """Each member's deterministic output for each of B preprocessed scans xs (B, beams): (B, N, 2)."""
    if not nets:
        raise ValueError("an ensemble needs at least one network")
    beams = {net.config.beams for net in nets}
    if len(beams) != 1:
        raise ValueError(f"ensemble members take different beam counts: {sorted(beams)}")
    was = [net.training for net in nets]
    try:
        for net in nets:
            net.eval()
        return torch.stack([net(xs) for net in nets], dim=1)
    finally:
        for net, mode in zip(nets, was):
            net.train(mode)
