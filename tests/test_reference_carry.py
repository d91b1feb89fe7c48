"""Every model-writing path carries a reference network (u `reference`, issue 26).

The spec (navpolicy/reference.py, docs/uncertainty.md "Carried to every new model"): a model
trained anew takes the reference network of another file as it is (by default the shipped
models/seed-phase2.5.pt's; wary dagger: --model's), --reference-from FILE another's, --no-reference
none; its scales are fitted on the training run's held-out split: the gap of the MC-mean
command (20 passes, masks mask_rng(seed)) to the reference at the 90th percentile, MC u at the
uncertainty section's own quantile, and the novelty the step reads (heading-free: each scan's
90 cells, 4 beams min-pooled, sorted; the mean distance to the 5 nearest training scans) at
its 90th percentile with each held-out scan's own run left out of the training scans."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import torch
from test_trainer import toy

from navpolicy.carry import carry, reference_source
from navpolicy.mc_dropout import mask_rng, mc_forward_batch
from navpolicy.modelcard import DEFAULT_MODEL
from navpolicy.modelfile import ModelError, load_model
from navpolicy.network import NetConfig, PolicyNet, deterministic_forward, summarize
from navpolicy.preprocess import Preprocessing
from navpolicy.training import TrainConfig, held_out, model_card, train
from services.policy.config import PolicyConfig
from services.policy.service import Policy
from wary import cli

SHIPPED = load_model(DEFAULT_MODEL)


def same_network(a: PolicyNet, b: PolicyNet) -> bool:
    return all(torch.equal(a.state_dict()[k], b.state_dict()[k]) for k in a.state_dict())


def heading_free_novelty_by_hand(x_train, x_held, train_runs, held_runs, k=5):
    """The spec's distance, brute force: sorted 90 cells, mean of the k least Euclidean
    distances to training rows of other runs (of every run where `train_runs` is None)."""
    def feats(x):
        return np.sort(x.reshape(len(x), 90, 4).min(axis=2), axis=1).astype(np.float64)
    a, b = feats(x_held), feats(x_train)
    out = []
    for i, row in enumerate(a):
        bank = b if train_runs is None else b[train_runs != held_runs[i]]
        out.append(np.sort(np.sqrt(((bank - row) ** 2).sum(axis=1)))[:k].mean())
    return np.array(out)


@pytest.mark.parametrize("runs", [1, 3])
def test_split_scales_are_the_held_out_splits_quantiles_the_novelty_with_each_scans_run_left_out(runs):
    data, config = toy(), TrainConfig(epochs=2, seed=4)
    data.origin = (np.arange(len(data.x)) % runs).astype(np.int32)
    result = train(data, config)
    train_idx, test_idx = (i.numpy() for i in held_out(data, config, torch.Generator().manual_seed(config.seed)))
    x = torch.from_numpy(data.x[test_idx])
    card, judge = carry(reference_source(DEFAULT_MODEL, NetConfig(), Preprocessing(), True)[0], result, data,
                        config, model_card(result, data, config, "toy", "pytest"))
    scales = card["reference"]["scales"]
    # By hand: 20 MC passes with the calibration's masks, their mean command, L1 to the reference.
    out = np.array(summarize(mc_forward_batch(result.net, x, 20, mask_rng(4))))
    gap = np.abs(out[:, :2] - deterministic_forward(SHIPPED.reference, x).numpy()).sum(axis=1)
    assert scales["gap_at_quantile"] == pytest.approx(np.quantile(gap, 0.9), rel=1e-9)
    # The calibration drew the same masks on the same split: its MC quantile is this one.
    assert scales["mc_at_quantile"] == pytest.approx(np.quantile(out[:, 4], 0.9), rel=1e-9)
    assert scales["mc_at_quantile"] == result.calibration.mc_at_quantile
    one_run = runs == 1      # no run to leave out: the plain split's distances
    novelty = heading_free_novelty_by_hand(data.x[train_idx], data.x[test_idx], None if one_run else
                                           data.origin[train_idx], data.origin[test_idx])
    assert scales["novelty_at_quantile"] == pytest.approx(np.quantile(novelty, 0.9), rel=1e-5)
    assert scales["config"]["novelty"] == "heading_free"
    note = card["reference"]["scales_fitted_on"]
    assert "held-out split (19 scans)" in note                                      # 20% of 96
    assert ("one run" in note) == one_run and ("own run left out" in note) == (not one_run)
    assert same_network(judge, SHIPPED.reference)
    assert card["reference"]["taken_from"] == f"{DEFAULT_MODEL} (sha256 {SHIPPED.sha256})"
    assert card["reference"]["corpus"] == SHIPPED.card["reference"]["corpus"]
    # No source: the card as it was, no network.
    plain = model_card(result, data, config, "toy", "pytest")
    assert carry(None, result, data, config, plain) == (plain, None)


def test_a_source_that_cannot_be_used_is_an_error_when_named_and_a_note_when_the_default(tmp_path, wary):
    bare = tmp_path / "bare.pt"
    done = wary("train", str(save_toy(tmp_path)), "--out", str(bare), "--epochs", "1", "--no-reference")
    assert done.returncode == 0, done.stderr
    with pytest.raises(ValueError, match=r"--reference-from: .*holds no reference network"):
        reference_source(bare, NetConfig(), Preprocessing(), explicit=True)
    source, why = reference_source(bare, NetConfig(), Preprocessing(), explicit=False)
    assert source is None and "holds no reference network" in why and "will refuse it" in why
    with pytest.raises(ValueError, match="another architecture or preprocessing"):
        reference_source(DEFAULT_MODEL, NetConfig(), Preprocessing(max_range=5.0, scale=0.2), explicit=True)


@pytest.fixture
def wary(capsys):
    """`wary ARGV...` in this process (a process each would cost the suite 15 s of imports):
    its exit status, stdout and stderr."""
    def run(*argv):
        capsys.readouterr()
        rc = cli.main(list(argv))
        out, err = capsys.readouterr()
        return SimpleNamespace(returncode=rc, stdout=out, stderr=err)
    return run


def save_toy(tmp_path):
    path = tmp_path / "toy.npz"
    toy().save(path)
    return path


def test_wary_train_carries_the_shipped_reference_by_default_another_by_name_or_none(tmp_path, wary):
    data = save_toy(tmp_path)
    done = wary("train", str(data), "--out", str(tmp_path / "a.pt"), "--epochs", "1")
    assert done.returncode == 0, done.stderr
    assert f"reference network from {DEFAULT_MODEL}" in done.stdout
    a = load_model(tmp_path / "a.pt")
    assert same_network(a.reference, SHIPPED.reference) and a.reference_scales.gap_at_quantile > 0
    # The policy serves it under --uncertainty reference.
    assert Policy(PolicyConfig(seed=0, uncertainty="reference"), a, None).estimator == "reference"
    # --reference-from: a's reference (the same network, so the same scales for the same training).
    done = wary("train", str(data), "--out", str(tmp_path / "b.pt"), "--epochs", "1", "--reference-from",
                str(tmp_path / "a.pt"))
    assert done.returncode == 0, done.stderr
    b = load_model(tmp_path / "b.pt")
    assert b.card["reference"]["taken_from"] == f"{tmp_path / 'a.pt'} (sha256 {a.sha256})"
    assert b.card["reference"]["scales"] == a.card["reference"]["scales"]
    # --no-reference: none, and the policy refuses the reference u for it in one line naming the fix.
    done = wary("train", str(data), "--out", str(tmp_path / "c.pt"), "--epochs", "1", "--no-reference")
    assert done.returncode == 0 and "no reference network" in done.stdout
    c = load_model(tmp_path / "c.pt")
    assert c.reference is None and "reference" not in c.card
    with pytest.raises(ModelError, match="holds no reference network.*wary reference"):
        Policy(PolicyConfig(seed=0, uncertainty="reference"), c, None)
    # A --reference-from without one, or missing, is refused before training, in one line.
    for source, words in ((tmp_path / "c.pt", "holds no reference network"), (tmp_path / "none.pt", "no such file")):
        done = wary("train", str(data), "--out", str(tmp_path / "d.pt"), "--epochs", "1", "--reference-from",
                    str(source))
        assert done.returncode == 2, done.stderr
        [line] = done.stderr.strip().splitlines()
        assert line.startswith("wary train: error:") and words in line, line
    assert not (tmp_path / "d.pt").exists()
    done = wary("train", str(data), "--out", str(tmp_path / "d.pt"), "--no-reference", "--reference-from",
                str(tmp_path / "a.pt"))
    assert done.returncode == 2 and "not allowed with" in done.stderr


def test_an_ensemble_carries_the_reference_with_member_ones_scales(tmp_path, wary):
    done = wary("train", str(save_toy(tmp_path)), "--out", str(tmp_path / "e.pt"), "--epochs", "1",
                "--ensemble", "2")
    assert done.returncode == 0, done.stderr
    e = load_model(tmp_path / "e.pt")
    assert len(e.members) == 2 and same_network(e.reference, SHIPPED.reference)
    assert e.reference_scales.mc_at_quantile == e.calibration.mc_at_quantile


def test_a_campaign_training_carries_the_reference_like_wary_train(tmp_path, wary):
    from wary.campaign.tasks import Training

    data = str(save_toy(tmp_path))
    config = TrainConfig(epochs=1)
    Training("t", (data,), tmp_path / "t.pt", config).run(None)
    Training("n", (data,), tmp_path / "n.pt", config, no_reference=True).run(None)
    done = wary("train", data, "--out", str(tmp_path / "w.pt"), "--epochs", "1")
    assert done.returncode == 0, done.stderr
    t, w = load_model(tmp_path / "t.pt"), load_model(tmp_path / "w.pt")
    assert same_network(t.reference, SHIPPED.reference)
    assert t.card["reference"]["scales"] == w.card["reference"]["scales"]       # same recipe, same scales
    assert load_model(tmp_path / "n.pt").reference is None
