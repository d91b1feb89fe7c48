"""One inference library (navpolicy/inference.py): the same numbers as before it, and no other path."""
from __future__ import annotations

import json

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
