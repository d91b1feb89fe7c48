"""Where a campaign run's CPU goes, and what parallel and fleet stacks buy (docs/campaigns.md):

    .venv/bin/python -m wary.bench.profile.campaign_cost             # 60 s runs, 8 a pass, workers 1,2 x fleet 1,4
    .venv/bin/python -m wary.bench.profile.campaign_cost --duration 60 --runs 8 --workers 2 --fleets 1,2,4,8 --repeat 2

1. One run of the campaign's stack (the shipped model, turtlebot3_world, lockstep) with
   each service's CPU (user + system, /proc) split as its cpu.json splits it
   (wary/stack/launch.py `write_cpu`): start-up until the sim starts, ticking to the stop,
   teardown to its exit; beside every reaped child's CPU (getrusage) and the launcher's own.
2. The same matrix (turtlebot3_world and house, seeds 0..) on the pool at each --workers and
   --fleets (runs per stack, wary campaign --fleet), the passes interleaved (every
   combination once, then again with --repeat 2) so that a machine whose load drifts skews
   every combination alike; the ratios are to the first combination's mean.
"""
from __future__ import annotations

import argparse
import io
import json
import resource
import tempfile
import time
from pathlib import Path

from wary import stack as launcher
from wary.campaign import matrix
from wary.campaign.command import run_campaign


def children_cpu() -> float:
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


def self_cpu() -> float:
    u = resource.getrusage(resource.RUSAGE_SELF)
    return u.ru_utime + u.ru_stime


def one_run_breakdown(duration: float, folder: Path) -> None:
    row = matrix.rows({"worlds": "turtlebot3_world", "seeds": "0", "duration": duration})[0]
    c0, s0, t0 = children_cpu(), self_cpu(), time.monotonic()
    result = launcher.one_run(matrix.stack_config(row, "tb3"), folder)
    wall, total, own = time.monotonic() - t0, children_cpu() - c0, self_cpu() - s0
    cpu = json.loads((folder / "cpu.json").read_text())
    print(f"one run: {duration:g} simulated s, {result.figures['ticks']} ticks, {wall:.1f} wall s, "
          f"{total:.2f} CPU s in the services, {own:.2f} in the launcher")
    print(f"  {'service':<9} {'start-up':>9} {'ticking':>9} {'teardown':>9}")
    for name in sorted(cpu["ticking_s"]):
        print(f"  {name:<9} {cpu['start_up_s'][name]:9.2f} {cpu['ticking_s'][name]:9.2f} {cpu['teardown_s'][name]:9.2f}")
    parts = {k: sum(cpu[f"{k}_s"].values()) for k in ("start_up", "ticking", "teardown")}
    print(f"  start-up {parts['start_up']:.2f} CPU s, ticking {parts['ticking']:.2f} (the sim's start-up in its "
          f"ticking), teardown {parts['teardown']:.2f}, not accounted {total - sum(parts.values()):.2f}")


def passes(duration: float, runs: int, workers: list[int], fleets: list[int], repeat: int, folder: Path) -> None:
    seeds = max(1, runs // 2)
    rows = matrix.rows({"worlds": ["turtlebot3_world", "house"], "seeds": f"0-{seeds - 1}",
                        "duration": duration})[:runs]
    combos = [(w, k) for w in workers for k in fleets]
    factors: dict[tuple, list[float]] = {c: [] for c in combos}
    for r in range(repeat):
        for w, k in combos:
            done = run_campaign(rows, folder / f"w{w}-f{k}-{r}", w, stream=io.StringIO(), fleet=k)
            sim_s = sum(x["sim_time_s"] for x in done.fresh.values() if "error" not in x)
            factors[w, k].append(sim_s / done.wall_s)
            print(f"workers {w}, fleet {k}: {done.line()}", flush=True)
    base = sum(factors[combos[0]]) / len(factors[combos[0]])
    for w, k in combos:
        mean = sum(factors[w, k]) / len(factors[w, k])
        print(f"workers {w}, fleet {k}: mean {mean:.2f}x real time, {mean / base:.2f} of "
              f"workers {combos[0][0]}, fleet {combos[0][1]}'s")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--duration", type=float, default=60.0, help="simulated s per run (default 60)")
    p.add_argument("--runs", type=int, default=8, help="runs a pass (default 8)")
    p.add_argument("--workers", default="1,2", help="worker counts to compare (default 1,2)")
    p.add_argument("--fleets", default="1,4", help="runs per stack to compare, each at every worker count "
                                                   "(wary campaign --fleet; default 1,4)")
    p.add_argument("--repeat", type=int, default=1, help="interleaved passes per combination (default 1)")
    args = p.parse_args()
    with tempfile.TemporaryDirectory(prefix="wary-campaign-cost-") as tmp:
        one_run_breakdown(args.duration, Path(tmp) / "one")
        passes(args.duration, args.runs, [int(w) for w in args.workers.split(",")],
               [int(k) for k in args.fleets.split(",")], args.repeat, Path(tmp))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
