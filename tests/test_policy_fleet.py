"""The policy's fleet mode: many robots' scans in one batched MC-dropout pass, each answered
on its own key with its own seq and stamp; the batched samples are the plain loop's in
distribution, robot by robot."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, take
from test_policy_network import _same_mc_distribution, make_net
from test_policy_service import model_file, scan, status, wall_ahead

from navpolicy.mc_dropout import CHUNK_ROBOTS, mask_rng, mc_forward_batch, mc_forward_plain, robot_stream
from navpolicy.preprocess import preprocess


def test_batched_robots_match_the_plain_loop_each_and_share_no_masks():
    net, T, calls = make_net(), 20, 150
    rng = np.random.default_rng(3)
    robots = CHUNK_ROBOTS + 3          # across a chunk boundary
    scans = np.stack([preprocess(rng.uniform(0.2, 3.5, 360), 0.12, net.prep) for _ in range(robots)])
    scans[1] = scans[0]                # two robots see the same scan
    x = torch.from_numpy(scans)
    g = mask_rng(21)
    fast = np.stack([mc_forward_batch(net, x, T, g).numpy() for _ in range(calls)])   # (calls, robots, T, 2)
    assert fast.shape == (calls, robots, T, 2)
    assert not np.array_equal(fast[:, 0], fast[:, 1]), "the same scan on two robots must get its own masks"
    torch.manual_seed(22)
    for r in (0, 1, CHUNK_ROBOTS, robots - 1):
        plain = np.stack([mc_forward_plain(net, x[r], T).numpy() for _ in range(calls)])
        assert _same_mc_distribution(fast[:, r], plain), f"robot {r}"


def test_robots_scanning_in_one_instant_each_get_their_own_answer(bus, robot, start_service, tmp_path):
    fleet = [f"{robot}f{i}" for i in range(6)]
    outs = {r: bus.listen(f"nav/{r}/policy") for r in fleet}
    svc = start_service("policy", "--fleet", "--model", model_file(tmp_path / "a.pt", "model-a"), "--seed", "1")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    for tick in range(3):
        for i, r in enumerate(fleet):
            ranges = wall_ahead() if i % 2 else None
            bus.put(f"nav/{r}/scan", {**scan(10 * tick + i, ranges), "stamp": 100.0 * i + tick})
        if tick == 1:
            bus.put(f"nav/{fleet[0]}/scan", b"\xc1")    # a bad payload among good ones
        for i, r in enumerate(fleet):
            m = take(outs[r], lambda m, s=10 * tick + i: m.get("seq") == s, timeout=10)
            assert m is not None, (r, tick, svc.output())
            assert m["stamp"] == 100.0 * i + tick and m["samples"] == 20 and m["model"] == "model-a"
            assert m["u"] == math.hypot(m["sigma_v"], m["sigma_w"]) and 1 <= m["batch"] <= len(fleet)
    for r in fleet:    # nothing answered twice or on another robot's key
        assert take(outs[r], timeout=0.3) is None
    st = status(bus, robot)
    assert st["fleet"] is True and st["robots"] == len(fleet) and st["rejected"] == 1
    assert st["published"] == 3 * len(fleet) and st["largest_batch"] > 1 and st["batches"] < 3 * len(fleet)
    assert svc.stop() == 0


def test_each_scans_own_stream_gives_it_the_answer_it_gets_alone():
    net, T = make_net(), 20
    rng = np.random.default_rng(5)
    robots = CHUNK_ROBOTS + 5          # across a chunk boundary
    x = torch.from_numpy(np.stack([preprocess(rng.uniform(0.2, 3.5, 360), 0.12, net.prep) for _ in range(robots)]))
    together = mc_forward_batch(net, x, T, [mask_rng(40 + r) for r in range(robots)])
    for r in range(robots):
        alone = mc_forward_batch(net, x[r:r + 1], T, mask_rng(40 + r))[0]
        assert torch.equal(together[r], alone), f"robot {r}"
    with pytest.raises(ValueError, match="3 generators for 13 scans"):
        mc_forward_batch(net, x, T, [mask_rng(0)] * 3)


def test_a_robots_stream_is_its_own_and_a_function_of_seed_and_name_alone():
    def draw(seed, name):
        return robot_stream(seed, name).bit_generator.random_raw(4).tolist()
    assert draw(7, "tb3_0") == draw(7, "tb3_0")
    assert draw(7, "tb3_0") != draw(7, "tb3_1") and draw(7, "tb3_0") != draw(8, "tb3_0")


ANSWER = ("v", "w", "sigma_v", "sigma_w", "u")


def _fleet_answers(bus, robot, start_service, model, fleet, ticks, scans):
    """Every robot of `fleet`'s answers (ANSWER fields and batch) from a fresh --fleet policy
    seeded 7, its scans published each tick in an order that turns with the tick."""
    outs = {r: bus.listen(f"nav/{r}/policy") for r in fleet}
    svc = start_service("policy", "--fleet", "--model", model, "--seed", "7")
    assert bus.alive(f"nav/{robot}/alive/policy", 60), svc.output()
    answers = {r: [] for r in fleet}
    for tick in range(ticks):
        order = fleet[tick % len(fleet):] + fleet[:tick % len(fleet)]
        for r in order:
            bus.put(f"nav/{r}/scan", scan(tick, scans[r][tick]))
        for r in fleet:
            m = take(outs[r], lambda m, s=tick: m.get("seq") == s, timeout=10)
            assert m is not None, (r, tick, svc.output())
            answers[r].append(({k: m[k] for k in ANSWER}, m["batch"]))
    assert svc.stop() == 0
    return answers


def test_a_robot_among_others_gets_what_it_gets_alone_bit_for_bit(bus, robot, start_service, tmp_path):
    """The issue's rule for several robots on one policy: robot i's answers (so its trajectory,
    in lockstep) are those of running it alone with the same seed, whoever shares its batches."""
    model = model_file(tmp_path / "m.pt", "fleet-m")
    rng = np.random.default_rng(9)
    fleet = [f"{robot}a", f"{robot}b", f"{robot}c"]
    ticks = 8
    scans = {r: [rng.uniform(0.2, 3.5, 360).astype(np.float32) for _ in range(ticks)] for r in fleet}
    scans[fleet[1]][3] = scans[fleet[0]][3]           # once, robot b sees exactly robot a's scan
    shared = _fleet_answers(bus, robot, start_service, model, fleet, ticks, scans)
    alone = _fleet_answers(bus, robot, start_service, model, fleet[:1], ticks, scans)
    first = fleet[0]
    assert max(batch for _, batch in shared[first]) > 1, "robot a never shared a pass: nothing was tested"
    assert [a for a, _ in shared[first]] == [a for a, _ in alone[first]]
    assert shared[fleet[1]][3][0] != shared[first][3][0], "two robots drew the same masks"


def test_robot_seeds_are_checked_before_the_service_starts():
    def refused(*argv):
        done = subprocess.run([sys.executable, "-m", "services.policy", *argv], cwd=ROOT, capture_output=True,
                              text=True, timeout=60)
        assert done.returncode == 2, done.stdout + done.stderr
        return done.stderr.strip().splitlines()[-1]
    assert "--robot-seed wants NAME=SEED" in refused("--fleet", "--robot-seed", "tb3_0")
    assert "--robot-seed wants NAME=SEED" in refused("--fleet", "--robot-seed", "tb3_0=-4")
    assert "is not one key segment" in refused("--fleet", "--robot-seed", "a/b=1")
    assert "--robot-seed is for --fleet" in refused("--robot-seed", "tb3_0=1")
