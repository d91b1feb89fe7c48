"""The behaviour-cloning network: its configuration, its layers, and its two readouts.

Layers, the seed's: Conv1D(16, k=5) ReLU MaxPool(2) Dropout | Conv1D(32, k=5) ReLU MaxPool(2)
Dropout | Flatten | Linear(64) ReLU Dropout | Linear(2) -> (v, w). Input is a scan as
`preprocess.preprocess` makes it; the dropout masks of training and of MC passes come from
`mc_dropout`, so both draw them the same way.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import torch
import torch.nn.functional as F
from torch import nn

from navpolicy.preprocess import Preprocessing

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


# The fewest rows a layer is given where a row's result must not depend on its batch: MKL and
# oneDNN take other kernels for one or two rows than for more (measured on an AMD EPYC: a
# one-scan convolution and a two-row product of the hidden layer differ from the same rows in
# a larger batch in the last bit; the convolutions agree from 2 rows on, every layer from 8),
# so a scan alone must not meet the one-row kernels. Padding the first block of a T = 20 pass
# to 8 scans cost 0.3-0.6 ms a scan, to 2 nothing measurable: its later layers see 20 rows.
MIN_ROWS = 8             # the whole network
MIN_ROWS_CONV = 2        # the first block alone (the convolution)


def rows_alike(layer, x: torch.Tensor, min_rows: int = MIN_ROWS) -> torch.Tensor:
    """layer(x), each row's result the same whatever batch it comes in: fewer than min_rows
    rows are padded (with copies of the first) to min_rows and the padding dropped."""
    if len(x) >= min_rows or len(x) == 0:
        return layer(x)
    return layer(torch.cat([x, x[:1].expand(min_rows - len(x), *x.shape[1:])]))[:len(x)]


@torch.no_grad()
def deterministic_forward(net: PolicyNet, x: torch.Tensor) -> torch.Tensor:
    """The network with dropout off (inverted dropout needs no rescaling here): (B, 2) for
    one scan (beams,) (B = 1) or B scans (B, beams), each row as it comes in any batch."""
    return rows_alike(lambda h: net.head(net.hidden(net.block2(net.block1(h)))), x.reshape(-1, net.config.beams))


def summarize(outs: torch.Tensor) -> list[tuple[float, float, float, float, float]]:
    """(v, w, sigma_v, sigma_w, u) for each scan's outputs in outs (B, T, 2), T MC passes or
    T ensemble members: the mean is the command, sigma the population standard deviation
    over the T outputs (divide by T),
    u = hypot. One reduction for the whole batch (per-scan calls were 12 us a robot)."""
    means, sigmas = outs.mean(1).tolist(), outs.std(1, correction=0).tolist()
    return [(v, w, sv, sw, math.hypot(sv, sw)) for (v, w), (sv, sw) in zip(means, sigmas)]
