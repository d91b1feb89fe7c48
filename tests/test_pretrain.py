"""wary pretrain: the driver taught on many generated buildings (wary/pretrain.py, models/README.md).

Expected values from the module's docstring: the corpus is turtlebot3_world and each style's
generated worlds, the scripted expert labelling every scan (a person or a learner may drive);
a second network of the same recipe with another seed is the file's reference network; the
held-out judge worlds (worlds/judge/) are never taught."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import torch
from conftest import ROOT

from navpolicy.inference import Predictor
from navpolicy.modelfile import load_model
from navpolicy.network import deterministic_forward

STYLES = ["apartment", "corridors", "open_plan", "legs", "tight"]
TINY = ["--worlds-per-style", "1", "--scripted-runs", "1", "--mirrored-runs", "0", "--person-runs", "1",
        "--dagger-runs", "1", "--ticks", "20", "--epochs", "1"]


def wary(*argv, timeout=600):
    return subprocess.run([sys.executable, "-m", "wary.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=timeout)


def test_a_tiny_pretraining_writes_a_driver_with_its_own_reference_network_that_the_policy_serves(tmp_path):
    out = tmp_path / "driver.pt"
    done = wary("pretrain", "--out", str(out), *TINY)
    assert done.returncode == 0, done.stderr[-2000:]
    model = load_model(out)
    corpus = model.card["pretraining"]
    assert corpus["styles"] == STYLES
    assert corpus["worlds"][0] == "turtlebot3_world" and len(corpus["worlds"]) == 1 + len(STYLES)
    assert [w.rsplit("_", 1)[0] for w in corpus["worlds"][1:]] == STYLES
    assert not any("judge" in w or w in ("house", "office", "cafeteria") for w in corpus["worlds"])
    # 6 worlds x 2 expert runs x 10 kept scans (20 ticks, one in 2), and a learner run each
    # that may end early at a contact.
    assert 120 < corpus["samples"] <= 180 == 6 * 3 * 10
    assert model.card["reference"]["corpus"]["samples"] == corpus["samples"]
    x = torch.rand(4, 360)
    # The reference network is another network (seed 1), not the driver.
    assert not torch.equal(deterministic_forward(model.reference, x), deterministic_forward(model.net, x))
    p = Predictor(model, estimator="reference", seed=0).predict(np.full((2, 360), 1.0, np.float32), [0.12, 0.12])
    assert p.u is not None and np.all(np.isfinite(p.u))
    assert np.all((p.components["familiarity"] >= 0) & (p.components["familiarity"] <= 1))


def test_pretrain_refuses_an_existing_file_and_bad_options_in_one_line(tmp_path):
    model = tmp_path / "m.pt"
    model.write_bytes(b"mine")
    for argv, words in ((["--out", str(model)], "exists: give --overwrite"),
                        (["--out", str(ROOT / "models" / "driver.pt"), "--overwrite"], "shipped"),
                        (["--out", str(tmp_path / "x.pt"), "--ticks", "0"], "--ticks must be"),
                        (["--out", str(tmp_path / "x.pt"), "--learner-from", str(tmp_path / "none.pt")],
                         "--learner-from")):
        done = wary("pretrain", *argv)
        assert done.returncode == 2, done.stderr
        [line] = done.stderr.strip().splitlines()
        assert line.startswith("wary pretrain: error:") and words in line, line
    assert model.read_bytes() == b"mine" and not (tmp_path / "x.pt").exists()


def test_the_shipped_driver_is_the_default_its_card_says_how_it_was_made_and_no_judge_world_taught_it():
    from common.files import file_sha256
    from navpolicy.modelcard import DEFAULT_MODEL
    path = ROOT / "models" / "driver.pt"
    sums = dict(reversed(line.split()) for line in (ROOT / "models" / "SHA256SUMS").read_text().splitlines())
    assert DEFAULT_MODEL == path and file_sha256(path) == sums["driver.pt"]
    model = load_model(path, sums["driver.pt"])
    corpus = model.card["pretraining"]
    assert corpus["styles"] == STYLES and corpus["worlds"][0] == "turtlebot3_world"
    judge = {p.stem for p in (ROOT / "worlds" / "judge").glob("*.xml")}
    assert judge and not judge & {w.rsplit("_", 1)[0] for w in corpus["worlds"]}
    # models/README.md: u is the judge's disagreement alone (no novelty step); familiarity beside it.
    assert model.reference_scales.config.step_height == 0.0
    assert model.reference is not None and "conformal" in model.card
    readme = (ROOT / "models" / "README.md").read_text()
    assert sums["driver.pt"] in readme and model.card["command"] in readme


def test_the_driver_table_sets_each_driver_beside_the_experts_runs_from_the_same_spawns(tmp_path):
    from wary.bench.driver_table import table
    head = "driver,world,spawn,mean_speed,collisions,shield_pct,u_high_pct,recoveries,distance_m\n"
    rows = ["policy:expert,w/a.xml,0,0.16,0,0.0,0.0,0,19.0", "policy:expert,w/a.xml,1,0.14,0,0.0,0.0,0,17.0",
            "m/d.pt,w/a.xml,0,0.12,0,1.5,4.0,1,14.0", "m/d.pt,w/a.xml,1,0.09,1,0.5,9.0,2,0.4"]
    csv_file = tmp_path / "results.csv"
    csv_file.write_text(head + "\n".join(rows) + "\n")
    [_, _, line] = table(csv_file)
    # (0.12 + 0.09) / (0.16 + 0.14) = 0.70; one collision; 1.5 % and 9.0 % at most; 3 recoveries;
    # one run under 1 m: stuck.
    assert line == "| d.pt | a | 0.70 (2 runs) | 1 | 1.5 % at most | 9.0 % at most | 3 | 1 |"
