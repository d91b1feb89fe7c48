"""navpolicy/modelcard.py: a launcher's look at a model file without torch. It must say of
every file what the policy's own loader would about the estimator (the same one line, or
nothing), refuse what is no model file in one line, build nothing a hostile pickle asks for,
and leave the weights to the policy, which refuses a file its card misrepresents before the
robot moves."""
from __future__ import annotations

import io
import pickle
import subprocess
import sys
import zipfile

import numpy as np
import pytest
import torch
from conftest import ROOT
from test_reference import nets, reference_file
from test_uncertainty import CARD

from navpolicy.inference import check_estimator
from navpolicy.modelcard import ESTIMATORS, ModelError, estimator_problem, read_card
from navpolicy.modelfile import load_model, save_model
from navpolicy.uncertainty import fit


def _files(tmp_path) -> dict:
    """One file of each kind the estimators tell apart (the ensemble: the shipped one)."""
    net, ref = nets(0, 1)
    rng = np.random.default_rng(1)
    cells, cal = fit(net, rng.random((60, 360), np.float32), rng.random((30, 360), np.float32), seed=0)
    save_model(tmp_path / "plain.pt", net, CARD)
    save_model(tmp_path / "novelty.pt", net, {**CARD, "uncertainty": cal.as_card("combined")}, cells)
    return {"plain": tmp_path / "plain.pt", "novelty": tmp_path / "novelty.pt", "ensemble": ROOT / "models" / "ensemble.pt",
            "reference": reference_file(tmp_path / "reference.pt", net, ref)}


def test_the_card_says_of_every_estimator_what_the_full_loader_says(tmp_path):
    for kind, path in _files(tmp_path).items():
        card, model = read_card(path), load_model(path)
        assert card.name == model.name
        for estimator in ESTIMATORS + ("sideways",):
            try:
                check_estimator(estimator, model)
                full = None
            except ModelError as exc:
                full = str(exc)
            assert estimator_problem(estimator, card.name, card.path, **card.holds()) == full, (kind, estimator)
    # And the spec's lines themselves (docs/uncertainty.md: the fix named).
    plain = read_card(tmp_path / "plain.pt")
    assert "has no novelty reference" in estimator_problem("combined", plain.name, plain.path, **plain.holds())
    assert estimator_problem("mc", plain.name, plain.path, **plain.holds()) is None


def test_what_is_no_model_file_is_refused_in_one_line(tmp_path):
    good = _files(tmp_path)["plain"].read_bytes()
    cases = {"garbage": b"not a model at all", "truncated": good[: len(good) // 2], "empty": b""}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(ModelError, match=rf"^model file {tmp_path / name}: not a torch file"):
            read_card(tmp_path / name)
    with pytest.raises(ModelError, match="cannot read"):
        read_card(tmp_path / "nowhere.pt")
    buffer = io.BytesIO()
    torch.save({"format": "something else", "card": "{}"}, buffer)
    (tmp_path / "other.pt").write_bytes(buffer.getvalue())
    with pytest.raises(ModelError, match="not a wary-policy/1 model"):
        read_card(tmp_path / "other.pt")


class _Exploit:
    def __reduce__(self):
        return (__import__("os").system, (f"touch {_Exploit.marker}",))


def test_a_pickle_that_asks_for_anything_but_torch_is_refused_unrun(tmp_path):
    _Exploit.marker = tmp_path / "pwned"
    with zipfile.ZipFile(tmp_path / "evil.pt", "w") as archive:
        archive.writestr("archive/data.pkl", pickle.dumps({"format": "wary-policy/1", "card": _Exploit()}))
    with pytest.raises(ModelError, match="has no place in a model file"):
        read_card(tmp_path / "evil.pt")
    assert not _Exploit.marker.exists()


def test_a_file_whose_card_promises_what_its_weights_are_not_stops_the_run_before_it_drives(tmp_path):
    """The launcher passes it (the card is in order); the policy's loader refuses it at start,
    and `wary up` ends naming the policy, with no run recorded as driven."""
    path = tmp_path / "nan.pt"
    net, ref = nets(0, 1)
    with torch.no_grad():
        ref.fc.weight[0, 0] = float("nan")
    reference_file(path, net, ref)
    assert estimator_problem("reference", **{"name": "x", "path": path}, **read_card(path).holds()) is None
    done = subprocess.run([sys.executable, "-m", "wary.cli", "up", "--lockstep", "--duration", "2", "--model",
                           str(path), "--out", str(tmp_path / "runs")], cwd=ROOT, capture_output=True, text=True,
                          timeout=180)
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "error: policy exited with status 1 before it was ready" in done.stderr, done.stderr[-2000:]
    assert "the reference network has NaN or inf weights" in done.stderr + done.stdout
