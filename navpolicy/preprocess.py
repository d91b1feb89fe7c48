"""Scan -> network input, numpy only.

One function for training and inference alike: the dataset turns recorded scans into
samples with it and the policy turns live scans into input with it, and the Preprocessing
that parameterises it is stored in every model card. It imports no torch, so reading
recordings into training arrays does not load it.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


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
