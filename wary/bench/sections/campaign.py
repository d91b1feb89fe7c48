"""8 campaign: the plan's matrix (worlds x seeds x simulated seconds, in lockstep) as `wary
campaign` runs it: fleet stacks (--fleet auto) on the pool's workers, each its own
services on a private rendezvous: simulated seconds per wall second in aggregate, start-up
and teardown of every stack included.

Where the CPU went, per robot-tick (ms): every process together (`cpu_ms_per_robot_tick`),
then from each fleet's cpu.json (wary/stack/fleet.py) each service while the robots ticked
(`ticking_ms.<service>`, a fleet's recorders together), every service's start-up until
the sim started (`start_up_ms`) and its teardown from the stop to its exit (`teardown_ms`),
the launchers (`launcher_ms`), and the rest (`rest_ms`: the pool's workers, their imports). With the floor section in the same run, the
report sets these beside the floor's cost of the same code (results.side_by_side)."""
from __future__ import annotations

import io
import json
import os
from collections import Counter
from pathlib import Path

from wary.bench.harness import Bench
from wary.bench.stats import stats, value


def measure(bench: Bench) -> dict:
    from wary.campaign import matrix
    from wary.campaign.command import auto_fleet, run_campaign
    from wary.campaign.pool import default_workers

    plan, progress = bench.plan, bench.progress
    rows = matrix.rows({"worlds": list(plan.campaign_worlds), "seeds": f"0-{plan.campaign_seeds - 1}",
                        "duration": plan.campaign_s})
    workers = default_workers()
    fleet = auto_fleet(rows, workers)
    progress.step(f"{len(rows)} runs of {plan.campaign_s:g} simulated s on {workers} workers, {fleet} a stack")
    done = run_campaign(rows, bench.run_dir / "campaign", workers, stream=io.StringIO(), fleet=fleet)
    failed = [n for n, r in done.results.items() if "error" in r]
    if failed:
        raise RuntimeError(f"{len(failed)} campaign run(s) failed, e.g. {failed[0]}: {done.results[failed[0]]['error']}")
    runs = done.fresh.values()
    sim_s = sum(r["sim_time_s"] for r in runs)
    return {**_throughput(done, runs, sim_s, workers, fleet), **cpu_breakdown(bench.run_dir / "campaign", done.cpu_s)}


def _throughput(done, runs, sim_s: float, workers: int, fleet: int) -> dict:
    return {"real_time_factor": value(sim_s / done.wall_s, "x", runs=len(runs), sim_s=sim_s,
                                      wall_s=round(done.wall_s, 1), workers=workers, fleet=fleet,
                                      cores=os.cpu_count(),
                                      note="sum of the runs' simulated s / the campaign's wall s"),
            "cpu_s_per_sim_s": value(done.cpu_s / sim_s, "s", cpu_s=round(done.cpu_s, 1),
                                     note="every worker and service process, start-up and teardown included"),
            "run_wall_s": stats([r["wall_s"] for r in runs], "s")}


def cpu_breakdown(folder: Path, cpu_s: float) -> dict:
    """The figures of the docstring's second paragraph, from every cpu.json under `folder`."""
    ticking, start_up, teardown, launcher, ticks = Counter(), 0.0, 0.0, 0.0, 0
    for path in sorted(folder.rglob("cpu.json")):
        fleet = json.loads(path.read_text())
        ticks += fleet["robot_ticks"]
        launcher += fleet["launcher_s"]
        start_up += sum(fleet["start_up_s"].values())
        teardown += sum(fleet["teardown_s"].values())
        for name, seconds in fleet["ticking_s"].items():
            ticking[name.partition(".")[0]] += seconds
    if not ticks:
        return {}
    per_tick = lambda seconds: 1000 * seconds / ticks  # noqa: E731
    accounted = sum(ticking.values()) + start_up + teardown + launcher
    figures = {"robot_ticks": value(ticks, "ticks"),
               "cpu_ms_per_robot_tick": value(per_tick(cpu_s), "ms", note="every process, start-up and teardown")}
    figures.update({f"ticking_ms.{name}": value(per_tick(seconds), "ms") for name, seconds in sorted(ticking.items())})
    figures.update(start_up_ms=value(per_tick(start_up), "ms", note="every service until the sim started"),
                   teardown_ms=value(per_tick(teardown), "ms", note="every service from the stop to its exit"),
                   launcher_ms=value(per_tick(launcher), "ms", note="the fleets' launchers: watch and summaries"),
                   rest_ms=value(per_tick(cpu_s - accounted), "ms", note="the pool's workers, their imports"))
    return figures
