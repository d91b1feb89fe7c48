"""0 floor: what a robot-tick costs with no bus at all, and the real-time factors that cost
allows on this machine.

The campaign stack's own code runs in one process, closed loop, one control period after
another: the sim's physics (Simulation.step) and sensing (the scan, pose, velocity and
clearance it publishes), the policy service's Policy.answer (T = 20, with the novelty and
sensor figures; u by compose's estimator), the safety service's risk_from_scan, the arbiter's command_for and shield, and the
msgpack encoding and decoding of the tick's five messages. No Zenoh, no recording, no
process boundary, so every arrangement of the stack pays at least this:

- one robot, stage by stage: the serial chain sim -> policy -> arbiter -> sim (safety runs
  beside the policy) bounds the lockstep stack, `lockstep_ceiling_x` = 1 / (rate x chain);
- a fleet in every core at once: one process per core, each stepping FLEET_BATCH robots
  and answering their scans in one batched pass (what several robots per process with a
  --fleet policy would do, without its messages): the simulated seconds per wall second of
  all of them, `aggregate_ceiling_x`, bounds `campaign.real_time_factor`.

Both at this fidelity (2 ms physics steps, 360 beams, T = 20) on this machine.
"""
from __future__ import annotations

import logging
import multiprocessing
import os
import resource
import time

import msgpack

from wary.bench.harness import Bench
from wary.bench.stats import stats, value

WORLD = "turtlebot3_world"
# Stages in the order a tick runs them; CHAIN is the part one robot's lockstep tick waits on.
STAGES = ("physics", "sensing", "policy", "safety", "arbiter", "codec")
CHAIN = ("physics", "sensing", "policy", "arbiter")
BLAS_THREADS = "OPENBLAS_NUM_THREADS"
# A process's first passes are slow (torch's first calls, cold caches): not measured.
WARM_UP_TICKS = 5
FLEET_BATCH = 8    # robots per fleet process, one batched pass: navpolicy.mc_dropout.CHUNK_ROBOTS


def compose_estimator() -> str:
    """The u compose.yaml's policy runs, as the campaign's stacks run it."""
    from common.options import from_argv
    from services.policy.config import PolicyConfig
    from wary.compose import COMPOSE_FILE, stack_services

    policy = next(s for s in stack_services(COMPOSE_FILE) if s.name == "policy")
    return from_argv(PolicyConfig, policy.command[3:])[0].uncertainty


class Robots:
    """`n` robots in WORLD (LiDAR seeds 0..n-1) driven by the stack's code, no bus."""

    def __init__(self, n: int):
        import torch

        from common.process import keep_freed_memory
        from navpolicy.inference import load
        from navsim.core import Simulation
        from services.arbiter.decision import DecisionMatrix
        from services.policy.config import PolicyConfig
        from services.policy.service import Policy
        from services.safety.risk import DEFAULT_PROFILE, PROFILES

        torch.set_num_threads(1)   # as the stack's policy runs (services/policy --threads default)
        keep_freed_memory()        # as the policy and trainer services run
        self.policy = Policy(PolicyConfig(seed=0, uncertainty=compose_estimator()), load(),
                             logging.getLogger("bench.floor"))
        self.sims = [Simulation(WORLD, seed=i) for i in range(n)]
        self.commands = [(0.0, 0.0)] * n
        self.profile, self.matrix = PROFILES[DEFAULT_PROFILE], DecisionMatrix()
        self.collisions = 0

    def reject(self, why: str) -> None:   # the policy's report of an unusable scan: none here
        raise RuntimeError(why)

    def physics(self, i: int) -> None:
        self.collisions += len(self.sims[i].step(*self.commands[i]))

    def sensing(self, i: int) -> tuple:
        from common import robot as tb3
        from common.messages import pack_ranges
        from navsim.core import ANGLE_INCREMENT, ANGLE_MIN

        sim = self.sims[i]
        ranges = sim.scan()
        scan = {"seq": sim.seq, "stamp": sim.stamp, "angle_min": ANGLE_MIN, "angle_increment": ANGLE_INCREMENT,
                "range_min": tb3.RANGE_MIN, "range_max": tb3.RANGE_MAX, "ranges": pack_ranges(ranges)}
        x, y, yaw = sim.pose()
        v, w = sim.velocity()
        odom = {"seq": sim.seq, "stamp": sim.stamp, "x": x, "y": y, "yaw": yaw, "v": v, "w": w,
                "clearance": sim.clearance()}
        return ranges, scan, odom

    def policy_answers(self, scans: list[dict]) -> list[dict]:
        from common.runtime import Sample

        samples = [Sample("scan", f"nav/r{k}/scan", b"", 0.0, scan) for k, scan in enumerate(scans)]
        return [msg for _, msg in self.policy.answer(self.policy.usable(samples, self), self)]

    def safety(self, ranges, scan: dict) -> dict:
        from services.safety.risk import risk_from_scan

        r = risk_from_scan(ranges, scan["angle_min"], scan["angle_increment"], self.profile)
        return {"seq": scan["seq"], "stamp": scan["stamp"], "risk": r.risk, "level": r.level,
                "min_range": r.min_range, "bearing": r.bearing, "profile": self.profile.name}

    def arbiter(self, i: int, scan: dict, answer: dict, risk: dict) -> dict:
        from services.arbiter.decision import apply_shield, command_for

        cmd = command_for("full", self.matrix, scan["stamp"], answer, risk)
        if cmd.reason == "ok":
            cmd = apply_shield(cmd, scan, self.sims[i].period)
        self.commands[i] = (cmd.v, cmd.w)
        return {"seq": scan["seq"], "stamp": scan["stamp"], **vars(cmd)}


def codec(*messages: dict) -> None:
    """Each message packed once and unpacked once (it has at least one reader)."""
    for msg in messages:
        msgpack.unpackb(msgpack.packb(msg))


def fleet_ticks(ticks: int, ready, go, results) -> None:
    """A fleet process: FLEET_BATCH robots for `ticks` control periods, their scans in one
    batched pass each period. Says `ready` once built, waits for `go`, puts (loop wall s,
    collisions, minor page faults) on `results`."""
    robots = Robots(FLEET_BATCH)
    fleet_loop(robots, WARM_UP_TICKS)
    ready.put(os.getpid())
    go.wait()
    t0, faults0 = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    fleet_loop(robots, ticks)
    results.put((time.perf_counter() - t0, robots.collisions,
                 resource.getrusage(resource.RUSAGE_SELF).ru_minflt - faults0))


def fleet_loop(robots: Robots, ticks: int) -> None:
    for _ in range(ticks):
        sensed = []
        for i in range(FLEET_BATCH):
            robots.physics(i)
            sensed.append(robots.sensing(i))
        answers = robots.policy_answers([scan for _, scan, _ in sensed])
        for i, ((ranges, scan, odom), answer) in enumerate(zip(sensed, answers)):
            risk = robots.safety(ranges, scan)
            codec(scan, odom, answer, risk, robots.arbiter(i, scan, answer, risk))


def one_robot(ticks: int) -> dict:
    """One robot closed loop, stage by stage: each stage's ms, the chain and its ceiling."""
    from common import robot as tb3

    robots = Robots(1)
    times = {stage: [] for stage in STAGES}
    for _ in range(ticks):
        t0 = time.perf_counter()
        robots.physics(0)
        t1 = time.perf_counter()
        ranges, scan, odom = robots.sensing(0)
        t2 = time.perf_counter()
        answer, = robots.policy_answers([scan])
        t3 = time.perf_counter()
        risk = robots.safety(ranges, scan)
        t4 = time.perf_counter()
        cmd_vel = robots.arbiter(0, scan, answer, risk)
        t5 = time.perf_counter()
        codec(scan, odom, answer, risk, cmd_vel)
        t6 = time.perf_counter()
        for stage, (a, b) in zip(STAGES, ((t0, t1), (t1, t2), (t2, t3), (t3, t4), (t4, t5), (t5, t6))):
            times[stage].append((b - a) * 1e3)
    figures = {f"{stage}_ms": stats(times[stage], "ms") for stage in STAGES}
    chain_ms = sum(figures[f"{s}_ms"]["median"] for s in CHAIN)
    figures["chain_ms"] = value(chain_ms, "ms", note="sum of the medians of " + " -> ".join(CHAIN))
    figures["lockstep_ceiling_x"] = value(1 / (tb3.CONTROL_RATE * chain_ms * 1e-3), "x",
                                          note="1 / (rate x chain_ms): bounds lockstep.real_time_factor")
    return {**figures, "_collisions": robots.collisions}


def start_fleet(cores: int, ticks_each: int, ready, go, results, ctx) -> list:
    """One fleet process a core, started with numpy's OpenBLAS on one thread: it would
    otherwise give each process a spinning helper thread per core for the batched pass's
    larger products: twice the CPU, no faster (measured), and with a fleet process on every
    core, half the speed."""
    workers = [ctx.Process(target=fleet_ticks, args=(ticks_each, ready, go, results), daemon=True)
               for _ in range(cores)]
    saved = os.environ.get(BLAS_THREADS)
    os.environ[BLAS_THREADS] = "1"
    try:
        for w in workers:
            w.start()
    finally:
        if saved is None:
            del os.environ[BLAS_THREADS]
        else:
            os.environ[BLAS_THREADS] = saved
    return workers


def fleet(cores: int, ticks_each: int) -> tuple[float, list]:
    """(wall s, [(loop wall s, collisions, page faults)] a process) of `cores` fleet processes at once."""
    ctx = multiprocessing.get_context("spawn")   # a fresh interpreter each, as a service has
    ready, go, results = ctx.Queue(), ctx.Event(), ctx.Queue()
    workers = start_fleet(cores, ticks_each, ready, go, results, ctx)
    try:
        for _ in workers:
            ready.get(timeout=120)
        t0 = time.perf_counter()
        go.set()
        done = [results.get(timeout=600) for _ in workers]
        return time.perf_counter() - t0, done
    finally:
        for w in workers:
            w.join(timeout=5)
            if w.is_alive():
                w.kill()


def measure(bench: Bench) -> dict:
    from common import robot as tb3

    plan, progress = bench.plan, bench.progress
    ticks = max(25, round(plan.lockstep_s * tb3.CONTROL_RATE))
    progress.step(f"one robot, {ticks} ticks closed loop in {WORLD}")
    figures = one_robot(ticks)
    collisions = figures.pop("_collisions")
    cores = os.cpu_count() or 1
    fleet_ticks_each = max(10, ticks // FLEET_BATCH)
    progress.step(f"{cores} fleet processes of {FLEET_BATCH} robots, {fleet_ticks_each} ticks each")
    wall, done = fleet(cores, fleet_ticks_each)
    sim_s = cores * FLEET_BATCH * fleet_ticks_each / tb3.CONTROL_RATE
    figures["aggregate_ceiling_x"] = value(sim_s / wall, "x", processes=cores, robots_each=FLEET_BATCH,
                                           sim_s=sim_s, wall_s=round(wall, 3),
                                           note="simulated s per wall s of every core running a fleet "
                                                "process, no bus: bounds campaign.real_time_factor")
    figures["fleet_ms_per_robot_tick"] = value(1e3 * max(w for w, _, _ in done) / (FLEET_BATCH * fleet_ticks_each),
                                               "ms", note="the slowest fleet process's loop per robot-tick")
    figures["fleet_page_faults_per_tick"] = value(
        sum(f for _, _, f in done) / (cores * fleet_ticks_each), "faults",
        note=f"minor page faults of a fleet process per control period ({FLEET_BATCH} robots, one batched pass): "
             "memory the pass maps afresh (common/process.py)")
    figures["collisions"] = value(collisions + sum(c for _, c, _ in done), "",
                                  note="contacts of every closed loop above")
    return figures
