"""The learned error estimate (u `reference`, issue 26): its formula, its file, its service, its command.

Expected values from navpolicy/reference.py's docstring (docs/uncertainty.md): gap = |v - v_ref|
+ |w - w_ref|; e = max(gap / gap_q, u_mc / mc_q); step = 3 clip((novelty / novelty_q - 0.8) /
0.4, 0, 1); u = 0.10 max(e + step, the sensor's score where above 1), 0.10 the contract's medium
threshold."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, take
from test_uncertainty import CARD, scan_msg

from navpolicy.modelfile import ModelError, load_model, save_model
from navpolicy.network import NetConfig, PolicyNet, deterministic_forward
from navpolicy.reference import ReferenceScales, reference_gap, reference_u
from navpolicy.uncertainty import fit

SCALES = ReferenceScales(gap_at_quantile=0.1, mc_at_quantile=0.05, novelty_at_quantile=2.0)


def test_the_formula_at_hand_computed_points():
    gap, u_mc = np.array([0.1, 0.0, 0.3, 0.0]), np.array([0.025, 0.0, 0.0, 0.1])
    novelty, sensor = np.array([2.0, 10.0, 1.0, 1.6]), np.array([0.5, 10.0, 0.0, 0.0])
    # 1: e = max(1, 0.5) = 1, step 3 * (1 - 0.8) / 0.4 = 1.5 -> 0.25; 2: nothing but a far scan
    # and a broken sensor: max(0 + 3, 10) -> 1.0; 3: novelty below the step: e = 3 -> 0.3;
    # 4: MC alone, e = 2, at the step's start (1.6 / 2 = 0.8): step 0 -> 0.2.
    assert reference_u(gap, u_mc, novelty, sensor, SCALES) == pytest.approx([0.25, 1.0, 0.3, 0.2])
    # A training-like sensor score (<= 1) never ranks a scan; a faulty one (> 1) sets u alone.
    assert reference_u(np.zeros(2), np.zeros(2), np.ones(2), np.array([0.99, 1.5]), SCALES) == \
        pytest.approx([0.0, 0.15])


def test_an_unfamiliar_scan_is_flagged_even_when_policy_and_reference_agree_confidently_and_wrongly():
    # Both networks wrong alike (gap 0) and MC dropout sure of it (spread 0): past 1.2 quantiles
    # of novelty the step alone puts u at 0.30, above the matrix's high threshold 0.15.
    u = reference_u(np.zeros(3), np.zeros(3), np.array([2.4, 5.0, 100.0]), np.zeros(3), SCALES)
    assert u == pytest.approx([0.3, 0.3, 0.3]) and (u > 0.15).all()


def test_the_gap_is_the_l1_distance_to_the_references_command_and_the_same_in_any_batch():
    torch.manual_seed(3)
    ref = PolicyNet().eval()
    x = torch.rand(9, 360)
    command = np.random.default_rng(0).normal(size=(9, 2))
    with torch.no_grad():
        expected = np.abs(command - ref(x).numpy().astype(np.float64)).sum(axis=1)
    threads = torch.get_num_threads()
    torch.set_num_threads(1)        # as the policy service runs (--threads 1)
    try:
        gap = reference_gap(ref, x, command)
        alone = [reference_gap(ref, x[i:i + 1], command[i:i + 1])[0] for i in range(9)]
    finally:
        torch.set_num_threads(threads)
    assert gap == pytest.approx(expected, abs=1e-6)
    # A --fleet robot's u is the one it gets alone: each scan's gap bit for bit in a batch of one.
    assert alone == gap.tolist()


def reference_file(path, net: PolicyNet, ref: PolicyNet, scales=SCALES, card_extra=None) -> str:
    rng = np.random.default_rng(1)
    cells, cal = fit(net, rng.random((60, 360), np.float32), rng.random((30, 360), np.float32), seed=0)
    card = {**CARD, "uncertainty": cal.as_card("reference"),
            "reference": {"scales": scales.as_card(), **(card_extra or {})}}
    save_model(path, net, card, cells, reference=ref)
    return str(path)


def nets(*seeds, **config):
    out = []
    for s in seeds:
        torch.manual_seed(s)
        out.append(PolicyNet(NetConfig(**config)).eval())
    return out


def test_the_model_file_holds_the_reference_and_refuses_a_bad_one(tmp_path):
    net, ref = nets(0, 1)
    model = load_model(reference_file(tmp_path / "r.pt", net, ref))
    x = torch.rand(4, 360)
    assert torch.equal(deterministic_forward(model.reference, x), deterministic_forward(ref, x))
    assert model.reference_scales == SCALES
    with pytest.raises(ModelError, match="reference section and the reference network go together"):
        save_model(tmp_path / "n.pt", net, {**CARD, "reference": {"scales": SCALES.as_card()}})
    [other] = nets(2, hidden=32)
    with pytest.raises(ModelError, match="architecture and preprocessing"):
        reference_file(tmp_path / "o.pt", net, other)
    bad = ReferenceScales(0.0, 0.05, 2.0)
    path = reference_file(tmp_path / "b.pt", net, ref, scales=bad)
    with pytest.raises(ModelError, match="bad reference section.*gap_at_quantile must be a finite number > 0"):
        load_model(path)


def test_the_step_reads_a_heading_free_novelty_and_an_older_card_its_cells(tmp_path):
    """The step's novelty (docs/uncertainty.md): the scan's 90 cells (4 beams min-pooled)
    sorted, so a taught scan turned by whole cells is as familiar as itself; a card written
    before `config.novelty` existed meant the cells as they are."""
    from navpolicy.inference import Predictor
    net, ref = nets(0, 1)
    rng = np.random.default_rng(1)
    x_train = rng.random((60, 360), np.float32)
    cells, cal = fit(net, x_train, rng.random((30, 360), np.float32), seed=0)
    card = {**CARD, "uncertainty": cal.as_card("reference"), "reference": {"scales": SCALES.as_card()}}
    save_model(tmp_path / "free.pt", net, card, cells, reference=ref)
    old = {**card["reference"]["scales"], "config": {k: v for k, v in card["reference"]["scales"]["config"].items()
                                                      if k != "novelty"}}
    save_model(tmp_path / "old.pt", net, {**card, "reference": {"scales": old}}, cells, reference=ref)
    # A taught scan (ranges 0.12-3.5 m: preprocessed, they are x_train's own values), turned by 8
    # cells, and its cells shuffled: the blind spot docs/uncertainty.md names (a reordering of
    # familiar ranges is familiar to the step; u then rests on the gap and MC spread).
    taught = (x_train[:1] * 3.5).astype(np.float32)
    turned = np.roll(taught, 32, axis=1)
    shuffled = taught.reshape(90, 4)[np.random.default_rng(2).permutation(90)].reshape(1, 360)
    for name, same in (("free.pt", True), ("old.pt", False)):
        p = Predictor.load(tmp_path / name, estimator="reference", seed=0)
        novelty = p.predict(np.concatenate([taught, turned, shuffled]), [0.0]).components["novelty"]
        if same:
            assert novelty[1:] == pytest.approx([novelty[0]] * 2, abs=1e-5), novelty
        else:          # in cell space neither is its own nearest neighbour any more
            assert (novelty[1:] > novelty[0] + 0.1).all(), novelty
    assert load_model(tmp_path / "old.pt").reference_scales.config.novelty == "cells"
    bad = {**old, "config": {**old["config"], "novelty": "sideways"}}
    save_model(tmp_path / "bad.pt", net, {**card, "reference": {"scales": bad}}, cells, reference=ref)
    with pytest.raises(ModelError, match="config.novelty must be one of cells, heading_free, got 'sideways'"):
        load_model(tmp_path / "bad.pt")


def test_a_world_dagger_taught_leaves_the_step_and_a_world_it_did_not_stays_in_it(tmp_path):
    """What lets DAgger in a new building make the robot fast there (docs/uncertainty.md):
    the step's novelty (heading-free cells, k = 5 neighbours) over its scale (the 90th
    percentile of held-out scans' distance to the training scans of other runs). Taught only
    the training world, a generated world's states lie past the step's top (1.2 scales:
    step(0.8, 0.4)); taught that world from 16 spawns, as a DAgger round of 16 runs sees it,
    its states from two spawns it was not taught from lie below the step's start (0.8), and
    the house, which it was never taught, stays past the top. Taught as many states from 4
    spawns, the unused spawns stay past the top: what docs/training.md means by spreading a
    round's runs over many spawns."""
    from common.robot import RANGE_MIN
    from navpolicy.preprocess import Preprocessing, preprocess
    from navpolicy.reference import ReferenceConfig, step_cells
    from navpolicy.uncertainty import NoveltyIndex, held_out_run_novelty, scan_cells
    from wary.states import expert_drive
    from worlds.generate import write_world

    def cells(world, seeds, ticks=100):
        return [step_cells(scan_cells(preprocess(expert_drive(world, s, ticks)[0], RANGE_MIN, Preprocessing()), 4),
                           ReferenceConfig(novelty="heading_free")) for s in seeds]

    def taught(runs):      # the model's index and scale, on a random 80/20 split as training makes it
        x, run = np.concatenate(runs), np.concatenate([np.full(len(r), i) for i, r in enumerate(runs)])
        order = np.random.default_rng(0).permutation(len(x))
        test, train = order[:len(x) // 5], order[len(x) // 5:]
        scale = np.quantile(held_out_run_novelty(x[train], run[train], x[test], run[test], 5), 0.9)
        return lambda states: NoveltyIndex(x[train], 5).distance(states) / scale

    new_world = str(write_world(101, tmp_path / "indoor_101.xml"))
    demonstrations = cells("turtlebot3_world", range(4))
    unused_spawns, house = np.concatenate(cells(new_world, (5000, 5001))), np.concatenate(cells("house", (5000,)))
    before = taught(demonstrations)
    after = taught(demonstrations + cells(new_world, range(16), ticks=50))
    assert np.mean(before(unused_spawns) >= 1.2) >= 0.9
    assert np.mean(after(unused_spawns) < 0.8) >= 0.75
    assert np.mean(after(house) >= 1.2) >= 0.75
    few_spawns = taught(demonstrations + cells(new_world, range(4), ticks=200))
    assert np.mean(few_spawns(unused_spawns) >= 1.2) >= 0.75


def test_the_policy_service_publishes_the_reference_u_and_its_gap(bus, robot, start_service, tmp_path):
    net, ref = nets(0, 1)
    path = reference_file(tmp_path / "r.pt", net, ref)
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", path, "--uncertainty", "reference", "--seed", "4")
    assert bus.alive(f"nav/{robot}/alive/policy")
    bus.put(f"nav/{robot}/scan", scan_msg(1))
    m = take(out, lambda m: m["seq"] == 1)
    x = torch.full((1, 360), 1.0 / 3.5)          # the scan's 1.0 m on every beam, preprocessed
    with torch.no_grad():
        v_ref, w_ref = ref(x)[0].tolist()
    assert m["uncertainty"] == "reference"
    assert m["reference_gap"] == pytest.approx(abs(m["v"] - v_ref) + abs(m["w"] - w_ref), abs=1e-6)
    step = 3 * min(max((m["novelty"] / 2.0 - 0.8) / 0.4, 0), 1)
    e = max(m["reference_gap"] / 0.1, m["u_mc"] / 0.05)
    sensor = m["sensor"] if m["sensor"] > 1 else 0
    assert m["u"] == pytest.approx(max(0.10 * max(e + step, sensor), 0.15 if m["collapsed"] else 0), rel=1e-6)
    # Familiarity: 1 below the step's start, 0 past its top, the complement of the step's climb.
    assert m["familiarity"] == pytest.approx(1 - step / 3, abs=1e-9)
    assert svc.stop() == 0


def test_familiarity_is_one_where_the_step_has_not_started_and_zero_past_its_top():
    from navpolicy.reference import unfamiliarity
    # The step climbs from 0.8 to 1.2 quantiles of novelty (SCALES: quantile 2.0).
    novelty = np.array([0.0, 1.6, 2.0, 2.4, 9.0])
    assert unfamiliarity(novelty, SCALES) == pytest.approx([0.0, 0.0, 0.5, 1.0, 1.0])


def plain_file(path) -> str:
    """A calibrated model file without a reference network, as `wary train` writes one."""
    [net] = nets(0)
    rng = np.random.default_rng(1)
    cells, cal = fit(net, rng.random((60, 360), np.float32), rng.random((30, 360), np.float32), seed=0)
    save_model(path, net, {**CARD, "uncertainty": cal.as_card("combined")}, cells)
    return str(path)


def test_a_model_without_a_reference_is_refused_for_the_reference_u_in_one_line(tmp_path):
    done = subprocess.run([sys.executable, "-m", "services.policy", "--model", plain_file(tmp_path / "p.pt"),
                           "--uncertainty", "reference"], cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode != 0
    [line] = done.stderr.strip().splitlines()
    assert "holds no reference network" in line and "wary reference" in line


def test_wary_up_refuses_a_model_without_a_reference_before_anything_starts(tmp_path):
    # compose.yaml's policy runs `--uncertainty reference` (docs/uncertainty.md): a model it
    # cannot serve is a usage error of the run, not a stack that starts and stands still.
    done = wary("up", "--lockstep", "--duration", "1", "--model", plain_file(tmp_path / "p.pt"),
                "--out", str(tmp_path / "runs"), timeout=120)
    [line] = done.stderr.strip().splitlines()
    assert done.returncode == 2 and line.startswith("wary up: error: --model: ") and "holds no reference network" in line
    assert not (tmp_path / "runs").exists()


def wary(*argv, timeout=300):
    return subprocess.run([sys.executable, "-m", "wary.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_wary_reference_refuses_its_own_input_and_bad_options_in_one_line(tmp_path):
    model = tmp_path / "m.pt"
    model.write_bytes((ROOT / "models" / "seed-phase2.5.pt").read_bytes())
    before = model.read_bytes()
    for argv, words in ((["--out", str(model)], "is the input"),
                        (["--out", str(tmp_path / "x.pt"), "--worlds", "0"], "--worlds must be at least 1"),
                        (["--out", str(model / "x.pt")], "is a file")):
        done = wary("reference", "--model", str(model), *argv)
        assert done.returncode == 2, done.stderr
        [line] = done.stderr.strip().splitlines()
        assert line.startswith("wary reference: error:") and words in line, line
    done = wary("reference", "--model", str(tmp_path / "none.pt"), "--out", str(tmp_path / "x.pt"))
    assert done.returncode == 2 and "no such file" in done.stderr
    assert model.read_bytes() == before


def test_wary_reference_on_a_tiny_corpus_writes_a_model_the_policy_can_serve(tmp_path):
    out = tmp_path / "r.pt"
    done = wary("reference", "--model", str(ROOT / "models" / "seed-phase2.5.pt"), "--out", str(out),
                "--worlds", "1", "--runs", "1", "--ticks", "20", "--epochs", "1")
    assert done.returncode == 0, done.stderr[-2000:]
    model, shipped = load_model(out), load_model(ROOT / "models" / "seed-phase2.5.pt")
    assert model.card["training"]["weights_sha256"] == shipped.card["training"]["weights_sha256"]
    assert model.card["reference"]["corpus"]["worlds"] == ["turtlebot3_world", "indoor_5"]
    assert model.card["reference"]["corpus"]["samples"] == 40       # 2 worlds x 1 run x 20 scans
    scales = model.reference_scales
    assert min(scales.gap_at_quantile, scales.mc_at_quantile, scales.novelty_at_quantile) > 0
    # Another model keeps the same judge: --reference-from takes the network as it is.
    again = tmp_path / "e.pt"
    done = wary("reference", "--model", str(ROOT / "models" / "ensemble.pt"), "--reference-from", str(out),
                "--out", str(again))
    assert done.returncode == 0, done.stderr[-2000:]
    reused = load_model(again)
    x = torch.rand(3, 360)
    assert torch.equal(deterministic_forward(reused.reference, x), deterministic_forward(model.reference, x))
    assert len(reused.members) == 5 and reused.card["reference"]["taken_from"].startswith(str(out))
    done = wary("reference", "--model", str(out), "--reference-from", plain_file(tmp_path / "p.pt"),
                "--out", str(tmp_path / "z.pt"))
    assert done.returncode == 2 and "holds no reference network" in done.stderr.strip().splitlines()[-1]
