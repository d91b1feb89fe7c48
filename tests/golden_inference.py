"""The inference golden: every inference path's numbers on a fixed set of scans and seeds.

`answers(scans)` runs each path the project infers by (the policy service's Policy, single
and --fleet, every estimator and --deterministic; wary calibrate's estimate; the study's
offline questions; wary stress's network policy) and returns their numbers as plain JSON
values. tests/data/inference_golden.json holds what the code gave before inference moved
into one library (navpolicy/inference.py); tests/test_inference.py asserts equality, bit for bit.

    python tests/golden_inference.py    # rewrite the fixture (only when a change is meant)
"""
from __future__ import annotations

import base64
import json
import logging
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FIXTURE = ROOT / "tests" / "data" / "inference_golden.json"
DEFAULT = ROOT / "models" / "seed-phase2.5.pt"
ENSEMBLE = ROOT / "models" / "ensemble.pt"
SEED = 3
ROBOT_SEED = ("r2", 11)     # --fleet --robot-seed r2=11


def make_scans() -> np.ndarray:
    """12 scans: the expert driving in the training world and in the house, one with a
    quarter of its beams NaN, an empty floor (no return) and a wall ahead."""
    from wary.states import expert_drive
    tb3 = expert_drive("turtlebot3_world", 7, 6)[0]
    house = expert_drive("house", 3, 3)[0]
    nan = tb3[1].copy()
    nan[np.random.default_rng(0).random(nan.shape) < 0.25] = np.nan
    wall = np.full(360, 3.0, np.float32)
    wall[:30] = wall[330:] = 0.3
    return np.concatenate([tb3, house, nan[None], np.full((1, 360), np.inf, np.float32), wall[None]])


def encode(scans: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(scans, np.float32).tobytes()).decode()


def decode(text: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), np.float32).reshape(-1, 360).copy()


def _plain(x):
    """JSON values of numpy arrays and scalars (floats exact: JSON keeps repr's digits)."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, np.ndarray):
        return _plain(x.tolist())
    if isinstance(x, (np.floating, float)):
        return float(x)
    if isinstance(x, (np.bool_, bool)):
        return bool(x)
    if isinstance(x, (np.integer, int)):
        return int(x)
    return x


class _Rejects:
    def reject(self, why: str) -> None:
        raise RuntimeError(why)


def _scan_msg(seq: int, ranges: np.ndarray) -> dict:
    from common.messages import pack_ranges
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
            "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(ranges)}


def _messages(policy, samples) -> list[dict]:
    rt = _Rejects()
    return [{k: v for k, v in msg.items() if k != "infer_ms"} | {"key": key}
            for key, msg in policy.answer(policy.usable(samples, rt), rt)]


def policy_answers(scans: np.ndarray, models: dict) -> dict:
    """Policy.answer's messages (less infer_ms): one scan at a time, then all at once, for
    each estimator; --fleet, one robot a scan, twice; --deterministic."""
    from common.runtime import Sample
    from services.policy.config import PolicyConfig
    from services.policy.service import Policy
    log = logging.getLogger("golden")
    out = {}
    single = [Sample("scan", "nav/r0/scan", b"", 0.0, _scan_msg(i, r)) for i, r in enumerate(scans)]
    fleet = [Sample("scan", f"nav/r{i}/scan", b"", 0.0, _scan_msg(i, r)) for i, r in enumerate(scans)]
    for estimator in ("mc", "novelty", "combined", "reference", "ensemble"):
        model = models["ensemble" if estimator == "ensemble" else "default"]
        policy = Policy(PolicyConfig(seed=SEED, uncertainty=estimator), model, log)
        one = [m for s in single for m in _messages(policy, [s])]
        out[f"{estimator}/one_by_one"] = one
        out[f"{estimator}/batch"] = _messages(policy, single)
        fleet_policy = Policy(PolicyConfig(seed=SEED, uncertainty=estimator, fleet=True,
                                           robot_seed=(f"{ROBOT_SEED[0]}={ROBOT_SEED[1]}",)), model, log)
        out[f"{estimator}/fleet"] = _messages(fleet_policy, fleet) + _messages(fleet_policy, fleet[::-1])
    det = Policy(PolicyConfig(seed=SEED, deterministic=True), models["default"], log)
    out["deterministic/batch"] = _messages(det, single)
    out["deterministic/one_by_one"] = [m for s in single for m in _messages(det, [s])]
    return out


def calibrate_estimates(scans: np.ndarray, models: dict) -> dict:
    from navpolicy.inference import Predictor
    from wary.calibrate import estimate
    return {name: estimate(Predictor(model), scans, SEED) for name, model in models.items()}


def study_answers(scans: np.ndarray, models: dict) -> dict:
    from common.robot import RANGE_MIN
    from navpolicy.inference import Predictor
    from navpolicy.preprocess import preprocess
    from wary.study.questions import MC_SAMPLES, estimator_u, mc_predict
    predictor = Predictor(models["default"], samples=MC_SAMPLES, seed=0)
    x = preprocess(scans, RANGE_MIN, predictor.model.net.prep)
    pred, u = mc_predict(predictor, x, SEED)
    return {"mc_predict": {"pred": pred, "u": u},
            "estimator_u": {e: u for e, (_, u) in estimator_u(predictor, x).items()}}


def stress_answers(scans: np.ndarray) -> list:
    from common.robot import RANGE_MIN
    from wary.stress import _network_policy
    network = _network_policy("model", SEED)
    return [list(network(r, RANGE_MIN, k)) for k, r in enumerate(scans)]


def answers(scans: np.ndarray, models: dict) -> dict:
    import torch
    torch.set_num_threads(1)
    return _plain({"policy": policy_answers(scans, models), "calibrate": calibrate_estimates(scans, models),
                   "study": study_answers(scans, models), "stress": stress_answers(scans)})


def load_models() -> dict:
    from navpolicy.inference import load
    return {"default": load(DEFAULT), "ensemble": load(ENSEMBLE)}


if __name__ == "__main__":
    scans = make_scans()
    FIXTURE.parent.mkdir(parents=True, exist_ok=True)
    FIXTURE.write_text(json.dumps({"scans": encode(scans), "seed": SEED, "answers": answers(scans, load_models())},
                                  indent=None, separators=(",", ":")) + "\n")
    print(f"wrote {FIXTURE} ({FIXTURE.stat().st_size} bytes)")
