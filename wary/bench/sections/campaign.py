"""8 campaign: the plan's matrix (worlds x seeds x simulated seconds, in lockstep) as `wary
campaign` runs it: fleet stacks (--fleet auto) on the pool's workers, each its own
services on a private rendezvous: simulated seconds per wall second in aggregate, start-up
and teardown of every stack included."""
from __future__ import annotations

import io
import os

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
    return {"real_time_factor": value(sim_s / done.wall_s, "x", runs=len(runs), sim_s=sim_s,
                                      wall_s=round(done.wall_s, 1), workers=workers, fleet=fleet,
                                      cores=os.cpu_count(),
                                      note="sum of the runs' simulated s / the campaign's wall s"),
            "cpu_s_per_sim_s": value(done.cpu_s / sim_s, "s", cpu_s=round(done.cpu_s, 1),
                                     note="every worker and service process, start-up and teardown included"),
            "run_wall_s": stats([r["wall_s"] for r in runs], "s")}
