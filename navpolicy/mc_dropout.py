"""Monte Carlo dropout: the masks, the batched MC pass, and dropout for training.

The masks of training (`train_forward`) and of inference (`mc_forward_batch`) come from one
generator (`mask_rng`) drawn one way (`keep_masks`), so a seed fixes both.
"""
from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np
import torch
import torch.nn.functional as F

from navpolicy.network import MIN_ROWS_CONV, PolicyNet, pool2, rows_alike

# Dropout masks come from 32-bit uniform integers, two from each 64-bit word of numpy's SFC64
# generator, compared with round(p * 2**32): exact to 2**-32 in the rate (torch.rand's floats
# have 24 bits); one scan's 116,480 flags take 0.1 ms, torch's mt19937 took 0.25 ms, 22% of
# a T = 20 pass (torch.profiler, docs/performance.md).
# Robots per pass in mc_forward_batch: 8 x T=20 rows keep the activations (~2 MB) in L2;
# at 1,000 rows the second convolution ran 3x slower per row (docs/performance.md).
CHUNK_ROBOTS = 8


def mask_rng(seed: int) -> np.random.Generator:
    """The generator every dropout mask here is drawn from (MC passes and training)."""
    return np.random.Generator(np.random.SFC64(seed))


def robot_stream(seed: int, robot: str) -> np.random.Generator:
    """Robot `robot`'s own mask generator under a --fleet policy seeded `seed`: a function
    of the two alone, so a robot's masks do not depend on which robots share the policy."""
    digest = hashlib.sha256(f"{seed}/{robot}".encode()).digest()
    return mask_rng(int.from_bytes(digest[:8], "little"))


def keep_masks(n: int, p: float, rng: np.random.Generator) -> torch.Tensor:
    """n independent Bernoulli(1 - p) keep flags (uint8 0/1; a float tensor multiplied by
    uint8 takes a faster kernel than by bool)."""
    words = rng.bit_generator.random_raw((n + 1) // 2).view(np.uint32)[:n]
    return torch.from_numpy((words >= np.uint32(round(p * 2**32))).view(np.uint8))


def dropout(h: torch.Tensor, p: float, rng: np.random.Generator) -> torch.Tensor:
    """Inverted dropout (training mode) with masks from keep_masks: F.dropout's result in
    distribution, with torch's Bernoulli draw (15% of a training step) replaced."""
    return h * keep_masks(h.numel(), p, rng).view(h.shape).to(h.dtype).mul_(1.0 / (1.0 - p))


def train_forward(net: "PolicyNet", x: torch.Tensor, rng: np.random.Generator) -> torch.Tensor:
    """PolicyNet.forward in training mode, its masks drawn by dropout()."""
    p = net.config.dropout
    h = dropout(net.block1(x), p, rng)
    h = dropout(net.block2(h), p, rng)
    return net.head(dropout(net.hidden(h), p, rng))


@torch.inference_mode()
def mc_forward_batch(net: PolicyNet, xs: torch.Tensor, samples: int,
                     rng: np.random.Generator | Sequence[np.random.Generator]) -> torch.Tensor:
    """`samples` MC-dropout outputs for each of B preprocessed scans xs (B, beams): (B, samples, 2).

    `rng` is one generator for the whole batch, or a sequence of B, one per scan: each scan's
    masks then come from its own generator alone, so its outputs are those of the same scan
    passed alone with that generator, whatever shares its batch (the convolutions and
    products here are row-independent: tests/test_policy_fleet.py checks it bit for bit).
    A --fleet policy gives each robot its stream this way. With one scan both are the same.

    Each row is an exact sample of the network with dropout on: every mask element is drawn
    independently per scan and per sample. The first conv block comes before any mask, so it
    runs once per scan and is broadcast. Inverted dropout's 1/(1 - p) is folded into what
    is cheapest to scale: the shared first-block output, the second conv's weights (ReLU and
    max-pool commute with a positive factor) and the head's weights."""
    c = net.config
    p = c.dropout
    s = 1.0 / (1.0 - p)
    w2, b2, w_head = net.conv2.weight * s, net.conv2.bias * s, net.head.weight * s
    per_scan = not isinstance(rng, np.random.Generator)
    if per_scan and len(rng) != len(xs):
        raise ValueError(f"{len(rng)} generators for {len(xs)} scans: give one, or one per scan")
    outs = []
    for start in range(0, len(xs), CHUNK_ROBOTS):
        chunk = xs[start:start + CHUNK_ROBOTS]
        b = len(chunk)
        h1 = rows_alike(net.block1, chunk, MIN_ROWS_CONV) * s       # (b, filters, length)
        rows = b * samples
        # One draw for the three layers (per scan, with a generator each), cut into
        # contiguous per-layer masks.
        sizes = [samples * h1[0].numel(), samples * c.conv2_filters * c.flat_length(), samples * c.hidden]
        if per_scan:
            draws = [keep_masks(sum(sizes), p, g).split(sizes) for g in rng[start:start + b]]
            k1, k2, k3 = (torch.cat([d[layer] for d in draws]) for layer in range(3))
        else:
            k1, k2, k3 = keep_masks(b * sum(sizes), p, rng).split([b * n for n in sizes])
        h = (h1.unsqueeze(1) * k1.view(b, samples, *h1.shape[1:])).flatten(0, 1)
        # _conv_forward: the layer's own padding (circular, zeros or none) with scaled weights.
        h = pool2(net.conv2._conv_forward(h, w2, b2)).relu_()
        h = F.relu(net.fc(h.flatten(1).mul_(k2.view(rows, -1))))
        outs.append(F.linear(h.mul_(k3.view(rows, -1)), w_head, net.head.bias).view(b, samples, -1))
    return torch.cat(outs) if len(outs) > 1 else outs[0]


def mc_forward(net: PolicyNet, x: torch.Tensor, samples: int, rng: np.random.Generator) -> torch.Tensor:
    """`samples` MC-dropout outputs (samples, 2) for one preprocessed scan x (beams,), in one
    batched pass (mc_forward_batch with one scan)."""
    return mc_forward_batch(net, x.reshape(1, -1), samples, rng)[0]


@torch.no_grad()
def mc_forward_plain(net: PolicyNet, x: torch.Tensor, samples: int) -> torch.Tensor:
    """The textbook reference: `samples` separate forward passes with nn.Dropout in train
    mode (masks from torch's global RNG). For benchmarks and tests, not for the service."""
    was_training = net.training
    net.train()
    try:
        return torch.cat([net(x.reshape(1, -1)) for _ in range(samples)])
    finally:
        net.train(was_training)
