"""Uncertainty estimators (navpolicy/uncertainty.py) and the collapse alarm, pure and in the
policy service over real Zenoh. Expected values follow the module's documented scale: a
held-out state at the calibration quantile gets u = 0.10 (the matrix's medium threshold),
one 1.5 times beyond it 0.15 (high); a collapsed state is raised to at least 0.15."""
from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, take

from common.messages import pack_ranges
from navpolicy.modelfile import ModelError, load_model, save_model
from navpolicy.network import PolicyNet
from navpolicy.uncertainty import Calibration, NoveltyIndex, fit, publish_u, raise_collapsed, scan_cells

CARD = {"name": "u-test", "data": {}, "metrics": {}, "command": "pytest"}


def test_novelty_is_the_mean_distance_to_the_k_nearest_reference_scans():
    reference = np.array([[0.0, 0.0], [3.0, 4.0], [6.0, 8.0], [30.0, 40.0]], np.float32)
    index = NoveltyIndex(reference, k=2)
    assert index.distance(np.array([[0.0, 0.0]], np.float32)) == pytest.approx([2.5])     # 0 and 5
    assert index.distance(np.array([[3.0, 4.0]], np.float32)) == pytest.approx([2.5])     # 0 and 5
    assert index.distance(np.array([[60.0, 80.0]], np.float32)) == pytest.approx([(50 + 90) / 2])


def test_cells_keep_the_nearest_return_of_each_group_of_beams():
    x = np.array([[0.9, 0.2, 0.5, 0.7, 1.0, 1.0, 0.1, 1.0]], np.float32)
    assert scan_cells(x, 4).tolist() == [[pytest.approx(0.2), pytest.approx(0.1)]]


def test_the_published_scale_puts_the_calibration_quantile_on_the_medium_threshold():
    cal = Calibration(mc_at_quantile=0.05, novelty_at_quantile=2.0, collapse_floor=0.001, held_out=100)
    u_mc, novelty = np.array([0.05, 0.0, 0.075, 0.01]), np.array([0.0, 2.0, 0.0, 3.0])
    sensor = np.array([0.0, 0.0, 0.0, 0.0])
    assert publish_u("mc", u_mc, novelty, sensor, cal) == pytest.approx(u_mc)
    assert publish_u("novelty", u_mc, novelty, sensor, cal) == pytest.approx([0.0, 0.10, 0.0, 0.15])
    assert publish_u("combined", u_mc, novelty, sensor, cal) == pytest.approx([0.10, 0.10, 0.15, 0.15])
    # A scan unlike the training LiDAR's (score 2: twice the worst held-out one) alone: 0.20.
    assert publish_u("combined", u_mc * 0, novelty * 0, np.array([2.0, 0, 0, 0]), cal)[0] == pytest.approx(0.20)


def test_the_sensor_score_sees_noise_a_stuck_sector_and_missing_beams():
    rng = np.random.default_rng(0)
    angles = np.arange(360) * 2 * math.pi / 360
    walls = (1.5 + 0.5 * np.cos(2 * angles)).astype(np.float32)        # a smooth room, metres
    def scans(sigma):
        return (walls + rng.normal(0, sigma, (50, 360))).astype(np.float32)
    held = scans(0.01) / 3.5                      # preprocessed: ranges / 3.5
    torch.manual_seed(0)
    _, cal = fit(PolicyNet().eval(), held, held, seed=0)
    assert (cal.sensor_score(held, np.zeros(50)) <= 1.0 + 1e-9).all()
    noisy = scans(0.05) / 3.5                     # five times the range noise
    assert (cal.sensor_score(noisy, np.zeros(50)) > 2.0).all()
    stuck = held.copy()
    stuck[:, 100:190] = stuck[:, 100:101]          # a quarter of the beams frozen
    assert (cal.sensor_score(stuck, np.zeros(50)) > 5.0).all()
    assert cal.sensor_score(held[:1], np.array([0.25]))[0] == pytest.approx(0.25 / 0.02)
    assert raise_collapsed(np.array([0.0, 0.2]), np.array([True, True])) == pytest.approx([0.15, 0.2])


def test_fit_calibrates_on_the_held_out_split():
    torch.manual_seed(0)
    net = PolicyNet().eval()
    rng = np.random.default_rng(0)
    x_train, x_held = rng.random((200, 360), np.float32), rng.random((50, 360), np.float32)
    reference, cal = fit(net, x_train, x_held, seed=0)
    assert reference.shape == (200, 90) and cal.held_out == 50
    novelty = NoveltyIndex(reference, cal.config.k).distance(scan_cells(x_held, 4))
    # By construction 90% of the held-out states lie at or below the quantile.
    assert (novelty <= cal.novelty_at_quantile + 1e-9).mean() == pytest.approx(0.9, abs=0.02)
    assert cal.collapse_floor > 0


def calibrated_model_file(path, net) -> str:
    rng = np.random.default_rng(1)
    reference, cal = fit(net, rng.random((100, 360), np.float32), rng.random((40, 360), np.float32), seed=0)
    save_model(path, net, {**CARD, "uncertainty": cal.as_card("combined")}, reference)
    return str(path)


def test_the_model_file_carries_the_reference_and_refuses_half_of_it(tmp_path):
    torch.manual_seed(0)
    net = PolicyNet().eval()
    model = load_model(calibrated_model_file(tmp_path / "m.pt", net))
    assert model.novelty is not None and model.novelty.reference.shape == (100, 90)
    assert model.card["uncertainty"]["estimator"] == "combined"
    with pytest.raises(ModelError, match="go together"):
        save_model(tmp_path / "n.pt", net, {**CARD, "uncertainty": model.card["uncertainty"]})
    # A file whose card promises a reference it does not hold is refused on load.
    blob = torch.load(tmp_path / "m.pt", weights_only=True)
    blob["novelty_reference"] = torch.zeros(5, 7)
    torch.save(blob, tmp_path / "bad.pt")
    with pytest.raises(ModelError, match=r"no novelty reference of \(N, 90\)"):
        load_model(tmp_path / "bad.pt")
    # A scale of zero would make every u NaN (0 / 0): refused by name.
    blob = torch.load(tmp_path / "m.pt", weights_only=True)
    card = json.loads(blob["card"])
    card["uncertainty"]["mc_at_quantile"] = 0.0
    blob["card"] = json.dumps(card)
    torch.save(blob, tmp_path / "zero.pt")
    with pytest.raises(ModelError, match="mc_at_quantile must be a finite number"):
        load_model(tmp_path / "zero.pt")


def collapsed_net() -> PolicyNet:
    """A network whose hidden layer is off for every input: all MC passes agree, u_mc = 0,
    and its command is the head's bias whatever the scan: wrong and sure of itself."""
    torch.manual_seed(0)
    net = PolicyNet().eval()
    with torch.no_grad():
        net.fc.bias.fill_(-1e3)
        net.head.bias.copy_(torch.tensor([0.2, 0.0]))
    return net


def scan_msg(seq: int) -> dict:
    r = np.full(360, 1.0, np.float32)
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
            "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(r)}


@pytest.mark.parametrize("estimator", ["mc", "combined"])
def test_a_collapsed_policy_is_reported_as_doubt_not_confidence(bus, robot, start_service, tmp_path, estimator):
    path = calibrated_model_file(tmp_path / "collapsed.pt", collapsed_net())
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", path, "--seed", "1", "--uncertainty", estimator)
    assert bus.alive(f"nav/{robot}/alive/policy")
    bus.put(f"nav/{robot}/scan", scan_msg(1))
    m = take(out, lambda m: m["seq"] == 1)
    assert m["u_mc"] == pytest.approx(0.0, abs=1e-9) and m["collapsed"] is True
    assert m["u"] >= 0.15 and m["uncertainty"] == estimator
    assert bus.query(f"nav/{robot}/policy/status")["collapsed"] == 1
    assert svc.stop() == 0


def test_novelty_needs_a_model_that_has_a_reference(tmp_path):
    torch.manual_seed(0)
    save_model(tmp_path / "plain.pt", PolicyNet(), CARD)
    done = subprocess.run([sys.executable, "-m", "services.policy", "--model", str(tmp_path / "plain.pt"),
                           "--uncertainty", "novelty"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    [line] = done.stderr.strip().splitlines()
    assert "has no novelty reference" in line and "--uncertainty mc" in line
