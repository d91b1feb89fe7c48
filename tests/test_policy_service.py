"""The policy service over real Zenoh: answers, rejections, deterministic mode, hot swap."""
from __future__ import annotations

import math
import os
import subprocess
import sys
import threading
import time

import msgpack
import numpy as np
import torch
from conftest import ROOT, take

from common.messages import pack_ranges
from navpolicy.modelfile import save_model
from navpolicy.network import NetConfig, PolicyNet

GARBAGE = [b"\xc1", b"not msgpack", msgpack.packb([1, 2]), msgpack.packb({"seq": "x"}), msgpack.packb({"seq": 5})]


def status(bus, robot):
    return bus.query(f"nav/{robot}/policy/status")


def model_file(path, name, seed=0, **config):
    torch.manual_seed(seed)
    save_model(path, PolicyNet(NetConfig(**config)), {"name": name, "data": {}, "metrics": {}, "command": "pytest"})
    return str(path)


def scan(seq, ranges=None, beams=360):
    ranges = np.full(beams, np.inf, np.float32) if ranges is None else ranges
    return {"seq": seq, "stamp": seq * 0.2, "angle_min": 0.0, "angle_increment": 2 * math.pi / len(ranges),
            "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(ranges)}


def wall_ahead():
    r = np.full(360, 3.0, np.float32)
    r[:30] = r[330:] = 0.3
    return r


def test_answers_each_scan_and_rejects_what_it_cannot_take(bus, robot, start_service, tmp_path):
    path = model_file(tmp_path / "a.pt", "model-a")
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", path, "--seed", "1")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    nan = np.full(360, np.nan, np.float32)
    neg = wall_ahead()
    neg[0] = -np.inf
    for seq, ranges in [(1, None), (2, wall_ahead()), (3, nan), (4, neg)]:
        bus.put(f"nav/{robot}/scan", scan(seq, ranges))
        m = take(out, lambda m, s=seq: m.get("seq") == s, timeout=10)
        assert m is not None, svc.output()
        assert m["stamp"] == seq * 0.2 and m["samples"] == 20 and m["model"] == "model-a"
        assert all(isinstance(m[k], float) and math.isfinite(m[k]) for k in ("v", "w", "sigma_v", "sigma_w", "u"))
        assert m["sigma_v"] > 0 and m["u"] == math.hypot(m["sigma_v"], m["sigma_w"]) and m["infer_ms"] > 0
    st0 = status(bus, robot)
    bus.put(f"nav/{robot}/scan", scan(10, np.full(180, 3.0, np.float32)))      # wrong beam count
    bus.put(f"nav/{robot}/scan", {**scan(11), "angle_increment": -2 * math.pi / 360})  # clockwise
    for g in GARBAGE:
        bus.put(f"nav/{robot}/scan", g)
    bus.put("nav/model", b"\xc1")
    bus.put(f"nav/{robot}/scan", scan(12))
    assert take(out, lambda m: m.get("seq") == 12, timeout=10) is not None
    assert take(out, lambda m: m.get("seq") in (10, 11), timeout=0.5) is None
    st = status(bus, robot)
    assert st["rejected"] - st0["rejected"] == 2 + len(GARBAGE) + 1
    assert st["last_seq"] == 12 and st["ready"] and st["service"] == "policy"
    assert st["model"] == "model-a" and len(st["sha256"]) == 64 and st["samples"] == 20
    assert st["deterministic"] is False
    assert svc.stop() == 0


def test_deterministic_mode_publishes_nil_u(bus, robot, start_service, tmp_path):
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", model_file(tmp_path / "a.pt", "model-a"), "--deterministic")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    answers = []
    for seq in (1, 2):
        bus.put(f"nav/{robot}/scan", scan(seq, wall_ahead()))
        answers.append(take(out, lambda m, s=seq: m.get("seq") == s, timeout=10))
    a, b = answers
    assert a is not None and "u" in a and a["u"] is None and a["samples"] == 1
    assert a["sigma_v"] == a["sigma_w"] == 0.0
    assert (a["v"], a["w"]) == (b["v"], b["w"])
    assert status(bus, robot)["deterministic"] is True


def test_hot_swap_under_a_stream_of_scans(bus, robot, start_service, tmp_path):
    """Announced models and a rewritten model file are swapped in between two scans; a bad
    announcement keeps the old model; no scan goes unanswered throughout."""
    start = model_file(tmp_path / "a.pt", "model-a")
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--model", start, "--seed", "3")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    names, missing, stop = [], [], threading.Event()

    def stream():   # lockstep like the sim: each scan waits for its answer
        seq = 0
        while not stop.is_set():
            seq += 1
            bus.put(f"nav/{robot}/scan", scan(seq, wall_ahead()))
            m = take(out, lambda m, s=seq: m.get("seq") == s, timeout=10)
            if m is None:
                missing.append(seq)
            else:
                names.append(m["model"])
            time.sleep(0.01)   # ~100 Hz: a busy stream, without starving the machine

    def wait_for(name):
        end = time.time() + 30
        while time.time() < end and (not names or names[-1] != name):
            time.sleep(0.05)
        return names and names[-1] == name

    t = threading.Thread(target=stream)
    t.start()
    try:
        b = tmp_path / "b.pt"
        sha_b = save_model(b, PolicyNet(), {"name": "model-b", "data": {}, "metrics": {}, "command": "pytest"})
        bus.put("nav/model", {"model": "model-b", "path": str(b), "sha256": sha_b, "metrics": {}})
        assert wait_for("model-b"), (names[-3:], svc.output())
        c = tmp_path / "c.pt"
        model_file(c, "model-c", seed=5)
        bus.put("nav/model", {"model": "model-c", "path": str(c), "sha256": "f" * 64, "metrics": {}})
        end = time.time() + 30
        while time.time() < end and status(bus, robot)["model_rejected"] < 1:
            time.sleep(0.1)
        assert status(bus, robot)["model_rejected"] == 1 and names[-1] == "model-b"
        model_file(b, "model-d", seed=6)            # the active model's file rewritten on disk
        assert wait_for("model-d"), (names[-3:], svc.output())
        b.write_bytes(b"half a model")              # a broken rewrite is refused
        end = time.time() + 30
        while time.time() < end and status(bus, robot)["model_rejected"] < 2:
            time.sleep(0.1)
    finally:
        stop.set()
        t.join()
    st = status(bus, robot)
    assert st["model_rejected"] == 2 and st["model"] == "model-d" and st["swaps"] == 2
    assert not missing, f"unanswered scans {missing}"
    order = [n for i, n in enumerate(names) if i == 0 or names[i - 1] != n]
    assert order == ["model-a", "model-b", "model-d"]
    assert svc.stop() == 0


def test_a_bad_model_file_is_a_one_line_error_before_zenoh(tmp_path):
    bad = tmp_path / "bad.pt"
    model_file(bad, "bad", padding="valid")
    blob = torch.load(bad, weights_only=True)
    torch.save({**blob, "card": blob["card"].replace('"valid"', '"circular"')}, bad)  # card no longer fits
    for path in (str(bad), str(tmp_path / "missing.pt")):
        # An endpoint nothing listens on: a service that opened Zenoh would wait, not exit.
        p = subprocess.run([sys.executable, "-m", "services.policy", "--model", path,
                            "--connect", f"unixsock-stream/{tmp_path}/nobody.sock"],
                           cwd=ROOT, capture_output=True, text=True, timeout=60, env={**os.environ, "NAV_LOG": "ERROR"})
        assert p.returncode != 0
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("error: model file") and path in lines[0], p.stderr


def test_bad_numeric_options_are_refused_naming_the_option(tmp_path):
    for option, value in (("--threads", "0"), ("--samples", "0"), ("--seed", "-1")):
        p = subprocess.run([sys.executable, "-m", "services.policy", option, value,
                            "--connect", f"unixsock-stream/{tmp_path}/nobody.sock"],
                           cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert p.returncode == 2 and option in p.stderr.strip().splitlines()[-1], (option, p.stderr)


def test_the_command_is_the_mean_of_the_mc_passes_not_one_of_them(bus, robot, start_service):
    """The shipped model and T = 20 as the stack runs them, seeded: the same masks drawn here
    give the 20 passes, and v, w must be their mean (README: "the mean is the command"),
    sigma their population spread, u the hypot of the two."""
    from navpolicy.mc_dropout import mask_rng, mc_forward_batch
    from navpolicy.modelcard import DEFAULT_MODEL
    from navpolicy.modelfile import load_model
    from navpolicy.preprocess import preprocess

    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--seed", "11")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    net = load_model(str(DEFAULT_MODEL)).net
    rng = mask_rng(11)
    rng_state = np.random.default_rng(2)
    for seq in range(1, 4):
        ranges = rng_state.uniform(0.3, 3.4, 360).astype(np.float32)
        bus.put(f"nav/{robot}/scan", scan(seq, ranges))
        m = take(out, lambda m, s=seq: m.get("seq") == s, timeout=10)
        assert m is not None, svc.output()
        x = torch.from_numpy(preprocess(ranges[None], [0.12], net.prep))
        passes = mc_forward_batch(net, x, 20, rng)[0].double()          # (20, 2)
        mean, spread = passes.mean(0), ((passes - passes.mean(0)) ** 2).mean(0).sqrt()
        assert m["samples"] == 20
        assert abs(m["v"] - mean[0].item()) < 1e-5 and abs(m["w"] - mean[1].item()) < 1e-5, (m, mean)
        assert abs(m["sigma_v"] - spread[0].item()) < 1e-5 and abs(m["sigma_w"] - spread[1].item()) < 1e-5
        assert abs(m["u"] - math.hypot(spread[0].item(), spread[1].item())) < 1e-5
        # ...and not the first pass, nor any one pass: the passes do differ from the mean.
        assert (passes - mean).abs().max().item() > 1e-3
    assert svc.stop() == 0


def test_a_scan_whose_beam_0_does_not_point_ahead_is_rejected(bus, robot, start_service):
    """The contract lets a scan start anywhere (beam i at angle_min + i * angle_increment);
    the model was trained with beam 0 straight ahead, so the policy refuses any other start
    rather than misread it (services/policy/README.md), and answers the next good scan."""
    out = bus.listen(f"nav/{robot}/policy")
    svc = start_service("policy", "--seed", "1")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    bus.put(f"nav/{robot}/scan", scan(1))
    assert take(out, lambda m: m.get("seq") == 1, timeout=10) is not None
    before = status(bus, robot)["rejected"]
    bus.put(f"nav/{robot}/scan", {**scan(2), "angle_min": -math.pi})     # a full turn from behind
    bus.put(f"nav/{robot}/scan", {**scan(3), "angle_min": 0.01})         # 0.6 degrees off
    bus.put(f"nav/{robot}/scan", {**scan(4), "angle_min": 2 * math.pi})  # the same as 0
    assert take(out, lambda m: m.get("seq") == 4, timeout=10) is not None
    assert take(out, lambda m: m.get("seq") in (2, 3), timeout=0.5) is None
    assert status(bus, robot)["rejected"] - before == 2
    assert svc.stop() == 0
