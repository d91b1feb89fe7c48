"""wary campaign: a matrix of seeded lockstep runs, run by a pool of isolated stacks, resumable.

The matrix is worlds x spawns x drivers (--model files and --policy adversaries) x modes x
seeds, each run --duration simulated seconds, in lockstep, every seed of every service the
row's (wary/campaign/matrix.py): the same row gives the same figures on any start. The runs
go --fleet at a time into a fleet stack (one sim process stepping each run's robot in a
world of its own, one policy, safety and arbiter for all, a recorder each: wary/stack/fleet.py),
each on a private rendezvous socket, --workers stacks at once; a run's figures and recording
are those of a stack of its own, bit for bit, so --fleet changes how fast, not what.

Writes DIR/results.csv (one row per run, in the matrix's order), DIR/runs/fleet-NNN/NAME/ (or
DIR/runs/NAME/ for a run alone: run.mcap, summary.json; the services' logs in the stack's
folder), DIR/campaign.json (the matrix) and DIR/journal.jsonl.
Killed at any moment (SIGKILL included) and started again with the same command, it runs
only what is not yet journaled: every run exactly once, no half-written row or file. A run
that failed twice is reported and left out of results.csv; the next start tries it again.

examples:
  wary campaign --worlds turtlebot3_world,house --seeds 0-3 --duration 60 --out runs/c1
  wary campaign --policy straight,swing --mode full,passthrough --spawns 3 --seeds 0-9 --out runs/c2
  wary campaign --config campaign.yaml --workers 2 --out runs/c3
  wary campaign --seeds 0-15 --fleet 1 --out runs/c4          # a stack each run

campaign.yaml holds the same names: worlds, spawns, models, policies, modes, seeds, duration.
"""
from __future__ import annotations

import argparse
import csv
import io
import json
import math
import resource
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

from common.contract import DEFAULT_ROBOT, MODES
from common.files import atomic_write
from common.progress import Progress
from wary.campaign import matrix
from wary.errors import Interrupted, UsageError, signal_of
from wary.places import RUN_BYTES_PER_SIM_S, check_output_place, make_output_place

COLUMNS = ("name", "world", "spawn", "spawn_pose", "driver", "mode", "seed", "duration_s",
           "sim_s", "wall_s", "ticks", "collisions", "distance_m", "mean_speed", "min_clearance_m",
           "stale_stops", "invalid_stops", "on_time_pct", "mean_policy_speed", "mean_final_speed",
           "speed_reduction_pct", "u_mean", "u_high_pct", "mean_risk", "shield_pct", "recoveries", "recovery_s",
           "recording")
# --fleet auto: enough runs a stack that every worker gets a fleet, at most MAX_FLEET. On this
# 2-core machine 8 runs in fleets of 4 (two at once) ran 1.59x faster than a stack a run, on
# two thirds of the CPU, and 16 runs in fleets of 8 1.20x faster than in fleets of 4
# (docs/campaigns.md); larger fleets were not measured.
MAX_FLEET = 8
# Figures the row takes from the run's summary as they are (wary/summary.py's names).
FIGURES = ("ticks", "collisions", "distance_m", "mean_speed", "min_clearance_m", "on_time_pct",
           "mean_policy_speed", "mean_final_speed", "speed_reduction_pct", "u_mean", "u_high_pct",
           "mean_risk", "shield_pct", "recoveries", "recovery_s")


def add_arguments(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("the matrix (each a comma list; or all in --config)")
    g.add_argument("--worlds", help="shipped world names or MJCF paths (default turtlebot3_world)")
    g.add_argument("--spawns", type=int, help="poses per world: the world's own, then seeded random ones (default 1)")
    g.add_argument("--model", dest="models", help="policy model files (default the shipped models/driver.pt)")
    g.add_argument("--policy", dest="policies",
                   help=f"adversaries driving in the policy's place: {', '.join(matrix.POLICIES)} (wary/adversary.py)")
    g.add_argument("--mode", dest="modes", help=f"arbiter modes: {', '.join(MODES)} (default full)")
    g.add_argument("--seeds", help="seeds, e.g. 0-3 or 0,5,7: LiDAR noise and dropout masks (default 0)")
    g.add_argument("--duration", type=float, help="simulated seconds per run (default 60)")
    g.add_argument("--config", type=Path, metavar="FILE",
                   help="a YAML file with the same names; options given here override it")
    p.add_argument("--out", type=Path, required=True, metavar="DIR",
                   help="the campaign's folder; run the same command again to resume it")
    p.add_argument("--workers", default="auto", metavar="N|auto",
                   help="stacks at once (default auto: one per core, what paid on this machine)")
    p.add_argument("--fleet", default="auto", metavar="K|auto",
                   help="runs per stack: K rows of the same model and mode share one sim process and one "
                        "policy, safety and arbiter (a recorder each), each row's figures those it has alone, "
                        "bit for bit; 1: a stack each; the rows of a --policy adversary always run alone "
                        f"(default auto: the model-driven runs over the workers, at most {MAX_FLEET}, what paid "
                        "on this machine: docs/campaigns.md)")
    p.add_argument("--ray", metavar="ADDRESS",
                   help="run on the Ray cluster at ADDRESS (e.g. 10.0.0.5:6379) instead, one stack a CPU; "
                        "needs pip install -e '.[cluster]' on every node (docs/campaigns.md)")


def auto_fleet(rows: list[matrix.Row], workers: int | None) -> int:
    """--fleet auto: the model-driven runs spread over the workers, 1 to MAX_FLEET a stack."""
    from wary.campaign.pool import default_workers

    model_rows = sum(not r.driver.startswith("policy:") for r in rows)
    return max(1, min(MAX_FLEET, math.ceil(model_rows / (workers or default_workers()))))


def count_or_auto(text: str, option: str, what: str) -> int | None:
    """`option`'s value: None for auto, else a whole number of at least 1 (MatrixError)."""
    if text == "auto":
        return None
    try:
        n = int(text)
    except ValueError:
        n = 0
    if n < 1:
        raise matrix.MatrixError(f"{option} must be auto or a whole number of at least 1 ({what}), got {text!r}")
    return n


def csv_row(row: matrix.Row, result: dict, recording: str | None = None) -> dict:
    stops = result.get("stops") or {}
    return {"name": row.name, "world": row.world, "spawn": row.spawn, "spawn_pose": row.spawn_pose or "",
            "driver": row.driver, "mode": row.mode, "seed": row.seed, "duration_s": row.duration,
            "sim_s": result.get("sim_time_s"), "wall_s": result.get("wall_s"),
            **{k: result.get(k) for k in FIGURES},
            "stale_stops": stops.get("stale"), "invalid_stops": stops.get("invalid"),
            "recording": recording or f"runs/{row.name}/run.mcap"}


def results_csv(rows: list[matrix.Row], results: dict[str, dict], recordings: dict[str, str] | None = None) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        result = results.get(row.name)
        if result is not None and "error" not in result:
            writer.writerow({k: "" if v is None else v
                             for k, v in csv_row(row, result, (recordings or {}).get(row.name)).items()})
    return buffer.getvalue()


@dataclass
class Pass:
    """One start of a campaign: every result, those of the runs made in this start, and this
    start's wall and CPU seconds (every worker and service process, user + system; None on
    a Ray cluster, whose processes are not this one's children)."""
    results: dict[str, dict]
    fresh: dict[str, dict]
    wall_s: float
    cpu_s: float | None

    def line(self) -> str:
        runs = [r for r in self.fresh.values() if "error" not in r]
        sim_s = sum(r.get("sim_time_s") or 0.0 for r in runs)
        factor = sim_s / self.wall_s if self.wall_s > 0 else float("nan")
        return (f"{len(runs)} runs, {sim_s:.0f} simulated s in {self.wall_s:.0f} wall s, {factor:.1f}x real time"
                + (f" ({self.cpu_s:.0f} CPU s)" if self.cpu_s is not None else ""))


def campaign_tasks(rows: list[matrix.Row], out: Path, robot: str, fleet: int):
    """The pool's tasks for the rows, and each row's recording (relative to out). fleet = 1:
    a StackRun each. fleet = K > 1: the rows driven by a model file, K at a time of the same
    model and mode in the matrix's order, share a FleetRun (runs/fleet-NNN/ROW/); the rows of
    an adversary policy (a replaced policy service) still run alone."""
    from wary.campaign.tasks import FleetRun, StackRun

    tasks, recordings, groups = [], {}, {}
    for row in rows:
        if fleet > 1 and not row.driver.startswith("policy:"):
            groups.setdefault((row.driver, row.mode), []).append(row)
            continue
        tasks.append(StackRun(row.name, matrix.stack_config(row, robot), out / "runs" / row.name))
        recordings[row.name] = f"runs/{row.name}/run.mcap"
    chunks = [group[i:i + fleet] for group in groups.values() for i in range(0, len(group), fleet)]
    for k, chunk in enumerate(chunks):
        name = f"fleet-{k:03d}"
        tasks.append(FleetRun(name, tuple(r.name for r in chunk), tuple(matrix.stack_config(r, robot) for r in chunk),
                              out / "runs" / name))
        recordings.update({r.name: f"runs/{name}/{r.name}/run.mcap" for r in chunk})
    return tasks, recordings


def row_results(results: dict[str, dict], rows_of: dict[str, tuple[str, ...]]) -> dict[str, dict]:
    """Task results by row: a FleetRun's rows each under its own name; a failed fleet's
    error under each of its rows (`rows_of`: a task's rows, by the task's name)."""
    out = {}
    for name, result in results.items():
        if "runs" in result:
            out.update(result["runs"])
        else:
            out.update(dict.fromkeys(rows_of.get(name, (name,)), result))
    return out


def run_campaign(rows: list[matrix.Row], out: Path, workers: int | None, robot: str = DEFAULT_ROBOT,
                 stream=sys.stderr, ray: str | None = None, fleet: int | None = None) -> Pass:
    """The rows on the pool, `fleet` runs a stack (None: auto_fleet)."""
    from wary.campaign.pool import read_journal, run_tasks

    journal = out / "journal.jsonl"
    tasks, recordings = campaign_tasks(rows, out, robot, fleet or auto_fleet(rows, workers))
    rows_of = {t.name: getattr(t, "names", (t.name,)) for t in tasks}
    known = row_results({n: e["result"] for n, e in read_journal(journal).items() if n in rows_of}, rows_of)
    bar = Progress("campaign", len(rows), "runs", stream=stream, every_s=30.0, already=len(known))
    done: dict[str, dict] = {}

    def progress(finished: int, total: int, name: str, result: dict) -> None:
        fresh = row_results({name: result}, rows_of)
        done.update(fresh)
        if "error" not in result:    # journaled: results.csv holds every journaled run, at every moment
            known.update(fresh)
            with atomic_write(out / "results.csv", text=True) as f:
                f.write(results_csv(rows, known, recordings))
        last = fresh[rows_of[name][-1]]
        bar.update(len(known) if "error" not in result else bar.done + len(fresh),
                   f"{name}: " + (f"failed: {result['error']}" if "error" in result else
                                  f"{last.get('distance_m', 0):.1f} m, {last.get('collisions')} collisions"
                                  + (f" (and {len(fresh) - 1} more runs)" if len(fresh) > 1 else "")))

    t0, cpu0 = time.monotonic(), _children_cpu_s()
    results = row_results(run_tasks(tasks, journal, workers, progress, ray=ray), rows_of)
    wall = time.monotonic() - t0
    with atomic_write(out / "results.csv", text=True) as f:   # also when every run was journaled already
        f.write(results_csv(rows, results, recordings))
    return Pass(results, done, wall, None if ray else _children_cpu_s() - cpu0)


def _children_cpu_s() -> float:
    """CPU of every finished descendant: the pool's workers, once it has reaped them, count
    the services they reaped."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(args: argparse.Namespace) -> int:
    from wary.campaign.cluster import ClusterError
    from wary.campaign.pool import PoolError

    try:
        spec = matrix.from_yaml(args.config) if args.config else {}
        spec.update({k: getattr(args, k) for k in matrix.KEYS if getattr(args, k) is not None})
        rows = matrix.rows(spec)
        workers = count_or_auto(args.workers, "--workers", "stacks at once")
        fleet = count_or_auto(args.fleet, "--fleet", "runs per stack")
    except matrix.MatrixError as exc:
        raise UsageError(str(exc)) from None
    check_output_place(args.out, need_bytes=int(len(rows) * rows[0].duration * RUN_BYTES_PER_SIM_S))
    make_output_place(args.out)
    with atomic_write(args.out / "campaign.json", text=True) as f:
        json.dump({"matrix": spec, "runs": [asdict(r) | {"name": r.name} for r in rows]}, f, indent=1, default=str)
    print(f"wary campaign: {len(rows)} runs of {rows[0].duration:g} simulated s into {args.out}", file=sys.stderr)
    try:
        done = run_campaign(rows, args.out, workers, ray=args.ray, fleet=fleet)
    except (PoolError, ClusterError) as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt as exc:
        raise Interrupted(signal_of(exc), f"the runs that finished are journaled in {args.out}: the same "
                                          f"command resumes") from None
    failed = {n: r["error"] for n, r in done.results.items() if "error" in r}
    kept = len(done.results) - len(done.fresh)
    print(f"wary campaign: {done.line()}" + (f" (+{kept} runs journaled by an earlier start)" if kept else ""))
    print(f"wary campaign: wrote {args.out / 'results.csv'}")
    for name, error in failed.items():
        print(f"wary campaign: {name} failed twice: {error}", file=sys.stderr)
    return 1 if failed else 0
