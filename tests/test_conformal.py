"""Conformal bands (navpolicy/conformal.py): the quantile of the spec, coverage on exchangeable
data, and the policy publishing band_v, band_w over real Zenoh (or saying why it cannot)."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
import torch
from conftest import ROOT, take
from test_policy_service import model_file, scan, wall_ahead

from navpolicy.conformal import Bands, conformal_quantile, covered, fit


def test_the_quantile_is_the_ceil_n_plus_1_rank_of_the_spec():
    scores = [0.5, 0.1, 0.4, 0.2, 0.3, 0.9, 0.7, 0.6, 0.8]           # n = 9
    # rank ceil((n + 1)(1 - alpha)): alpha 0.1 -> 9th smallest, 0.2 -> 8th, 0.5 -> 5th, 0.25 -> ceil(7.5) = 8th
    assert conformal_quantile(scores, 0.1) == 0.9
    assert conformal_quantile(scores, 0.2) == 0.8
    assert conformal_quantile(scores, 0.5) == 0.5
    assert conformal_quantile(scores, 0.25) == 0.8
    assert conformal_quantile(scores[:8], 0.1) == math.inf          # ceil(9 * 0.9) = 9 > 8: no finite band
    # 19 scores 1..19, alpha 0.1: rank ceil(20 * 0.9) = 18, not the plain 90th percentile (17.2)
    assert conformal_quantile(np.arange(1.0, 20.0), 0.1) == 18.0


def test_fit_divides_each_residual_by_its_normaliser_plus_the_floor():
    commands = np.zeros((9, 2))
    labels = np.array([[k, 2 * k] for k in (1, 2, 3, 4, 5, 6, 7, 8, 9)], float)
    norm = np.ones(9)                                    # median 1: floor 0.1, sigma 1.1 everywhere
    bands = fit(commands, labels, norm, "spread", coverage=0.8)
    assert bands.floor == pytest.approx(0.1) and bands.n == 9
    assert bands.q_v == pytest.approx(8 / 1.1) and bands.q_w == pytest.approx(16 / 1.1)   # the 8th of 9
    band_v, band_w = bands.half_widths(np.array([0.0, 1.0]))
    assert band_v == pytest.approx([0.1 * 8 / 1.1, 8.0]) and band_w == pytest.approx([0.1 * 16 / 1.1, 16.0])
    with pytest.raises(ValueError, match="too few"):
        fit(commands[:5], labels[:5], norm[:5], "spread", coverage=0.9)


def test_coverage_on_exchangeable_data_is_within_binomial_bounds():
    """Heteroscedastic data, the normaliser the noise's own scale: 400 independent splits of
    99 calibration and 50 test points. Each split's coverage is Beta(90, 10) (mean exactly
    0.90); the mean over the splits has sd ~0.0026, so 0.90 +- 0.011 is 4 sd. The band
    adapts: the noisiest and the calmest halves are covered alike."""
    rng = np.random.default_rng(7)
    hits, calm, noisy = [], [], []
    for _ in range(400):
        x = rng.uniform(0.0, 1.0, 149)
        scale = 0.05 + x                                  # the noise grows 20x across x
        y = np.stack([np.sin(3 * x), np.cos(3 * x)], 1) + scale[:, None] * rng.standard_normal((149, 2))
        command = np.stack([np.sin(3 * x), np.cos(3 * x)], 1)
        bands = fit(command[:99], y[:99], scale[:99], "spread", coverage=0.9)
        bv, bw = bands.half_widths(scale[99:])
        inside = np.abs(y[99:] - command[99:]) <= np.stack([bv, bw], 1)
        hits.append(inside.mean(0))
        calm.append(inside[x[99:] < 0.5].mean())
        noisy.append(inside[x[99:] >= 0.5].mean())
    assert np.abs(np.mean(hits, 0) - 0.90).max() < 0.011
    assert abs(np.mean(calm) - 0.90) < 0.03 and abs(np.mean(noisy) - 0.90) < 0.03


def test_covered_counts_each_component_and_both():
    c = covered(np.zeros((4, 2)), np.array([[0.1, 0.1], [0.3, 0.1], [0.1, 0.3], [0.3, 0.3]]),
                np.full(4, 0.2), np.full(4, 0.2))
    assert (c["v"], c["w"], c["both"], c["width_v"], c["states"]) == (0.5, 0.5, 0.25, 0.2, 4)


def test_a_bad_section_is_refused_by_bands_and_reported_by_the_predictor(tmp_path):
    good = {"coverage": 0.9, "normaliser": "reference_gap", "q_v": 0.3, "q_w": 1.6, "floor": 0.005, "n": 1000}
    assert Bands.from_card(good).q_w == 1.6
    for bad in ({"q_v": -1.0}, {"normaliser": "vibes"}, {"coverage": 1.5}, {"floor": 0.0}, {"q_w": math.inf}):
        with pytest.raises(ValueError):
            Bands.from_card({**good, **bad})
    from navpolicy.inference import Predictor, load
    path = with_conformal(tmp_path / "bad.pt", {"mc": {**good, "q_v": -1.0}})
    p = Predictor(load(path), "combined", seed=0)
    assert p.bands is None and "\n" not in p.band_problem and "q_v must be" in p.band_problem
    out = p.predict(wall_ahead()[None], 0.12)
    assert "band_v" not in out.components and out.u is not None and math.isfinite(out.u[0])
    stale = load(path)
    stale.card["conformal"] = {**stale.card["conformal"], "sources": {"mc": good}}
    stale.reference.head.bias.data += 0.01                     # a new reference under the old card
    assert "fitted for other weights" in Predictor(stale, "combined").band_problem
    p = Predictor(load(model_file(tmp_path / "plain.pt", "plain")), "mc", seed=0)
    assert "no conformal calibration" in p.band_problem and "band_v" not in p.predict(wall_ahead()[None], 0.12).components


def with_conformal(path, sources) -> str:
    """models/seed-phase2.5.pt with a hand-made conformal section (weights unchanged)."""
    from navpolicy.inference import calibrated_weights, load
    from navpolicy.modelfile import save_model
    m = load(ROOT / "models" / "seed-phase2.5.pt")
    card = {**m.card, "conformal": {"coverage": 0.9, "sources": sources, "weights_sha256": calibrated_weights(m)}}
    save_model(path, m.net, card, m.novelty.reference, m.members[1:], m.reference)
    return str(path)


def test_the_shipped_models_carry_their_bands():
    from navpolicy.inference import Predictor, load
    for name, sources in (("seed-phase2.5.pt", {"mc"}), ("ensemble.pt", {"mc", "ensemble"})):
        model = load(ROOT / "models" / name)
        assert set(model.card["conformal"]["sources"]) == sources, name
        for source in sources:
            bands = Bands.from_card(model.card["conformal"]["sources"][source])
            assert bands.normaliser == "reference_gap" and bands.n == 1000 and bands.coverage == 0.9
        assert Predictor(model, "combined").band_problem is None


def first_answer(bus, robot, start_service, path, estimator):
    """The policy service on `path` with `estimator`, and its message for one scan of a wall ahead."""
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", path, "--seed", "0", "--uncertainty", estimator)
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    bus.put(f"nav/{robot}/scan", scan(1, wall_ahead()))
    m = take(out, lambda m: m.get("seq") == 1, timeout=15)
    assert m is not None, svc.output()
    return m, svc


def test_the_policy_publishes_the_bands_beside_u_over_zenoh(bus, robot, start_service, tmp_path):
    q = {"coverage": 0.9, "normaliser": "reference_gap", "q_v": 0.25, "q_w": 1.5, "floor": 0.005, "n": 1000}
    m, _ = first_answer(bus, robot, start_service, with_conformal(tmp_path / "banded.pt", {"mc": q}), "reference")
    assert isinstance(m["band_v"], float) and isinstance(m["band_w"], float) and m["u"] > 0
    assert m["band_v"] == pytest.approx(0.25 * (m["reference_gap"] + 0.005), rel=1e-12)
    assert m["band_w"] == pytest.approx(1.5 * (m["reference_gap"] + 0.005), rel=1e-12)
    assert bus.query(f"nav/{robot}/policy/status")["bands"] is True


def test_a_bad_calibration_is_one_line_and_u_is_still_served(bus, robot, start_service, tmp_path):
    path = with_conformal(tmp_path / "bad.pt", {"mc": {"coverage": 0.9, "normaliser": "reference_gap"}})
    m, svc = first_answer(bus, robot, start_service, path, "combined")
    assert "band_v" not in m and "band_w" not in m and math.isfinite(m["u"]) and m["uncertainty"] == "combined"
    said = [line for line in svc.output().splitlines() if "conformal" in line]
    assert len(said) == 1 and "bad conformal calibration" in said[0] and "no bands" in said[0], svc.output()
    status = bus.query(f"nav/{robot}/policy/status")
    assert status["bands"] is False and "q_v" in status["bands_problem"]


def test_wary_conformal_adds_the_section_and_keeps_the_weights(tmp_path):
    import subprocess
    import sys
    out = tmp_path / "c.pt"
    r = subprocess.run([sys.executable, "-m", "wary.cli", "conformal", "--model", str(ROOT / "models" / "seed-phase2.5.pt"),
                        "--out", str(out), "--ticks", "40"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    a = torch.load(ROOT / "models" / "seed-phase2.5.pt", weights_only=True)
    b = torch.load(out, weights_only=True)
    assert all(torch.equal(a["state_dict"][k], b["state_dict"][k]) for k in a["state_dict"])
    assert all(torch.equal(a["reference"][k], b["reference"][k]) for k in a["reference"])
    card = json.loads(b["card"])
    bands = Bands.from_card(card["conformal"]["sources"]["mc"])
    assert bands.n == 160 and bands.normaliser == "reference_gap" and "--ticks 40" in card["conformal"]["command"]
