"""7 fleet: robots nav/tb3_0 ... served by one --fleet policy at 5 Hz."""
from __future__ import annotations

import os
import queue
import time

import numpy as np

from wary.bench.harness import Bench, Stack
from wary.bench.plan import BEAMS
from wary.bench.sections.transport import scan_payload
from wary.bench.stats import stats, value
from wary.stack.processes import process_minor_faults


def _fleet_run(stack: Stack, robots: int, seconds: float, deadline_s: float) -> dict:
    import msgpack
    import zenoh

    names = [f"tb3_{i}" for i in range(robots)]
    rng = np.random.default_rng(robots)
    ranges = [rng.uniform(0.12, 3.5, BEAMS).astype(np.float32) for _ in names]
    answers: queue.SimpleQueue = queue.SimpleQueue()
    sub = stack.session.declare_subscriber("nav/*/policy", lambda s: answers.put(
        (str(s.key_expr), s.payload.to_bytes(), time.monotonic())))
    pubs = [stack.session.declare_publisher(f"nav/{n}/scan", congestion_control=zenoh.CongestionControl.BLOCK,
                                            express=True) for n in names]
    time.sleep(0.5)   # the policy's subscription meets the new publishers
    period, ticks = 0.2, max(1, round(seconds * 5))
    faults0 = process_minor_faults(stack.procs["policy"].pid)
    sent = np.full((robots, ticks), np.nan)
    start = time.monotonic()
    for tick in range(ticks):
        time.sleep(max(0.0, start + tick * period - time.monotonic()))
        for i, pub in enumerate(pubs):   # every robot's scan in the same instant
            payload = scan_payload(tick, tick * period, ranges[i])
            sent[i, tick] = time.monotonic()
            pub.put(payload)
    time.sleep(deadline_s + 0.5)
    faults = process_minor_faults(stack.procs["policy"].pid) - faults0
    sub.undeclare()
    for pub in pubs:
        pub.undeclare()
    index = {n: i for i, n in enumerate(names)}
    latency, batches = np.full((robots, ticks), np.inf), []
    while not answers.empty():
        key, payload, t = answers.get()
        i = index.get(key.split("/")[1])
        msg = msgpack.unpackb(payload)
        if i is not None and 0 <= msg["seq"] < ticks:
            latency[i, msg["seq"]] = min(latency[i, msg["seq"]], t - sent[i, msg["seq"]])
            batches.append(msg.get("batch", 1))
    answered = np.isfinite(latency)
    stale = int((~answered).sum() + (latency[answered] > deadline_s).sum())
    return {"robots": robots, "scans": robots * ticks, "stale": stale, "stale_pct": 100 * stale / (robots * ticks),
            "latency": stats(latency[answered] * 1e3, "ms"), "batch": stats(batches, "scans"),
            "policy_page_faults_per_tick": faults / ticks,
            "held": stale <= 0.001 * robots * ticks}


def measure(bench: Bench) -> dict:
    run_dir, plan, progress = bench.run_dir, bench.plan, bench.progress
    from common.contract import ARBITER_DEADLINE_S

    runs, held = [], 0
    # One policy process serves the fleet, so it may use every core (the benchmark's
    # publisher is the only other process, and it idles between ticks).
    threads = str(os.cpu_count() or 1)
    with Stack(run_dir / "fleet", "fleet", ["policy"], {"policy": ["--fleet", "--threads", threads]}) as stack:
        for robots in plan.fleet_sizes:
            progress.step(f"{robots} robots at 5 Hz for {plan.fleet_s:g} s")
            runs.append(_fleet_run(stack, robots, plan.fleet_s, ARBITER_DEADLINE_S))
            if not runs[-1]["held"]:
                break
            held = robots
    figures = {"robots_held": value(held, "robots", deadline_s=ARBITER_DEADLINE_S, runs=runs, threads=int(threads),
                                    held="<= 0.1% of the scans unanswered or answered after the arbiter's deadline")}
    best = next((r for r in reversed(runs) if r["held"]), None)
    if best is not None:
        figures["latency_ms"] = best["latency"]
        figures["batch_scans"] = best["batch"]
        figures["policy_page_faults_per_tick"] = value(
            best["policy_page_faults_per_tick"], "faults",
            note="minor page faults of the --fleet policy per 5 Hz tick: memory a pass maps afresh (common/process.py)")
    return figures
