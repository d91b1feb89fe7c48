"""One inference library (navpolicy/inference.py): the same numbers as before it, and no other path."""
from __future__ import annotations

import json

import numpy as np
import pytest
from golden_inference import FIXTURE, answers, decode, load_models


@pytest.fixture(scope="module")
def golden():
    data = json.loads(FIXTURE.read_text())
    return data, answers(decode(data["scans"]), load_models())


def _same(expected, got, where=""):
    """got equals expected bit for bit; got's messages may carry more fields (the bands)."""
    if isinstance(expected, dict):
        assert isinstance(got, dict), where
        for k, v in expected.items():
            assert k in got, f"{where}/{k} missing"
            _same(v, got[k], f"{where}/{k}")
    elif isinstance(expected, list):
        assert isinstance(got, list) and len(got) == len(expected), where
        for i, (a, b) in enumerate(zip(expected, got)):
            _same(a, b, f"{where}[{i}]")
    else:
        assert type(got) is type(expected) and got == expected, f"{where}: {got!r} != {expected!r}"


@pytest.mark.parametrize("path", ["policy", "calibrate", "study", "stress"])
def test_every_inference_path_gives_the_numbers_it_gave_before_the_library(golden, path):
    data, got = golden
    _same(data["answers"][path], got[path], path)


# Files that may read model files themselves: the library, the commands that *edit* a model
# file (train one, add or carry a reference network, then check what they wrote; `wary conformal`
# reads through navpolicy.inference; the new-world study writes its round-zero model).
LOADERS = {"navpolicy/modelfile.py", "navpolicy/inference.py", "navpolicy/carry.py", "wary/train.py", "wary/reference.py",
           "wary/bench/uncertainty/dagger_new_world.py"}
# Inference's own steps (the passes, u, the collapse check): the library's, and wary
# reference's scale fitting (it measures the terms of the reference network it writes).
PRIMITIVES = ("mc_forward_batch(", "mc_forward(", "ensemble_forward_batch(", "publish_u(", "raise_collapsed(",
              "collapsed_states(")
STEPS_ALLOWED = {"wary/reference.py"}


def _sources():
    from conftest import ROOT
    skip = {".venv", "tests", "wary.egg-info", "runs", "wheels", "shared", ".git"}
    for top in sorted(ROOT.iterdir()):
        if top.name in skip or top.name.startswith("."):
            continue
        for path in [top] if top.suffix == ".py" else sorted(top.rglob("*.py")):
            yield str(path.relative_to(ROOT)), path.read_text()


def offenders(sources) -> list[str]:
    """Each file that reads a model file, or takes an inference step, outside the library."""
    found = []
    for rel, text in sources:
        found += [f"{rel}: {w}" for w in ("load_model", "torch.load(") if w in text and rel not in LOADERS]
        found += [f"{rel}: {w}" for w in PRIMITIVES
                  if w in text and not rel.startswith("navpolicy/") and rel not in STEPS_ALLOWED]
    return found


def test_no_model_loading_or_inference_outside_the_library():
    assert offenders(_sources()) == [], "inference goes through navpolicy.inference.Predictor alone"


def test_the_grep_finds_a_path_of_its_own():
    text = "from navpolicy.modelfile import load_model\nnet = load_model(p).net\nmc_forward_batch(net, x, 20, g)\n"
    assert offenders([("wary/new.py", text)]) == ["wary/new.py: load_model", "wary/new.py: mc_forward_batch("]
    assert offenders([("wary/train.py", "load_model(out)")]) == []


@pytest.mark.parametrize("estimator", ["mc", "reference", "ensemble"])
def test_a_warmed_up_predictor_answers_the_golden_scans_as_a_cold_one(golden, estimator):
    """The policy service warms its predictor before the first scan; that pass draws masks of
    its own, so a seeded policy's answers are those it gave without it."""
    from golden_inference import DEFAULT, ENSEMBLE, SEED

    from navpolicy.inference import Predictor
    data, _ = golden
    scans = decode(data["scans"])
    path = ENSEMBLE if estimator == "ensemble" else DEFAULT
    cold, warm = (Predictor.load(path, estimator=estimator, seed=SEED) for _ in range(2))
    warm.warm_up()
    for rows in (scans[:4], scans[4:]):      # two batches: the stream goes on the same after
        a, b = cold.predict(rows, [0.12] * len(rows)), warm.predict(rows, [0.12] * len(rows))
        assert np.array_equal(a.rows(), b.rows(), equal_nan=True)
