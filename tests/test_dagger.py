"""wary dagger: the gate, and one short round end to end in the real stack."""
import json

import numpy as np
from test_trainer import toy

from navpolicy.dataset import load
from navpolicy.modelcard import DEFAULT_MODEL
from navpolicy.modelfile import load_model
from wary import cli
from wary.dagger import compose_estimator, gate


def test_gates_keep_uncertain_states_a_same_size_random_subset_or_all_capped_by_the_budget():
    u = np.array([0.1, 0.3, np.nan, 0.25, 0.5, 0.05], np.float32)
    keep, uncertain = gate(u, "uncertainty", 0.2, budget=10, rng=np.random.default_rng(0))
    assert keep.tolist() == [1, 3, 4] and uncertain.tolist() == [1, 3, 4]
    keep, _ = gate(u, "uncertainty", 0.2, budget=2, rng=np.random.default_rng(0))
    assert keep.tolist() == [1, 4]   # the most uncertain first
    keep, _ = gate(u, "uniform", 0.2, budget=10, rng=np.random.default_rng(0))
    assert len(keep) == 3 and len(set(keep.tolist())) == 3
    assert gate(u, "all", 0.2, budget=10, rng=np.random.default_rng(0))[0].tolist() == list(range(6))
    assert len(gate(u, "all", 0.2, budget=4, rng=np.random.default_rng(0))[0]) == 4


def test_one_round_end_to_end(tmp_path, monkeypatch):
    assert cli.main(["collect", "--duration", "3", "--out", str(tmp_path / "p1")]) == 0
    out = tmp_path / "dagger"
    argv = ["dagger", "--data", str(tmp_path / "p1"), "--rounds", "1", "--duration", "3",
            "--gate", "all", "--budget", "5", "--epochs", "2", "--out", str(out),
            "--cache", str(tmp_path / "cache"), "--final", str(tmp_path / "final.pt")]
    monkeypatch.setattr("sys.argv", ["wary", *argv])   # what the cards record as the command
    assert cli.main(argv) == 0
    r = json.loads((out / "round-1" / "round.json").read_text())
    # The stack waits for the learner's command, not the expert's: an expert that falls behind
    # on a busy machine loses a label, which the extraction counts.
    assert r["visited"] + r["extraction"]["dropped"].get("no expert label", 0) == 16
    assert r["labels"] == 5 and r["aggregate_samples"] == 16 + 5
    rows = r["states"]["rows"]
    assert len(rows) == r["visited"] and sum(row[5] for row in rows) == 5
    assert sum(row[3] is not None for row in rows) >= len(rows) - 2   # u recorded for (nearly) every state
    assert r["u"]["above_threshold"] == sum(row[4] for row in rows)
    labels = load([out / "round-1" / "labels.npz"], cache=None)
    assert len(labels) == 5 and labels.y.shape == (5, 2)
    model = load_model(tmp_path / "final.pt", r["model"]["sha256"])
    assert model.card["data"]["samples"] == 21 and model.card["command"].startswith("wary dagger")
    assert load_model(out / "round-0" / "model.pt").card["data"]["samples"] == 16
    # Every round's model carries the shipped model's reference network (no --model to take one from).
    shipped = load_model(DEFAULT_MODEL)
    for path in (out / "round-0" / "model.pt", tmp_path / "final.pt"):
        reference = load_model(path).card["reference"]
        assert reference["taken_from"] == f"{DEFAULT_MODEL} (sha256 {shipped.sha256})", path
        assert reference["training"] == shipped.card["reference"]["training"]
    assert r["uncertainty"] == compose_estimator()


def test_a_learner_that_runs_the_reference_u_needs_a_reference_and_says_so_before_any_run(tmp_path, capsys):
    argv = ["dagger", "--data", str(tmp_path / "toy.npz"), "--out", str(tmp_path / "d"), "--no-reference",
            "--uncertainty", "reference"]
    toy().save(tmp_path / "toy.npz")
    assert cli.main(argv) == 2
    [line] = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("wary dagger: error:") and "needs a model with a reference network" in line
    assert "--reference-from" in line and not (tmp_path / "d" / "round-0").exists()
    assert cli.main([*argv[:-1], "oracle"]) == 2
    assert "--uncertainty must be one of" in capsys.readouterr().err


def test_the_rounds_carry_the_reference_of_the_model_they_start_from_else_the_shipped_ones(tmp_path):
    import argparse
    import shutil

    from navpolicy.modelfile import save_model
    from navpolicy.network import PolicyNet
    from navpolicy.preprocess import Preprocessing
    from wary.dagger import reference_of_rounds

    start = tmp_path / "start.pt"
    shutil.copy(DEFAULT_MODEL, start)
    plain = tmp_path / "plain.pt"
    save_model(plain, PolicyNet(), {"name": "plain", "data": {}, "metrics": {}, "command": "pytest"})

    def source(**options):
        args = argparse.Namespace(**{"model": None, "reference_from": None, "no_reference": False,
                                     "uncertainty": "combined", **options})
        found = reference_of_rounds(args, Preprocessing())
        return None if found is None else found.section["taken_from"].split(" (")[0]

    assert source(model=str(start)) == str(start)                  # --model holds one: its own
    assert source(model=str(plain)) == str(DEFAULT_MODEL)          # it holds none: the shipped one
    assert source() == str(DEFAULT_MODEL)                          # round 0 trains: the shipped one
    assert source(model=str(start), reference_from=str(DEFAULT_MODEL)) == str(DEFAULT_MODEL)
    assert source(model=str(start), no_reference=True) is None
