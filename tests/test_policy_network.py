"""The policy's pure parts: network, preprocessing, MC dropout, model files."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch
from conftest import ROOT

from common.files import file_sha256
from navpolicy.mc_dropout import dropout, keep_masks, mask_rng, mc_forward, mc_forward_plain, train_forward
from navpolicy.modelfile import FORMAT, ModelError, load_model, save_model
from navpolicy.network import NetConfig, PolicyNet, deterministic_forward, parameter_count, summarize
from navpolicy.preprocess import Preprocessing, preprocess

CARD = {"name": "test", "data": {}, "metrics": {}, "command": "pytest"}


@pytest.fixture(autouse=True, scope="module")
def one_thread():
    """As the service runs: tiny single-scan ops are many times slower with thread sync."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(before)


def make_net(seed=0, **config) -> PolicyNet:
    torch.manual_seed(seed)
    return PolicyNet(NetConfig(**config)).eval()


def a_scan(seed=0) -> torch.Tensor:
    rng = np.random.default_rng(seed)
    ranges = rng.uniform(0.2, 3.5, 360).astype(np.float32)
    ranges[rng.integers(0, 360, 40)] = np.inf
    return torch.from_numpy(preprocess(ranges, 0.12, Preprocessing()))


def test_parameter_counts_and_shapes():
    assert parameter_count(make_net()) == 187_202           # "same" length: circular padding
    assert parameter_count(make_net(padding="zeros")) == 187_202
    assert parameter_count(make_net(padding="valid")) == 181_058
    assert make_net()(torch.rand(7, 360)).shape == (7, 2)
    assert mc_forward(make_net(), a_scan(), 20, mask_rng(0)).shape == (20, 2)


def test_mc_samples_differ_and_their_mean_converges():
    net, x = make_net(), a_scan()
    out = mc_forward(net, x, 20, mask_rng(1))
    assert len({tuple(row.tolist()) for row in out}) == 20
    # The mean of T samples has standard error sigma/sqrt(T): two long runs must agree.
    a = mc_forward(net, x, 4000, mask_rng(2))
    b = mc_forward(net, x, 4000, mask_rng(3))
    se = a.std(0) / math.sqrt(4000)
    assert ((a.mean(0) - b.mean(0)).abs() < 5 * math.sqrt(2) * se).all()
    (v, w, sv, sw, u), = summarize(a[None])
    assert sv > 0 and sw > 0 and u == pytest.approx(math.hypot(sv, sw))
    assert sv == pytest.approx(float(a[:, 0].std(correction=0)))


def test_seeded_masks_are_reproducible():
    net, x = make_net(), a_scan()
    a = mc_forward(net, x, 20, mask_rng(7))
    b = mc_forward(net, x, 20, mask_rng(7))
    c = mc_forward(net, x, 20, mask_rng(8))
    assert torch.equal(a, b) and not torch.equal(a, c)


def test_deterministic_forward_is_the_net_without_dropout():
    net, x = make_net(), a_scan()
    assert torch.allclose(deterministic_forward(net, x), net.eval()(x.reshape(1, -1)))
    assert torch.equal(deterministic_forward(net, x), deterministic_forward(net, x))


def _ks(a: np.ndarray, b: np.ndarray) -> float:
    a, b = np.sort(a), np.sort(b)
    grid = np.concatenate([a, b])
    return float(np.abs(np.searchsorted(a, grid, "right") / len(a) - np.searchsorted(b, grid, "right") / len(b)).max())


def _same_mc_distribution(calls_a: np.ndarray, calls_b: np.ndarray, alpha: float = 1e-3) -> bool:
    """Two-sample KS tests on (calls, T, 2) MC outputs: the pooled samples of v and of w, and
    the per-call sigma_v and sigma_w (which only look right if each pass has its own masks)."""
    def crit(n, m):
        return math.sqrt(-math.log(alpha / 2) / 2) * math.sqrt((n + m) / (n * m))
    stats = []
    for j in range(2):
        stats.append((_ks(calls_a[:, :, j].ravel(), calls_b[:, :, j].ravel()), calls_a[:, :, j].size, calls_b[:, :, j].size))
        stats.append((_ks(calls_a[:, :, j].std(1), calls_b[:, :, j].std(1)), len(calls_a), len(calls_b)))
    return all(d < crit(n, m) for d, n, m in stats)


def test_batched_mc_dropout_matches_the_plain_loop_in_distribution():
    net, x, calls, T = make_net(), a_scan(), 300, 20
    g = mask_rng(11)
    fast = np.stack([mc_forward(net, x, T, g).numpy() for _ in range(calls)])
    torch.manual_seed(12)
    plain = np.stack([mc_forward_plain(net, x, T).numpy() for _ in range(calls)])
    assert _same_mc_distribution(fast, plain)
    # The comparison has the power to see the mistakes it guards against:
    shared = np.stack([mc_forward(net, x, 1, g).expand(T, 2).numpy() for _ in range(calls)])
    assert not _same_mc_distribution(shared, plain), "one mask shared by all T passes"
    wrong_p = PolicyNet(NetConfig(dropout=0.5)).eval()
    wrong_p.load_state_dict(net.state_dict())
    wrong = np.stack([mc_forward(wrong_p, x, T, g).numpy() for _ in range(calls)])
    assert not _same_mc_distribution(wrong, plain), "wrong dropout rate"


def test_keep_masks_have_the_exact_rate_and_no_pattern():
    n, p = 400_000, 0.2
    k = keep_masks(n, p, mask_rng(4)).numpy()
    assert k.dtype == np.uint8 and set(np.unique(k)) == {0, 1}
    se = math.sqrt(p * (1 - p) / n)
    assert abs((1 - k.mean()) - p) < 5 * se
    # Neighbours independent (two flags come from each 64-bit word): P(both dropped) = p^2.
    both = ((k[:-1] == 0) & (k[1:] == 0)).mean()
    assert abs(both - p * p) < 5 * math.sqrt(p * p * (1 - p * p) / n)
    assert not np.array_equal(k[:1000], keep_masks(1000, p, mask_rng(5)).numpy())


def test_training_dropout_is_inverted_dropout_and_passes_gradients():
    h = torch.ones(200_000, requires_grad=True)
    out = dropout(h, 0.2, mask_rng(6))
    assert set(np.unique(out.detach().numpy()).round(6)) == {0.0, 1.25}
    assert abs(float(out.detach().mean()) - 1.0) < 0.01   # E[out] = h
    out.sum().backward()
    assert torch.equal(h.grad, out.detach())            # d out / d h is the scaled mask


def test_training_forward_matches_nn_dropout_in_distribution():
    """train_forward (the trainer's fast masks) against PolicyNet.forward in train mode
    (nn.Dropout): T copies of one scan per call are T dropout samples of the network."""
    net, x, calls, T = make_net(), a_scan(), 300, 20
    rng = mask_rng(13)
    with torch.no_grad():
        fast = np.stack([train_forward(net, x.expand(T, -1), rng).numpy() for _ in range(calls)])
        torch.manual_seed(14)
        net.train()
        plain = np.stack([net(x.expand(T, -1)).numpy() for _ in range(calls)])
    assert _same_mc_distribution(fast, plain)
    no_drop = make_net(dropout=0.0)
    assert torch.allclose(train_forward(no_drop, x.expand(3, -1), rng), no_drop.eval()(x.expand(3, -1)))


def test_model_file_round_trip(tmp_path):
    net = make_net(3)
    path = tmp_path / "m.pt"
    sha = save_model(path, net, CARD)
    assert sha == file_sha256(path)
    model = load_model(path, sha)
    assert model.name == "test" and model.sha256 == sha and not model.net.training
    assert model.card["parameters"] == 187_202 and model.card["architecture"]["padding"] == "circular"
    assert model.card["preprocessing"] == {"max_range": 3.5, "scale": 1 / 3.5}
    x = a_scan()
    assert torch.equal(deterministic_forward(model.net, x), deterministic_forward(net, x))
    blob = torch.load(path, weights_only=True)
    assert blob["format"] == FORMAT and json.loads(blob["card"])["command"] == "pytest"


def _write(path, card_changes=None, state_dict=None, fmt=FORMAT):
    net = make_net()
    card = {**CARD, "architecture": {**vars(net.config)}, "parameters": parameter_count(net),
            "preprocessing": {**vars(net.prep)}, **(card_changes or {})}
    torch.save({"format": fmt, "card": json.dumps(card), "state_dict": state_dict or net.state_dict()}, path)
    return path


@pytest.mark.parametrize("case, message", [
    ("missing", "cannot read"),
    ("garbage", "not a torch file"),
    ("truncated", "not a torch file"),
    ("not ours", "not a wary-policy/1 model"),
    ("card lacks name", "card lacks name"),
    ("card count wrong", "card says 186178 parameters"),
    ("bad architecture", "bad card"),
    ("weights of another shape", "weights do not match"),
    ("nan weights", "NaN or inf"),
    ("sha256 mismatch", "is not the announced"),
])
def test_bad_model_files_raise_one_line_errors(tmp_path, case, message):
    path, sha = tmp_path / "bad.pt", None
    if case == "garbage":
        path.write_bytes(b"\x00not a model" * 10)
    elif case == "truncated":
        save_model(path, make_net(), CARD)
        path.write_bytes(path.read_bytes()[:5000])
    elif case == "not ours":
        torch.save({"weights": torch.zeros(3)}, path)
    elif case == "card lacks name":
        _write(path)
        blob = torch.load(path, weights_only=True)
        card = json.loads(blob["card"])
        del card["name"]
        torch.save({**blob, "card": json.dumps(card)}, path)
    elif case == "card count wrong":
        _write(path, {"parameters": 186_178})
    elif case == "bad architecture":
        _write(path, {"architecture": {"beams": 360, "padding": "mirror"}})
    elif case == "weights of another shape":
        _write(path, state_dict=make_net(padding="valid").state_dict())
    elif case == "nan weights":
        sd = make_net().state_dict()
        sd["fc.weight"][0, 0] = float("nan")
        _write(path, state_dict=sd)
    elif case == "sha256 mismatch":
        save_model(path, make_net(), CARD)
        sha = "0" * 64
    with pytest.raises(ModelError) as err:
        load_model(path, sha)
    assert message in str(err.value) and "\n" not in str(err.value) and str(path) in str(err.value)


def test_the_shipped_model_loads_with_a_full_card():
    model = load_model(ROOT / "models" / "seed-phase2.5.pt")
    card = model.card
    assert card["parameters"] == 187_202 and card["architecture"] == {**vars(NetConfig())}
    assert card["preprocessing"] == {**vars(Preprocessing())}
    assert {"test_mse", "r2_v", "r2_w"} <= set(card["metrics"]) and len(card["data"]["sha256"]) == 64
    assert card["command"].startswith("wary dagger ")


def test_a_file_torch_refuses_is_named_in_a_whole_sentence(tmp_path):
    import datetime

    # weights_only loading refuses any class it does not know, with paragraphs of advice.
    path = tmp_path / "pickled.pt"
    torch.save({"made": datetime.date(2026, 12, 15)}, path)
    with pytest.raises(ModelError) as err:
        load_model(path)
    assert str(err.value) == f"model file {path}: not a torch file (UnpicklingError: Weights only load failed)"
