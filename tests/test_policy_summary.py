"""The policy's two ends around the network: a scan into network input (navpolicy.preprocess)
and T outputs into the command and its uncertainty (navpolicy.network.summarize).

Expected values are the README's, as literals: +inf and NaN become 3.5 m, -inf the scan's
range_min, inputs are range / 3.5; the command is the mean of the T outputs, sigma their
population standard deviation, u = sqrt(sigma_v^2 + sigma_w^2).
"""
import dataclasses
import math

import numpy as np
import pytest
import torch

from navpolicy.network import summarize
from navpolicy.preprocess import Preprocessing, preprocess


def test_summarize_is_the_mean_the_population_spread_and_their_hypot():
    # One scan, T = 4 outputs (v, w): means 0.15 and 0.5; deviations +-0.05 and +-1.0, +-0.0.
    outs = torch.tensor([[[0.10, 1.5], [0.20, -0.5], [0.10, 1.5], [0.20, -0.5]]])
    [(v, w, sigma_v, sigma_w, u)] = summarize(outs)
    assert v == pytest.approx(0.15) and w == pytest.approx(0.5)
    # Divide by T (4), not T - 1: the sample correction would give 0.0577 and 1.1547.
    assert sigma_v == pytest.approx(0.05) and sigma_w == pytest.approx(1.0)
    assert u == pytest.approx(math.sqrt(0.05 ** 2 + 1.0 ** 2))
    assert all(isinstance(x, float) for x in (v, w, sigma_v, sigma_w, u))


def test_summarize_keeps_each_scan_of_a_batch_apart():
    outs = torch.tensor([[[0.0, 0.0], [0.2, 2.0]],          # scan 0: mean (0.1, 1.0), spread (0.1, 1.0)
                         [[0.3, -1.0], [0.3, -1.0]]])       # scan 1: no spread at all
    first, second = summarize(outs)
    assert first == pytest.approx((0.1, 1.0, 0.1, 1.0, math.hypot(0.1, 1.0)))
    assert second == pytest.approx((0.3, -1.0, 0.0, 0.0, 0.0))


def test_summarize_of_one_pass_has_no_spread():
    [(v, w, sigma_v, sigma_w, u)] = summarize(torch.tensor([[[0.12, -0.7]]]))
    assert (v, w) == pytest.approx((0.12, -0.7)) and (sigma_v, sigma_w, u) == (0.0, 0.0, 0.0)


def test_preprocess_maps_inf_nan_and_scales():
    prep = Preprocessing()
    assert (prep.max_range, prep.scale) == (3.5, 1 / 3.5)
    with pytest.raises(dataclasses.FrozenInstanceError):   # stored in the card: fixed with the model
        prep.scale = 1.0
    r = np.array([np.inf, np.nan, -np.inf, 1.75, 9.0, 0.0, -0.5, 3.5], dtype=np.float32)
    out = preprocess(r, 0.12, prep)
    assert out.dtype == np.float32 and out.shape == r.shape
    # Far (9 m) clips to 3.5 m; a negative reading, which no LiDAR gives, to 0.
    np.testing.assert_allclose(out, [1.0, 1.0, 0.12 / 3.5, 0.5, 1.0, 0.0, 0.0, 1.0], rtol=1e-6)
    assert np.isinf(r[0]) and np.isnan(r[1]), "the caller's array is not modified"


def test_preprocess_takes_one_range_min_per_scan_and_any_input_type():
    batch = preprocess(np.full((2, 3), -np.inf, np.float32), np.array([0.1, 0.2]), Preprocessing())
    np.testing.assert_allclose(batch, [[0.1 / 3.5] * 3, [0.2 / 3.5] * 3], rtol=1e-6)
    from_list = preprocess([[1.0, np.inf], [0.5, -np.inf]], [0.12, 0.15], Preprocessing())
    assert from_list.dtype == np.float32
    np.testing.assert_allclose(from_list, [[1.0 / 3.5, 1.0], [0.5 / 3.5, 0.15 / 3.5]], rtol=1e-6)


def test_preprocess_uses_the_models_own_scaling():
    """A model card may carry other preprocessing (a LiDAR with a longer reach): the numbers
    come from it, not from the seed's 3.5 m."""
    prep = Preprocessing(max_range=5.0, scale=0.2)
    r = np.array([np.inf, np.nan, 4.0, 7.0, -np.inf], dtype=np.float32)
    np.testing.assert_allclose(preprocess(r, 0.3, prep), [1.0, 1.0, 0.8, 1.0, 0.06], rtol=1e-6)
