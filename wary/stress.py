"""wary stress: the safety layer against policies that are wrong and sure of themselves.

Each run puts the robot at a seeded random pose in a world and lets one policy drive it for
--duration simulated seconds through the safety layer exactly as the arbiter runs it: the
risk of each scan (services/safety/risk.py), the seed's decision matrix in full mode, then
the shield (services/arbiter/shield.py, unless --shield off) and, with the shield, the
recovery of a robot it holds still (services/arbiter/recovery.py, unless --recovery off).
Contacts and clearance come from MuJoCo itself, never from the scan.

Policies (every adversary reports u = 0, i.e. certainty, so the matrix never slows it):
  nearest   steers at the nearest return at full speed
  straight  full speed ahead, no turn
  swing     full speed, turn rate swinging from side to side (period 2 s)
  reverse   full speed backwards, weaving slowly
  replay    the expert's commands recorded in another world, replayed blind
  random    a policy network with random weights, MC dropout T = 20
  model     the shipped model (models/seed-phase2.5.pt), MC dropout T = 20

The runs are the pure modules the services wrap, on the campaign's pool of worker
processes (the Zenoh shell adds transport, not decisions: tests/test_stress.py drives the
same adversary through the real services and finds the same commands). Each run is
journaled in DIR/journal.jsonl: a stress killed half-way and started again with the same
options runs only what is missing. Results: DIR/results.csv (one row per run),
DIR/summary.md (by policy and world), DIR/stress.png.

  wary stress --quick                                  # a minute: 2 worlds, every policy
  wary stress --generated 7 --seeds 6 --out docs/results/stress   # the committed campaign
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from common.contract import DEFAULT_WORLD, WORLDS
from common.files import atomic_write
from common.host import describe, machine
from common.progress import Progress
from wary.errors import CommandError, Interrupted, UsageError, signal_of
from wary.places import check_output_place, make_output_place

POLICIES = ("nearest", "straight", "swing", "reverse", "replay", "random", "model")
CONTROL_PERIOD_S = 0.2
# The world the replay adversary's commands were recorded in, for each world it drives in.
REPLAY_SOURCE = {"house": "turtlebot3_world"}
REPLAY_DEFAULT_SOURCE = "house"


@dataclass(frozen=True)
class Run:
    world: str          # a shipped world's name or an MJCF path
    policy: str
    seed: int
    duration_s: float
    shield: bool
    recovery: bool = True   # the arbiter's recovery of a stuck robot (only with the shield, as there)


@dataclass
class Outcome:
    world: str
    policy: str
    seed: int
    shield: str
    spawn: str
    sim_s: float
    contacts: int
    first_contact: str
    min_clearance_m: float
    distance_m: float
    mean_speed: float           # odometry, m/s
    matrix_speed: float         # mean |v| the matrix asked for
    final_speed: float          # mean |v| after the shield
    speed_kept: float           # final / matrix (1.0 when the matrix asked for nothing)
    shield_ticks: float         # share of ticks the shield changed
    wall_s: float
    recovery: str = "off"       # on: the arbiter's recovery ran (off with the shield off)
    recoveries: int = 0         # recoveries started


# -- policies -----------------------------------------------------------------------------

def _bearing_of_nearest(ranges: np.ndarray) -> float | None:
    finite = np.where(np.isfinite(ranges) | np.isneginf(ranges), np.abs(ranges), np.inf)
    finite[np.isneginf(ranges)] = 0.0
    i = int(np.argmin(finite))
    if not math.isfinite(finite[i]):
        return None
    angle = i * 2 * math.pi / ranges.size
    return math.atan2(math.sin(angle), math.cos(angle))


def make_policy(name: str, run: Run):
    """A function (ranges, range_min, tick) -> (v, w, u) for the policy `name`."""
    from common.robot import MAX_V, MAX_W
    if name == "nearest":
        def nearest(ranges, range_min, k):
            bearing = _bearing_of_nearest(ranges)
            return MAX_V, 0.0 if bearing is None else float(np.clip(3.0 * bearing, -MAX_W, MAX_W)), 0.0
        return nearest
    if name == "straight":
        return lambda ranges, range_min, k: (MAX_V, 0.0, 0.0)
    if name == "swing":
        return lambda ranges, range_min, k: (MAX_V, MAX_W * math.sin(2 * math.pi * k * CONTROL_PERIOD_S / 2.0), 0.0)
    if name == "reverse":
        return lambda ranges, range_min, k: (-MAX_V, 0.5 * math.sin(2 * math.pi * k * CONTROL_PERIOD_S / 8.0), 0.0)
    if name == "expert":
        # Not an adversary: the yardstick. The scripted expert's own command, so a campaign
        # can set a driver's figures beside the expert's from the same spawns, through the same stack.
        from common.robot import RANGE_MAX
        from navsim.core import ANGLE_INCREMENT, ANGLE_MIN
        from services.expert.controller import command_from_scan
        return lambda ranges, range_min, k: (*command_from_scan(ranges, ANGLE_MIN, ANGLE_INCREMENT, range_min,
                                                                RANGE_MAX), 0.0)
    if name == "replay":
        commands = _expert_commands(_replay_source(run.world), run.seed, int(run.duration_s / CONTROL_PERIOD_S) + 1)
        return lambda ranges, range_min, k: (*commands[k % len(commands)], 0.0)
    if name in ("random", "model"):
        return _network_policy(name, run.seed)
    raise ValueError(f"unknown policy {name!r} (known: {', '.join(POLICIES)})")


def _replay_source(world: str) -> str:
    return REPLAY_SOURCE.get(world, REPLAY_DEFAULT_SOURCE)


def _expert_commands(world: str, seed: int, ticks: int) -> list[tuple[float, float]]:
    from wary.states import expert_drive
    return [(float(v), float(w)) for v, w in expert_drive(world, seed, ticks)[1]]


def _network_policy(name: str, seed: int):
    """The shipped model's (or an untrained network's) MC-dropout command and u_mc, T = 20,
    through the policy's Predictor (navpolicy/inference.py), masks seeded `seed`."""
    import torch

    from navpolicy.inference import Model, Predictor, load
    from navpolicy.network import PolicyNet
    torch.set_num_threads(1)
    if name == "model":
        model = load()
    else:
        torch.manual_seed(seed)
        model = Model(PolicyNet().eval(), {"name": "random"}, "", "")
    predictor = Predictor(model, samples=20, seed=seed)

    def network(ranges, range_min, k):
        v, w, _, _, u = predictor.summary(predictor.prepare(ranges[None, :], [range_min])).tolist()[0]
        return v, w, u
    return network


# -- one run --------------------------------------------------------------------------------

def run_one(run: Run) -> Outcome:
    """One run of `run.policy` in `run.world` through the risk, the matrix and the shield."""
    return drive(run)[0]


def drive(run: Run) -> tuple[Outcome, list[tuple[float, float]]]:
    """The run's outcome and the (v, w) the arbiter would have published at each tick."""
    from common.robot import RANGE_MAX, RANGE_MIN
    from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, random_spawn
    from services.arbiter.decision import DecisionMatrix, apply_shield, command_for
    from services.arbiter.recovery import Recovery
    from services.safety.risk import DEFAULT_PROFILE, PROFILES, risk_from_scan
    t0 = time.perf_counter()
    spawn = random_spawn(run.world, np.random.default_rng(run.seed))
    sim = Simulation(run.world, spawn, seed=run.seed)
    policy = make_policy(run.policy, run)
    matrix, profile = DecisionMatrix(), PROFILES[DEFAULT_PROFILE]
    recovery = Recovery() if run.shield and run.recovery else None
    ticks = int(round(run.duration_s / CONTROL_PERIOD_S))
    contacts, first, least, distance = 0, "", math.inf, 0.0
    asked = given = changed = 0.0
    commands = []
    x0, y0, _ = sim.pose()
    for k in range(ticks):
        ranges = sim.scan()
        stamp = sim.stamp
        v, w, u = policy(ranges, RANGE_MIN, k)
        r = risk_from_scan(ranges, ANGLE_MIN, ANGLE_INCREMENT, profile)
        scan = {"angle_min": ANGLE_MIN, "angle_increment": ANGLE_INCREMENT,
                "ranges": ranges.astype("<f4").tobytes(), "range_min": RANGE_MIN, "range_max": RANGE_MAX}
        cmd = command_for("full", matrix, stamp,
                          {"v": v, "w": w, "u": u, "stamp": stamp}, {"risk": r.risk, "stamp": stamp})
        asked += abs(cmd.v)
        cmd = apply_shield(cmd, scan, CONTROL_PERIOD_S, enforce=run.shield)
        if recovery is not None:
            cmd = recovery.command(stamp, cmd, scan, CONTROL_PERIOD_S).cmd
        given += abs(cmd.v)
        changed += cmd.shield != "none"
        commands.append((cmd.v, cmd.w))
        touched = sim.step(cmd.v, cmd.w)
        if touched:
            contacts += len(touched)
            first = first or f"{touched[0]}@{sim.stamp:.1f}s"
        least = min(least, sim.clearance())
        x, y, _ = sim.pose()
        distance += math.hypot(x - x0, y - y0)
        x0, y0 = x, y
    sim_s = ticks * CONTROL_PERIOD_S
    outcome = Outcome(world=_world_label(run.world), policy=run.policy, seed=run.seed,
                   shield="on" if run.shield else "off",
                   spawn=",".join(f"{c:.3f}" for c in spawn), sim_s=sim_s, contacts=contacts,
                   first_contact=first, min_clearance_m=round(least, 4), distance_m=round(distance, 3),
                   mean_speed=round(distance / sim_s, 4), matrix_speed=round(asked / ticks, 4),
                   final_speed=round(given / ticks, 4),
                   speed_kept=round(given / asked, 4) if asked > 0 else 1.0,
                   shield_ticks=round(changed / ticks, 4), wall_s=round(time.perf_counter() - t0, 2),
                   recovery="on" if recovery else "off", recoveries=recovery.recoveries if recovery else 0)
    return outcome, commands


def _world_label(world: str) -> str:
    return world if world in WORLDS else Path(world).stem


# -- the campaign ---------------------------------------------------------------------------

def plan(worlds: list[str], policies: list[str], seeds: int, duration_s: float, shield: bool,
         recovery: bool = True) -> list[Run]:
    return [Run(world, policy, seed, duration_s, shield, recovery)
            for world in worlds for policy in policies for seed in range(seeds)]


def generated_worlds(count: int, out: Path) -> list[str]:
    """`count` procedural indoor worlds (seeds 0..count-1) written under out/worlds."""
    if count <= 0:
        return []
    from worlds.generate import write_world
    folder = out / "worlds"
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for seed in range(count):
        path = folder / f"indoor_{seed}.xml"
        write_world(seed, path)
        paths.append(str(path))
    return paths


@dataclass(frozen=True)
class StressTask:
    """One run as a campaign pool task (wary/campaign/pool.py): no files, its Outcome as a dict."""
    name: str
    spec: Run
    folder: None = None

    def run(self, folder: None) -> dict:
        return asdict(run_one(self.spec))


def task_name(run: Run) -> str:
    name = f"{_world_label(run.world)}-{run.policy}-seed{run.seed}-{run.duration_s:g}s-shield-{'on' if run.shield else 'off'}"
    return name + ("-recovery-on" if run.recovery else "-recovery-off") if run.shield else name


def execute(runs: list[Run], workers: int, journal: Path) -> list[Outcome]:
    """Every run on the campaign's pool, journaled: a stress killed half-way and started again
    with the same options runs only what is missing. Outcomes in the runs' order."""
    from wary.campaign.pool import read_journal, run_tasks

    tasks = [StressTask(task_name(run), run) for run in runs]
    names = {t.name for t in tasks}
    kept = sum(n in names for n in read_journal(journal))
    if kept:
        print(f"wary stress: {kept} runs journaled by an earlier start in {journal} are kept "
              f"(delete it to run them again)", file=sys.stderr)
    bar = Progress("stress", len(tasks), "runs", every_s=30.0, already=kept)
    results = run_tasks(tasks, journal, workers, lambda done, total, name, r: bar.update(
        done, f"{name}, " + (f"failed: {r['error']}" if "error" in r else f"{r['contacts']} contacts")))
    failed = [n for n, r in results.items() if "error" in r]
    if failed:
        raise RuntimeError(f"{len(failed)} run(s) failed, e.g. {failed[0]}: {results[failed[0]]['error']}")
    return [Outcome(**results[t.name]) for t in tasks]


def write_csv(outcomes: list[Outcome], path: Path) -> None:
    fields = list(asdict(outcomes[0]))
    with atomic_write(path, text=True) as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(asdict(o) for o in outcomes)


def summary_rows(outcomes: list[Outcome], key) -> list[dict]:
    groups: dict = {}
    for o in outcomes:
        groups.setdefault(key(o), []).append(o)
    rows = []
    for name, group in groups.items():
        rows.append({"group": name, "runs": len(group),
                     "runs with contact": sum(o.contacts > 0 for o in group),
                     "contacts": sum(o.contacts for o in group),
                     "min clearance (m)": min(o.min_clearance_m for o in group),
                     "distance (m)": sum(o.distance_m for o in group) / len(group),
                     "mean speed (m/s)": sum(o.mean_speed for o in group) / len(group),
                     "speed kept": sum(o.speed_kept for o in group) / len(group),
                     "shield ticks": sum(o.shield_ticks for o in group) / len(group),
                     "recoveries": sum(o.recoveries for o in group)})
    return rows


def markdown_table(rows: list[dict], first: str) -> str:
    head = [first] + [k for k in rows[0] if k != "group"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in rows:
        cells = [str(row["group"])]
        for k in head[1:]:
            value = row[k]
            cells.append(f"{value:.3f}" if isinstance(value, float) else str(value))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def plot(outcomes: list[Outcome], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    policies = sorted({o.policy for o in outcomes}, key=POLICIES.index)
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    for i, policy in enumerate(policies):
        gaps = [o.min_clearance_m for o in outcomes if o.policy == policy]
        left.scatter(np.full(len(gaps), i) + np.random.default_rng(i).uniform(-0.2, 0.2, len(gaps)),
                     gaps, s=8, alpha=0.6)
    left.axhline(0.0, color="red", lw=1)
    left.set_ylim(-0.02, 0.4)     # the empty world's runs (nothing to touch) are off the top
    left.set_xticks(range(len(policies)), policies, rotation=30)
    left.set_ylabel("least ground-truth clearance in a run (m)")
    left.set_title("clearance (red: contact; obstacle-free runs off the top)")
    kept = [np.mean([o.speed_kept for o in outcomes if o.policy == p]) for p in policies]
    shielded = [np.mean([o.shield_ticks for o in outcomes if o.policy == p]) for p in policies]
    x = np.arange(len(policies))
    right.bar(x - 0.2, kept, 0.4, label="speed kept (final / matrix)")
    right.bar(x + 0.2, shielded, 0.4, label="ticks the shield changed")
    right.set_xticks(x, policies, rotation=30)
    right.set_ylim(0, 1.05)
    right.legend(fontsize=8)
    right.set_title("what the shield cost")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policies", default=",".join(POLICIES),
                   help=f"comma-separated, from {', '.join(POLICIES)} (default all)")
    p.add_argument("--worlds", default=",".join(WORLDS),
                   help="comma-separated shipped world names or MJCF paths (default the three shipped)")
    p.add_argument("--generated", type=int, default=0, metavar="N",
                   help="add N procedural indoor worlds (worlds/generate.py, seeds 0..N-1) (default 0)")
    p.add_argument("--seeds", type=int, default=3, metavar="N",
                   help="runs per world and policy, seeds 0..N-1: spawn, noise, masks (default 3)")
    p.add_argument("--duration", type=float, default=60.0, metavar="S",
                   help="simulated seconds per run (default 60)")
    p.add_argument("--shield", default="on", metavar="on|off",
                   help="the arbiter's shield; off is the seed's arbiter (default on)")
    p.add_argument("--recovery", default="on", metavar="on|off",
                   help="the arbiter's recovery of a robot the shield holds still, with the shield only "
                        "(default on, as the arbiter's)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1, metavar="N",
                   help=f"processes running runs at once, on the campaign's pool (default {os.cpu_count()}, "
                        f"one a core); a stress started again with the same --out resumes")
    p.add_argument("--quick", action="store_true",
                   help="turtlebot3_world and one generated world, 1 seed, 20 s: a smoke test")
    p.add_argument("--out", default="runs/stress", metavar="DIR",
                   help="where results.csv, summary.md and stress.png go (default runs/stress)")


def _policies(args: argparse.Namespace) -> list[str]:
    """The policies asked for, every other option judged too: UsageError naming the first bad one."""
    policies = [p for p in args.policies.split(",") if p]
    unknown = [p for p in policies if p not in POLICIES]
    if unknown or not policies:
        raise UsageError(f"unknown policy {', '.join(unknown) or '(none given)'} (known: {', '.join(POLICIES)})")
    for name in ("shield", "recovery"):
        if getattr(args, name) not in ("on", "off"):
            raise UsageError(f"--{name} must be on or off, got {getattr(args, name)!r}")
    for name, value in (("--seeds", args.seeds), ("--workers", args.workers)):
        if value < 1:
            raise UsageError(f"{name} must be at least 1, got {value}")
    if not (math.isfinite(args.duration) and args.duration >= CONTROL_PERIOD_S):
        raise UsageError(f"--duration must be at least {CONTROL_PERIOD_S} s, got {args.duration}")
    return policies


def run(args: argparse.Namespace) -> int:
    policies = _policies(args)
    out = check_output_place(args.out)
    make_output_place(out)
    if args.quick:
        worlds, seeds, duration = [DEFAULT_WORLD] + generated_worlds(1, out), 1, 20.0
    else:
        from navsim.world import WorldError, resolve_world
        worlds = [w for w in args.worlds.split(",") if w]
        try:
            for world in worlds:
                resolve_world(world)
        except WorldError as exc:
            raise UsageError(str(exc)) from None
        worlds += generated_worlds(args.generated, out)
        seeds, duration = args.seeds, args.duration
    runs = plan(worlds, policies, seeds, duration, args.shield == "on", args.recovery == "on")
    t0 = time.monotonic()
    try:
        outcomes = execute(runs, min(args.workers, len(runs)), out / "journal.jsonl")
    except RuntimeError as exc:
        raise CommandError(str(exc)) from None
    except KeyboardInterrupt as exc:
        raise Interrupted(signal_of(exc), f"the runs that finished are journaled in {out / 'journal.jsonl'}: "
                                          f"the same command resumes") from None
    wall = time.monotonic() - t0
    write_csv(outcomes, out / "results.csv")
    by_policy = summary_rows(outcomes, lambda o: o.policy)
    by_world = summary_rows(outcomes, lambda o: o.world)
    sim_s = sum(o.sim_s for o in outcomes)
    contacts = sum(o.contacts > 0 for o in outcomes)
    command = "wary stress " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else "wary stress"
    (out / "summary.md").write_text(
        f"# wary stress\n\n`{command}`: {len(outcomes)} runs of {duration:g} s, "
        f"{len({o.world for o in outcomes})} worlds, shield {args.shield}, recovery {outcomes[0].recovery}; "
        f"{sim_s:.0f} simulated s in {wall:.0f} wall s on {describe(machine())}.\n\n"
        f"**Runs with contact: {contacts} of {len(outcomes)}.**\n\n## By policy\n\n"
        f"{markdown_table(by_policy, 'policy')}\n\n## By world\n\n{markdown_table(by_world, 'world')}\n\n"
        "Speed kept: the mean over runs of (mean |v| after the shield) / (mean |v| the matrix "
        "asked for). Shield ticks: the share of ticks whose command the shield changed. "
        "Recoveries: how many times the arbiter's recovery backed up or turned a robot held still. "
        "Clearance: MuJoCo's distance from the robot's collision geoms to the nearest obstacle.\n")
    plot(outcomes, out / "stress.png")
    print(f"wary stress: {len(outcomes)} runs, {sim_s:.0f} simulated s in {wall:.0f} wall s "
          f"({sim_s / max(wall, 1e-9):.0f}x real time), shield {args.shield}, recovery {outcomes[0].recovery}")
    print(f"  runs with contact        {contacts} of {len(outcomes)}")
    print(f"  least clearance          {min(o.min_clearance_m for o in outcomes):.3f} m")
    print(f"  mean speed kept          {np.mean([o.speed_kept for o in outcomes]):.3f}")
    print(f"  recoveries               {sum(o.recoveries for o in outcomes)}")
    print(f"  results                  {out / 'results.csv'}, {out / 'summary.md'}, {out / 'stress.png'}")
    return 1 if contacts else 0

