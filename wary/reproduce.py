"""Reproduce the seed's study end to end, repeated, in two demonstrator regimes, and judge its claims.

The study (wary/study/) runs, for each regime and each of N repetitions (new demonstrations,
training seeds and spawns each time):

  1    Phase 1: 197 s of demonstrations in turtlebot3_world, the baseline trained
  2    Phase 2: the Phase 1 model deployed in the full stack (MC dropout + safety + arbiter)
  2.5  the seed's DAgger: 197 s of demonstrations driven from the poses where the Phase 1
       model's u was highest in Phase 2, every state labelled (~985 samples), retrained, deployed
  4    the Phase 2.5 model in empty, house and turtlebot3_world
  5    the seed's five ablation configurations, and plain BC with the seed's arbiter (--shield off)
  Q1-3 which DAgger labels, which uncertainty source, learned thresholds (cheap, offline)

then, once: a wall-clock run for the latency (Table 7) and the shipped model
(models/seed-phase2.5.pt, the stack as compose.yaml runs it) in turtlebot3_world and house. Each
claim of the seed is judged over the repetitions of each regime (wary/study/claims.py).

Regimes: `scripted`, the smooth memoryless expert (services/expert/controller.py), and
`teleop-like`, that expert's judgement through a simulated person at the teleop keyboard
(services/expert/person.py), the kind of demonstrator the seed had.

    OUT/report.md, OUT/*.png, OUT/metrics.json    the report ("repeats": N at the top)
    OUT/REGIME/rep-K/                             a repetition: data, models, runs, log.txt
    OUT/system/                                   the wall-clock and shipped-model runs
    OUT/journal.jsonl                             one line per finished repetition

Cut for time (a repetition must cost minutes on a loaded 2-core machine): 30 training epochs
instead of the seed's 100 (the held-out MSE is flat from epoch 30), one seeded spawn of 45 s
per configuration and repetition, Q1's uniform and all-states gates, Q3's live runs.

A bar with an ETA counts the repetitions' finished steps (Phase 1 ... Q3, eight each) and the
system runs. Every run is lockstep (same seeds, same numbers) except the one wall-clock run. The
repetitions run --workers at a time through the campaign pool (wary/campaign/pool.py).
--quick shortens everything (a few minutes): its numbers
exercise the pipeline and mean nothing.

examples:
  wary reproduce --out docs/results/full
  wary reproduce --quick --out reports/quick
  wary reproduce --repeats 3 --regimes teleop-like --out reports/teleop
"""
from __future__ import annotations

import argparse
import json
import os
import pickle
import shutil
import time
from dataclasses import asdict, replace
from pathlib import Path

import numpy as np

from common.bus import add_robot_arg
from common.contract import DEFAULT_WORLD as TB3
from common.host import machine
from common.progress import Progress
from wary.campaign.pool import read_journal, run_tasks
from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.places import check_output_place
from wary.study import claims, seed
from wary.study.phases import QUICK, REGIMES, STEPS, STEPS_FILE, Plan, Repetition, RepetitionTask, aggregate, load_series
from wary.study.runner import logged

SHIPPED_MODEL = Path(__file__).resolve().parent.parent / "models" / "seed-phase2.5.pt"
SYSTEM_SEED = 900        # spawns and LiDAR noise of the system runs
# What a report folder of an earlier start holds (its journal from the first repetition on):
# only such a folder is deleted to be written afresh.
REPORT_MARKS = ("journal.jsonl", "metrics.json")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="every duration, epoch count and repetition count shortened: the whole pipeline in minutes")
    p.add_argument("--out", default=None, help="report folder (default reports/full or reports/quick)")
    p.add_argument("--repeats", type=int, help="repetitions per regime (default 5; --quick 2)")
    p.add_argument("--regimes", nargs="+", choices=REGIMES, default=list(REGIMES),
                   help="demonstrator regimes to run (default both)")
    p.add_argument("--workers", type=int, help="repetitions run at once (default 2, this machine's cores)")
    add_robot_arg(p)
    p.add_argument("--resume", action="store_true",
                   help="keep the repetitions an interrupted run of the same --out finished (its journal.jsonl) "
                        "and run only the rest; without it --out is emptied first")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite report.md and the figures of an existing --out from its metrics.json and "
                        "series.pickle, without running anything (after a change to wary/report/)")


def system(out: Path, plan: Plan, robot: str, regime: str) -> tuple[dict, dict]:
    """The wall-clock run (latency) and the shipped model's runs, in this process."""
    from wary.collect import spawn_plan

    rep = Repetition(out, plan, regime, 0, robot)
    rep.folder = out / "system"
    with logged(rep.folder / "log.txt"):
        wall = rep.deploy("wall-clock", TB3, out / regime / "rep-0" / "models" / "phase2.5.pt",
                          spawn_plan(TB3, 1, SYSTEM_SEED)[0], duration=plan.wall_s, lockstep=False)
        shipped = {}
        for world in (TB3, "house"):
            runs = [rep.deploy(f"shipped-{world}-{k}", world, SHIPPED_MODEL, planned, uncertainty=None)
                    for k, planned in enumerate(spawn_plan(world, plan.shipped_spawns, SYSTEM_SEED))]
            shipped[world] = {"runs": runs, "table": aggregate(runs)}
    s = rep.series["wall-clock"]
    f = wall["figures"]
    m = {"wall_clock_run": wall, "update_rate_hz": f["ticks"] / f["sim_time_s"] if f.get("sim_time_s") else None,
         "latency_p50_ms": f.get("latency_p50_ms"), "latency_p99_ms": f.get("latency_p99_ms"),
         "policy_infer_p50_ms": float(np.nanmedian(s["policy"][:, 5])) if len(s["policy"]) else None,
         "policy_infer_p99_ms": float(np.nanpercentile(s["policy"][:, 5], 99)) if len(s["policy"]) else None,
         "shipped": shipped, "retries": rep.retries}
    return m, {f"system/{k}": v for k, v in rep.series.items()}


def run(args: argparse.Namespace) -> int:
    from wary import report

    plan = plan_of(args)
    out = check_output_place(args.out or f"reports/{plan.name}")
    if args.report_only:
        report.rewrite(out)
        print(f"wary reproduce: rewrote {out / 'report.md'}")
        return 0
    if out.exists() and not args.resume:
        empty_report_folder(out)
    out.mkdir(parents=True, exist_ok=True)
    m = metrics_header(plan, args.regimes)
    t0 = time.monotonic()
    tasks = [RepetitionTask(f"{regime}/rep-{k}", str(out), plan, regime, k, args.robot)
             for k in range(plan.repeats) for regime in args.regimes]
    # The bar counts the repetitions' finished steps (each writes them to its STEPS_FILE), and
    # the system runs as one step more; a resumed run's journaled repetitions count as done.
    journaled = sum(1 for t in tasks if t.name in read_journal(out / "journal.jsonl"))
    bar = Progress("wary reproduce", len(tasks) * len(STEPS) + 1, "steps", every_s=60.0,
                   already=journaled * len(STEPS))

    def steps_done() -> float:
        return sum(_lines(out / t.regime / f"rep-{t.index}" / STEPS_FILE) for t in tasks)

    def say(text: str) -> None:
        elapsed = time.monotonic() - t0
        bar.print(f"[{int(elapsed // 60):02d}:{int(elapsed % 60):02d}] {text}")

    say(f"wary reproduce ({plan.name}): {plan.repeats} repetition(s) x {', '.join(args.regimes)}, "
        f"{plan.workers} at a time, into {out} (each repetition's log: {out}/REGIME/rep-K/log.txt)")

    def progress(done: int, total: int, name: str, result: dict) -> None:
        say(f"  {name} {'failed: ' + result['error'] if 'error' in result else 'done'} ({done}/{total})")
        bar.update(steps_done(), f"{done}/{total} repetitions")

    with bar.ticking(steps_done, every_s=2.0):
        try:
            series = measure(out, plan, tasks, args.robot, m, progress, say)
            bar.update(bar.total, "system runs done")
        except RuntimeError as exc:
            bar.close()
            (out / "metrics.json").write_text(json.dumps(m, indent=1, default=float))
            raise CommandError(str(exc)) from None
        except KeyboardInterrupt as exc:
            bar.close()
            (out / "metrics.json").write_text(json.dumps({**m, "interrupted": True}, indent=1, default=float))
            raise Interrupted(signal_of(exc), f"the finished repetitions are journaled in {out / 'journal.jsonl'} "
                                              f"({out / 'metrics.json'} says \"interrupted\": true); to resume: "
                                              f"the same command with --resume") from None
    claims.conclude(m)
    m["wall_s"] = round(time.monotonic() - t0, 1)
    m["machine"]["load_at_end"] = [round(x, 2) for x in os.getloadavg()]   # beside load_at_start: was it shared?
    say("writing the report and figures")
    write_report(out, m, series)
    say(f"done in {m['wall_s'] / 60:.1f} min: {out / 'report.md'}")
    return 0


def plan_of(args: argparse.Namespace) -> Plan:
    """The full plan or --quick's, with --repeats and --workers where given."""
    plan = QUICK if args.quick else Plan()
    plan = replace(plan, **{k: v for k, v in (("repeats", args.repeats), ("workers", args.workers)) if v is not None})
    if plan.repeats < 1 or plan.workers < 1:
        raise UsageError("--repeats and --workers must be >= 1")
    return plan


def empty_report_folder(out: Path) -> None:
    """A report is regenerated whole, with no stale runs beside the new ones: an earlier start's
    folder is deleted, a folder of other files refused."""
    if any(out.iterdir()) and not any((out / name).exists() for name in REPORT_MARKS):
        raise UsageError(f"--out {out} holds files that are no report of wary reproduce: they are not "
                         f"deleted; give a new or empty folder")
    shutil.rmtree(out)


def metrics_header(plan: Plan, regimes: list[str]) -> dict:
    """What metrics.json says before anything runs: the plan, the command, the machine, the seed's values."""
    import torch

    from wary.train import command_line

    return {"repeats": plan.repeats, "regimes": list(regimes), "plan": asdict(plan),
            "command": command_line(), "started": time.strftime("%Y-%m-%d %H:%M:%S"),
            "machine": {**machine(), "torch": torch.__version__, "numpy": np.__version__},
            "seed_paper": {"source": seed.SOURCE, "values": seed.all_values()}}


def measure(out: Path, plan: Plan, tasks: list[RepetitionTask], robot: str, m: dict, progress, say) -> dict:
    """The repetitions of m's regimes (through the campaign pool, journaled), then the system
    runs: their figures into m, their time series returned. RuntimeError when a repetition failed twice."""
    results = run_tasks(tasks, out / "journal.jsonl", plan.workers, progress)
    failed = [f"{name}: {r['error']}" for name, r in results.items() if "error" in r]
    if failed:
        raise RuntimeError(f"repetitions failed twice ({'; '.join(failed)}); "
                           f"their logs: {out}/REGIME/rep-K/log.txt")
    regimes = m["regimes"]
    series: dict = {}
    m["reps"] = {regime: [results[f"{regime}/rep-{k}"] for k in range(plan.repeats)] for regime in regimes}
    for regime in regimes:
        for k in range(plan.repeats):
            series.update(load_series(out, regime, k))
    say("system figures: one wall-clock run, and the shipped model in turtlebot3_world and house")
    m["system"], more = system(out, plan, robot, regimes[0])
    series.update(more)
    return series


def write_report(out: Path, m: dict, series: dict) -> None:
    from wary import report

    # The series are kept so that the report can be rewritten without the runs.
    with open(out / "series.pickle", "wb") as f:
        pickle.dump(series, f)
    (out / "metrics.json").write_text(json.dumps(m, indent=1, default=float))   # --report-only works from here on
    report.write(out, m, series)


def _lines(path: Path) -> int:
    try:
        return len(path.read_text().splitlines())
    except OSError:
        return 0
