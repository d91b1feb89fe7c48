"""The behaviour-cloning network, its scan preprocessing and Monte Carlo dropout.

Pure module (no Zenoh): the policy service, the placeholder trainer and the trainer service
all import it, so a scan is turned into network input by exactly one function.

Layers, the seed's: Conv1D(16, k=5) ReLU MaxPool(2) Dropout | Conv1D(32, k=5) ReLU MaxPool(2)
Dropout | Flatten | Linear(64) ReLU Dropout | Linear(2) -> (v, w).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

PADDINGS = ("circular", "zeros", "valid")


@dataclass(frozen=True)
class NetConfig:
    beams: int = 360
    conv1_filters: int = 16
    conv2_filters: int = 32
    kernel: int = 5
    hidden: int = 64
    outputs: int = 2
    dropout: float = 0.2
    # A 360-degree scan is a ring and beam 0 is straight ahead: circular padding keeps the
    # forward sector contiguous instead of putting an artificial edge exactly where the
    # robot looks (zero padding) or trimming it (valid). See README, "Padding".
    padding: str = "circular"

    def __post_init__(self):
        if self.padding not in PADDINGS:
            raise ValueError(f"padding must be one of {', '.join(PADDINGS)}, not {self.padding!r}")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError(f"dropout must be in [0, 1), not {self.dropout}")
        if self.flat_length() < 1:
            raise ValueError(f"{self.beams} beams is too few for two conv blocks of kernel {self.kernel}")

    def flat_length(self) -> int:
        """Features per filter after the second conv block."""
        trim = 0 if self.padding != "valid" else self.kernel - 1
        return ((self.beams - trim) // 2 - trim) // 2


@dataclass(frozen=True)
class Preprocessing:
    """Scan -> network input. Stored in every model card, so training and inference agree."""
    max_range: float = 3.5      # m; +inf (no return) and NaN (no reading) become this, as the seed
    scale: float = 1 / 3.5      # network input = clipped range * scale, in [0, 1]


def preprocess(ranges, range_min, prep: Preprocessing) -> np.ndarray:
    """Network input (float32, same shape) from raw ranges of shape (..., beams).

    +inf and NaN -> max_range; -inf (closer than range_min) -> range_min; finite values are
    clipped to [0, max_range] so a LiDAR with a longer reach stays in the training range.
    `range_min` is a scalar or one value per scan (shape (...,)).
    """
    r = np.array(ranges, dtype=np.float32)
    near = np.expand_dims(np.asarray(range_min, dtype=np.float32), -1)
    r = np.where(np.isneginf(r), near, r)
    r = np.where(np.isnan(r) | np.isposinf(r), np.float32(prep.max_range), r)
    np.clip(r, 0.0, prep.max_range, out=r)
    return (r * np.float32(prep.scale)).astype(np.float32)


def pool2(h: torch.Tensor) -> torch.Tensor:
    """MaxPool1d(2) along the last axis (an odd last element dropped, as MaxPool1d does).
    Two kernels for the same values: under autograd max_pool1d's index-returning kernel is
    slow on the CPU (0.8 ms forward and backward per block of 32 scans, a max over pairs
    0.6 ms); without autograd max_pool1d is the fastest (a max over pairs computes indices
    it does not need)."""
    if h.requires_grad and torch.is_grad_enabled():
        return h[..., :h.shape[-1] // 2 * 2].unflatten(-1, (-1, 2)).max(-1).values
    return F.max_pool1d(h, 2)


class PolicyNet(nn.Module):
    def __init__(self, config: NetConfig = NetConfig(), prep: Preprocessing = Preprocessing()):
        super().__init__()
        self.config, self.prep = config, prep
        pad = 0 if config.padding == "valid" else config.kernel // 2
        mode = "zeros" if config.padding == "valid" else config.padding
        self.conv1 = nn.Conv1d(1, config.conv1_filters, config.kernel, padding=pad, padding_mode=mode)
        self.conv2 = nn.Conv1d(config.conv1_filters, config.conv2_filters, config.kernel,
                               padding=pad, padding_mode=mode)
        self.fc = nn.Linear(config.conv2_filters * config.flat_length(), config.hidden)
        self.head = nn.Linear(config.hidden, config.outputs)
        self.drop = nn.Dropout(config.dropout)

    # The blocks are separate so mc_forward can run the mask-free first block once.
    def block1(self, x: torch.Tensor) -> torch.Tensor:
        return F.relu(pool2(self.conv1(x.unsqueeze(1))))   # = pool(relu): relu on half the values

    def block2(self, h: torch.Tensor) -> torch.Tensor:
        return F.relu(pool2(self.conv2(h)))

    def hidden(self, h: torch.Tensor) -> torch.Tensor:
        return F.relu(self.fc(h.flatten(1)))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """(batch, beams) preprocessed scans -> (batch, 2); dropout follows train()/eval()."""
        h = self.drop(self.block1(x))
        h = self.drop(self.block2(h))
        h = self.drop(self.hidden(h))
        return self.head(h)


def parameter_count(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())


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
def mc_forward_batch(net: PolicyNet, xs: torch.Tensor, samples: int, rng: np.random.Generator) -> torch.Tensor:
    """`samples` MC-dropout outputs for each of B preprocessed scans xs (B, beams): (B, samples, 2).

    Each row is an exact sample of the network with dropout on: every mask element is drawn
    independently per scan and per sample. The first conv block comes before any mask, so it
    runs once per scan and is broadcast. Inverted dropout's 1/(1 - p) is folded into what
    is cheapest to scale: the shared first-block output, the second conv's weights (ReLU and
    max-pool commute with a positive factor) and the head's weights."""
    c = net.config
    p = c.dropout
    s = 1.0 / (1.0 - p)
    w2, b2, w_head = net.conv2.weight * s, net.conv2.bias * s, net.head.weight * s
    outs = []
    for chunk in xs.split(CHUNK_ROBOTS):
        b = len(chunk)
        h1 = net.block1(chunk) * s                                  # (b, filters, length)
        rows = b * samples
        # One draw for the three layers, cut into contiguous per-layer masks.
        k1, k2, k3 = keep_masks(rows * (h1[0].numel() + c.conv2_filters * c.flat_length() + c.hidden),
                                p, rng).split([rows * h1[0].numel(), rows * c.conv2_filters * c.flat_length(),
                                               rows * c.hidden])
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


@torch.no_grad()
def deterministic_forward(net: PolicyNet, x: torch.Tensor) -> torch.Tensor:
    """The network with dropout off (inverted dropout needs no rescaling here): (B, 2) for
    one scan (beams,) (B = 1) or B scans (B, beams)."""
    return net.head(net.hidden(net.block2(net.block1(x.reshape(-1, net.config.beams)))))


def summarize(outs: torch.Tensor) -> list[tuple[float, float, float, float, float]]:
    """(v, w, sigma_v, sigma_w, u) for each scan's MC outputs in outs (B, T, 2): the mean is
    the command, sigma the population standard deviation over the T passes (divide by T),
    u = hypot. One reduction for the whole batch (per-scan calls were 12 us a robot)."""
    means, sigmas = outs.mean(1).tolist(), outs.std(1, correction=0).tolist()
    return [(v, w, sv, sw, math.hypot(sv, sw)) for (v, w), (sv, sw) in zip(means, sigmas)]
