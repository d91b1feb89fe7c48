"""The deep ensemble served live (issue 15): the file format, training, and the policy service.

Expected values from the README of services/policy: the command is the members' mean with
dropout off, sigma their population standard deviation, u = 0.10 x hypot(sigma_v, sigma_w)
over the card's `ensemble_at_quantile`; member 1 is bit for bit the model one seed gives."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, take
from test_trainer import toy
from test_uncertainty import CARD, scan_msg

from navpolicy.modelfile import ModelError, load_model, save_model
from navpolicy.network import PolicyNet
from navpolicy.training import TrainConfig, train, train_ensemble
from navpolicy.uncertainty import Calibration, fit, publish_u


def test_the_ensemble_scale_puts_its_quantile_on_the_medium_threshold():
    cal = Calibration(0.05, 2.0, 0.001, 100, ensemble_at_quantile=0.04)
    spread = np.array([0.04, 0.06, 0.0])
    assert publish_u("ensemble", spread, None, None, cal) == pytest.approx([0.10, 0.15, 0.0])
    assert Calibration.from_card(cal.as_card("combined")).ensemble_at_quantile == pytest.approx(0.04)
    # A card without the field is a model without an ensemble, as every earlier model is.
    assert Calibration.from_card(Calibration(0.05, 2.0, 0.001, 100).as_card("mc")).ensemble_at_quantile is None


def ensemble_file(path, nets, quantile=0.04) -> str:
    rng = np.random.default_rng(1)
    reference, cal = fit(nets[0], rng.random((60, 360), np.float32), rng.random((30, 360), np.float32), seed=0)
    card = {**CARD, "uncertainty": {**cal.as_card("combined"), "ensemble_at_quantile": quantile},
            "ensemble": {"members": len(nets)}}
    save_model(path, nets[0], card, reference, nets[1:])
    return str(path)


def fresh_nets(n):
    nets = []
    for seed in range(n):
        torch.manual_seed(seed)
        nets.append(PolicyNet().eval())
    return nets


def test_the_model_file_holds_every_member_and_refuses_a_miscount(tmp_path):
    nets = fresh_nets(3)
    model = load_model(ensemble_file(tmp_path / "e.pt", nets))
    assert len(model.members) == 3 and model.members[0] is model.net
    x = torch.rand(4, 360)
    for loaded, saved in zip(model.members, nets):
        assert torch.equal(loaded(x), saved(x))
    with pytest.raises(ModelError, match="count the network and its other members"):
        save_model(tmp_path / "n.pt", nets[0], {**CARD, "ensemble": {"members": 2}}, None, nets[1:])
    # A file whose card promises members it does not hold is refused on load, by name.
    blob = torch.load(tmp_path / "e.pt", weights_only=True)
    blob["members"] = blob["members"][:1]
    torch.save(blob, tmp_path / "short.pt")
    with pytest.raises(ModelError, match="counts 3 members, the file holds 2"):
        load_model(tmp_path / "short.pt")
    # Members without the scale their u needs: refused rather than published unscaled.
    blob = torch.load(tmp_path / "e.pt", weights_only=True)
    card = json.loads(blob["card"])
    del card["uncertainty"]["ensemble_at_quantile"]
    blob["card"] = json.dumps(card)
    torch.save(blob, tmp_path / "noscale.pt")
    with pytest.raises(ModelError, match="ensemble_at_quantile"):
        load_model(tmp_path / "noscale.pt")


def test_member_one_is_the_single_model_bit_for_bit_and_the_scale_is_the_held_out_quantile():
    data, config = toy(120), TrainConfig(epochs=2, seed=3)
    ensemble = train_ensemble(data, config, 3)
    assert ensemble.card["weights_sha256"][0] == train(data, config).weights_sha256
    assert ensemble.card["seeds"] == [3, 4, 5] and len(ensemble.others) == 2
    assert len(set(ensemble.card["weights_sha256"])) == 3
    # 90% of the held-out split (24 of 120 samples, seed 3's permutation) lies at or below it.
    perm = torch.randperm(120, generator=torch.Generator().manual_seed(3))
    held = torch.from_numpy(data.x)[perm[:24]]
    with torch.no_grad():
        outs = torch.stack([n.eval()(held) for n in [ensemble.first.net, *ensemble.others]], 1)
    spread = outs.std(1, correction=0).pow(2).sum(1).sqrt().numpy()
    q = ensemble.first.calibration.ensemble_at_quantile
    assert (spread <= q + 1e-9).mean() == pytest.approx(0.9, abs=0.05)
    with pytest.raises(ValueError, match="at least 2 members"):
        train_ensemble(data, config, 1)


def test_the_policy_serves_the_members_mean_and_their_spread(bus, robot, start_service, tmp_path):
    nets = fresh_nets(3)
    path = ensemble_file(tmp_path / "e.pt", nets, quantile=0.04)
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", path, "--uncertainty", "ensemble")
    assert bus.alive(f"nav/{robot}/alive/policy")
    bus.put(f"nav/{robot}/scan", scan_msg(1))
    m = take(out, lambda m: m["seq"] == 1)
    x = torch.full((1, 360), 1.0 / 3.5)          # the scan's 1.0 m on every beam, preprocessed
    with torch.no_grad():
        outs = np.array([n(x)[0].numpy() for n in nets], np.float64)
    mean, sigma = outs.mean(0), outs.std(0)
    assert (m["v"], m["w"]) == pytest.approx(tuple(mean), abs=1e-5)
    assert (m["sigma_v"], m["sigma_w"]) == pytest.approx(tuple(sigma), abs=1e-5)
    assert m["u"] == pytest.approx(0.10 * math.hypot(*sigma) / 0.04, rel=1e-4)
    assert m["uncertainty"] == "ensemble" and "u_mc" not in m and "novelty" in m
    assert bus.query(f"nav/{robot}/policy/status")["uncertainty"] == "ensemble"
    assert svc.stop() == 0


def test_a_one_network_model_is_refused_for_the_ensemble_in_one_line(tmp_path):
    torch.manual_seed(0)
    path = tmp_path / "one.pt"
    rng = np.random.default_rng(1)
    net = PolicyNet().eval()
    reference, cal = fit(net, rng.random((60, 360), np.float32), rng.random((30, 360), np.float32), seed=0)
    save_model(path, net, {**CARD, "uncertainty": cal.as_card("combined")}, reference)
    done = subprocess.run([sys.executable, "-m", "services.policy", "--model", str(path), "--uncertainty",
                           "ensemble"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    [line] = done.stderr.strip().splitlines()
    assert "holds one network" in line and "wary train --ensemble 5" in line


def test_the_shipped_ensemble_matches_its_sha256_and_its_first_member_is_the_shipped_model():
    sums = dict(line.split()[::-1] for line in (ROOT / "models" / "SHA256SUMS").read_text().splitlines() if line)
    ensemble = load_model(ROOT / "models" / "ensemble.pt", sums["ensemble.pt"])
    default = load_model(ROOT / "models" / "seed-phase2.5.pt", sums["seed-phase2.5.pt"])
    assert len(ensemble.members) == 5 and ensemble.card["ensemble"]["seeds"] == [0, 1, 2, 3, 4]
    # models/README.md: member 1 is models/seed-phase2.5.pt's network, bit for bit, calibrated alike.
    assert ensemble.card["ensemble"]["weights_sha256"][0] == default.card["training"]["weights_sha256"]
    assert ensemble.calibration.mc_at_quantile == default.calibration.mc_at_quantile
    assert ensemble.calibration.ensemble_at_quantile > 0
