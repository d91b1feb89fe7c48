"""The trainer module: determinism, options, metrics and the card; the shipped model's card."""
import json
from pathlib import Path

import numpy as np
import pytest
import torch

from common.files import file_sha256
from navpolicy.dataset import Dataset
from navpolicy.modelfile import load_model, save_model
from navpolicy.preprocess import Preprocessing
from navpolicy.training import TrainConfig, model_card, r2, split, split_by_runs, train, weights_sha256

ROOT = Path(__file__).resolve().parents[1]


def toy(n=96, seed=0):
    """Scans whose left/right imbalance sets w, as the expert's turns do."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.1, 1.0, (n, 360)).astype(np.float32)
    w = (x[:, :180].mean(1) - x[:, 180:].mean(1)) * 5
    y = np.stack([np.full(n, 0.18), w], 1).astype(np.float32)
    z = np.zeros(n)
    return Dataset(x, y, np.full(n, np.nan, np.float32), z.astype(np.int64), z, z.astype(np.int32),
                   [{"path": "toy", "sha256": "0" * 64, "bytes": 0, "samples": n}], Preprocessing())


def test_same_seed_same_weights_bit_for_bit():
    data, config = toy(), TrainConfig(epochs=3, seed=7)
    a, b = train(data, config), train(data, config)
    assert a.weights_sha256 == b.weights_sha256
    assert all(torch.equal(p, q) for p, q in zip(a.net.state_dict().values(), b.net.state_dict().values()))
    assert [(e.train_mse, e.test_mse) for e in a.curve] == [(e.train_mse, e.test_mse) for e in b.curve]
    assert train(data, TrainConfig(epochs=3, seed=8)).weights_sha256 != a.weights_sha256
    # The global torch settings are left as they were.
    assert not torch.are_deterministic_algorithms_enabled()


def test_the_naive_dataloader_path_trains_the_same_recipe():
    """The textbook loop (benchmarks compare against it) is the same recipe: the same
    seeded 80/20 split, the same epochs, the same loss, and it learns about as well."""
    data = toy()
    fast = train(data, TrainConfig(epochs=4))
    textbook = train(data, TrainConfig(epochs=4, loader="dataloader"))
    assert textbook.split == fast.split and (textbook.split["train"], textbook.split["test"]) == (77, 19)
    assert len(textbook.curve) == len(fast.curve) == 4
    for result in (fast, textbook):
        assert result.curve[-1].test_mse < result.curve[0].test_mse, result.curve
        assert result.metrics["test_mse"] == pytest.approx(result.curve[-1].test_mse, rel=1e-5)
    ratio = textbook.metrics["test_mse"] / fast.metrics["test_mse"]
    assert 1 / 3 < ratio < 3, ratio
    assert textbook.weights_sha256 != fast.weights_sha256, "a different loop, not the same code twice"


def test_split_is_seeded_80_20_and_disjoint():
    tr, te = split(100, 0.2, torch.Generator().manual_seed(0))
    tr2, te2 = split(100, 0.2, torch.Generator().manual_seed(0))
    assert len(tr) == 80 and len(te) == 20 and torch.equal(te, te2) and torch.equal(tr, tr2)
    assert sorted(tr.tolist() + te.tolist()) == list(range(100))


def test_holding_out_whole_runs_is_seeded_and_never_splits_a_run():
    origin = np.repeat(np.arange(5), [40, 10, 30, 20, 50])        # five recordings
    tr, te = split_by_runs(origin, 0.2, torch.Generator().manual_seed(0))
    tr2, te2 = split_by_runs(origin, 0.2, torch.Generator().manual_seed(0))
    assert torch.equal(te, te2) and torch.equal(tr, tr2)
    assert sorted(tr.tolist() + te.tolist()) == list(range(len(origin)))
    assert not set(origin[tr.numpy()]) & set(origin[te.numpy()]), "a run on both sides"
    assert len(te) >= 0.2 * len(origin) and len(tr) > 0
    held = {tuple(sorted(set(origin[split_by_runs(origin, 0.2, torch.Generator().manual_seed(s))[1].numpy()])))
            for s in range(20)}
    assert len(held) > 1, "the seed chooses which runs"
    # Asking for nearly everything still leaves one run to train on.
    tr, te = split_by_runs(origin, 0.99, torch.Generator().manual_seed(1))
    assert len(set(origin[tr.numpy()])) == 1
    with pytest.raises(ValueError, match="at least 2 recordings"):
        split_by_runs(np.zeros(10, np.int32), 0.2, torch.Generator())


def test_training_with_runs_held_out_records_which(tmp_path):
    data = toy(96)
    data.origin[:] = np.repeat(np.arange(4), 24)
    result = train(data, TrainConfig(epochs=2, holdout="runs"))
    assert result.split["test"] == 24 and len(result.split["test_sources"]) == 1
    assert "whole recordings" in result.split["method"]
    assert train(toy(96), TrainConfig(epochs=1)).split["method"].startswith("seeded random permutation")


@pytest.mark.parametrize("options, message", [
    ({"epochs": 0}, "epochs must be at least 1"), ({"lr": -1.0}, "lr must be positive"),
    ({"batch_size": 2.5}, "batch_size must be an int"), ({"test_fraction": 1.0}, "test_fraction"),
    ({"epochs": True}, "epochs must be an int"), ({"loader": "fast"}, "loader must be one of"),
    ({"lr": float("nan")}, "lr must be a finite float"), ({"holdout": "time"}, "holdout must be one of"),
])
def test_bad_options_are_named(options, message):
    with pytest.raises(ValueError, match=message):
        TrainConfig.from_options(options)


def test_seed_recipe_is_the_default():
    c = TrainConfig()
    assert (c.epochs, c.batch_size, c.lr, c.test_fraction) == (100, 32, 1e-3, 0.2)


def test_metrics_and_card_agree_with_the_saved_file(tmp_path):
    data, config = toy(), TrainConfig(epochs=2)
    result = train(data, config)
    card = model_card(result, data, config, "toy", "pytest")
    sha = save_model(tmp_path / "m.pt", result.net, card, result.novelty_reference)
    model = load_model(tmp_path / "m.pt", sha)
    c = model.card
    assert c["metrics"]["train_samples"] + c["metrics"]["test_samples"] == c["data"]["samples"] == 96
    assert len(c["training"]["loss_curve"]) == 2 and c["training"]["loss_curve"][-1][1] == pytest.approx(
        c["metrics"]["test_mse"], rel=1e-5)
    assert c["training"]["weights_sha256"] == weights_sha256(model.net) and c["parameters"] == 187_202
    assert c["data"]["sha256"] == data.sha256() and c["command"] == "pytest"
    x = torch.from_numpy(data.x)
    assert r2(np.array([1.0, 2.0]), np.array([1.0, 2.0])) == 1.0 and np.isnan(r2(np.ones(2), np.ones(2)))
    with torch.no_grad():
        assert torch.allclose(model.net(x), result.net(x))


def test_shipped_model_matches_its_committed_sha256_and_its_card_is_consistent():
    path = ROOT / "models" / "seed-phase2.5.pt"
    sums = dict(line.split()[::-1] for line in (ROOT / "models" / "SHA256SUMS").read_text().splitlines() if line)
    assert file_sha256(path) == sums["seed-phase2.5.pt"]
    model = load_model(path, sums["seed-phase2.5.pt"])
    card = model.card
    assert card["command"].startswith("wary dagger ") and "--gate uncertainty" in card["command"]
    assert card["training"]["weights_sha256"] == weights_sha256(model.net)
    m, t = card["metrics"], card["training"]
    assert m["train_samples"] + m["test_samples"] == card["data"]["samples"] == sum(
        s["samples"] for s in card["data"]["sources"])
    assert (t["epochs"], t["batch_size"], t["lr"], t["test_fraction"]) == (100, 32, 1e-3, 0.2)
    assert len(t["loss_curve"]) == t["epochs"] and t["loss_curve"][-1][1] == pytest.approx(m["test_mse"], rel=1e-5)
    assert 0 < m["test_mse"] < 0.010   # better than the seed's 0.010
    # The README's figures are the card's.
    text = (ROOT / "models" / "README.md").read_text()
    assert sums["seed-phase2.5.pt"] in text and f"{m['test_mse']:.5f}" in text and card["command"] in text
    # The card is stored as JSON text beside the weights, readable without unpickling anything.
    blob = torch.load(path, weights_only=True)
    assert isinstance(blob["card"], str) and json.loads(blob["card"]) == card
