"""Reproduce the seed's study end to end, and answer the questions it left open.

Every step is one of the project's own commands (`wary collect`, `wary train`, `wary dagger`)
or a run of the stack launcher (wary/stack.py), with recorded seeds; what they leave behind (recordings,
model cards, round records) is read back with common.recording and navpolicy.dataset, and
wary.report turns it into report.md, PNG figures and metrics.json.

  1    Phase 1: 197 s of expert demonstrations in turtlebot3_world, the baseline trained
  2    Phase 2: the Phase 1 model deployed in the full stack (MC dropout + safety + arbiter)
  2.5  one uncertainty-gated DAgger round (u > 0.20), retrained from scratch, deployed again
  4    the Phase 2.5 model in empty, house and turtlebot3_world from seeded spawns
  5    the seed's five ablation configurations in turtlebot3_world
  6    system figures, with one wall-clock run for the scan-to-command latency
  Q1   uncertainty-gated vs uniform vs classic DAgger at the same label budget
  Q2   MC dropout vs a deep ensemble of 5 networks as the uncertainty source (offline)
  Q3   thresholds learned from data vs the seed's fixed 0.10 / 0.15

    OUT/report.md, OUT/*.png, OUT/metrics.json    the report
    OUT/runs/NAME/run.mcap                       every run (logs and summary.json beside it; run.rrd with --rrd)
    OUT/models/*.pt, OUT/phase1/, OUT/phase2.5/, OUT/q1/   models, collections, DAgger records
    OUT/logs/*.log                               the output of every step (the console shows progress)

Every run is lockstep (same seeds, same numbers) except the one wall-clock run of step 6.
--quick shortens every duration and epoch count (minutes instead of most of an hour): its
numbers exercise the pipeline and mean little.

examples:
  wary reproduce --out reports/full
  wary reproduce --quick --out reports/quick
"""
from __future__ import annotations

import argparse
import contextlib
import json
import pickle
import shutil
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from common.bus import add_robot_arg
from wary.collect import spawn_plan
from wary.stack import StackConfig, one_run
from common.contract import U_HIGH, U_MEDIUM, WORLDS
from common.contract import DEFAULT_WORLD as TB3   # the seed's training world
from common.host import machine

DEPLOY_SEED = 500        # spawn plan and LiDAR noise of every evaluation run (collection uses 0..)
Q1_DEPLOY_SEED = 700
GATES = ("uncertainty", "uniform", "all")
STACK = ("sim", "policy", "safety", "arbiter", "expert", "recorder")
MC_SAMPLES = 20          # the seed's T
U_GATE = 0.20            # the seed's DAgger gate
THRESHOLD_QUANTILES = (0.90, 0.99)   # learned tau_m, tau_h: u quantiles on familiar states
ABLATIONS = (            # name, model, arbiter mode, policy without dropout
    ("BC", "phase1", "passthrough", True),
    ("BC + uncertainty", "phase1", "uncertainty", False),
    ("BC + safety", "phase1", "safety", True),
    ("full without DAgger", "phase1", "full", False),
    ("full with DAgger", "phase2.5", "full", False),
)


@dataclass(frozen=True)
class Plan:
    name: str = "full"
    p1_seconds: float = 197.0     # the seed's 3 min 17 s, split over spawns
    p1_spawns: int = 4            # the memoryless expert loops: several short runs see more
    epochs: int = 100             # the seed's recipe
    deploy_s: float = 90.0
    deploy_spawns: int = 3
    dagger_s: float = 197.0
    env_spawns: int = 5
    wall_s: float = 30.0
    ensemble: int = 5
    q1_seeds: int = 3
    q1_rounds: int = 3
    q1_epochs: int = 30           # under a third of the recipe: 27 trainings must fit the hour
    q1_round_s: float = 60.0
    q1_budget: int = 100          # labels per round, every gate
    q3_spawns: int = 3


QUICK = Plan(name="quick", p1_seconds=40.0, p1_spawns=2, epochs=3, deploy_s=12.0, deploy_spawns=1,
             dagger_s=20.0, env_spawns=2, wall_s=8.0, q1_seeds=1, q1_rounds=1, q1_epochs=3,
             q1_round_s=12.0, q1_budget=20, q3_spawns=1)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true",
                   help="every duration and epoch count shortened: the whole pipeline in minutes")
    p.add_argument("--out", default=None, help="report folder (default reports/full or reports/quick)")
    add_robot_arg(p)
    p.add_argument("--rrd", action="store_true",
                   help="also a rerun recording run.rrd beside each run.mcap (about 5 s and 1 MB a run)")
    p.add_argument("--report-only", action="store_true",
                   help="rewrite report.md and the figures of an existing --out from its metrics.json and "
                        "series.pickle, without running anything (after a change to wary/report.py)")


# -- per-run figures from a recording ---------------------------------------------------

def series(mcap: Path) -> dict:
    """The time series of one run that the tables and figures need, as numpy arrays."""
    from common.recording import read_messages

    topics = ("policy", "cmd_vel", "odom", "risk", "expert", "collision")
    rows: dict[str, list] = {t: [] for t in topics}
    for rec in read_messages(mcap, keys=[f"nav/*/{t}" for t in topics]):
        topic, m = rec.key.rsplit("/", 1)[-1], rec.decode()
        if topic == "policy":
            rows[topic].append((m["seq"], m["stamp"], m["v"], m["w"], np.nan if m["u"] is None else m["u"],
                                m["infer_ms"]))
        elif topic == "cmd_vel":
            rows[topic].append((m["seq"], m["stamp"], m["v"], m["w"], m["alpha"], m["reason"] != "ok"))
        elif topic == "odom":
            rows[topic].append((m["stamp"], m["x"], m["y"], m["v"], m["clearance"]))
        elif topic == "risk":
            rows[topic].append((m["seq"], m["risk"]))
        elif topic == "expert":
            rows[topic].append((m["seq"], m["v"], m["w"]))
        else:
            rows[topic].append((m["stamp"], m["x"], m["y"]))
    width = {"policy": 6, "cmd_vel": 6, "odom": 5, "risk": 2, "expert": 3, "collision": 3}
    return {t: np.array(r, dtype=np.float64).reshape(-1, width[t]) for t, r in rows.items()}


def run_figures(s: dict, figures: dict) -> dict:
    """What the seed did not report, from a run's series, beside wary up's own summary."""
    from navsim.core import CLEARANCE_CAP

    clearance = s["odom"][:, 4]
    clearance = clearance[clearance < CLEARANCE_CAP]       # the cap means nothing in reach
    distance = figures.get("distance_m") or 0.0
    cmd = s["cmd_vel"]
    stops = int(np.sum(cmd[:, 4] == 0)) if len(cmd) else 0
    out = {"min_clearance_m": float(clearance.min()) if len(clearance) else None,
           "stops": stops, "stop_pct": 100 * stops / len(cmd) if len(cmd) else None,
           "stale_or_invalid": int(cmd[:, 5].sum()) if len(cmd) else 0,
           "collisions_per_km": figures["collisions"] / (distance / 1000) if distance > 0 else None}
    # The learner's command against the expert's label for the states the learner visited.
    pol, exp = s["policy"], s["expert"]
    if len(pol) and len(exp):
        common, ip, ie = np.intersect1d(pol[:, 0], exp[:, 0], return_indices=True)
        if len(common):
            out["policy_vs_expert_mse"] = float(np.mean((pol[ip, 2:4] - exp[ie, 1:3]) ** 2))
    return out


# -- offline uncertainty ------------------------------------------------------------------

def mc_predict(net, x: np.ndarray, seed: int, samples: int = MC_SAMPLES) -> tuple[np.ndarray, np.ndarray]:
    """MC-dropout mean command (N, 2) and u (N,) for preprocessed scans, as the policy computes them."""
    import torch

    from navpolicy.mc_dropout import mask_rng, mc_forward_batch

    outs = mc_forward_batch(net, torch.from_numpy(x), samples, mask_rng(seed)).numpy()
    sigma = outs.std(1)
    return outs.mean(1), np.hypot(sigma[:, 0], sigma[:, 1])


def ensemble_predict(nets, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    import torch

    from navpolicy.ensemble import ensemble_forward_batch

    outs = ensemble_forward_batch(nets, torch.from_numpy(x)).numpy()
    sigma = outs.std(1)
    return outs.mean(1), np.hypot(sigma[:, 0], sigma[:, 1])


def ranks(a: np.ndarray) -> np.ndarray:
    """Ranks from 1 with ties averaged (what Spearman and Mann-Whitney need)."""
    order = np.argsort(a, kind="stable")
    r = np.empty(len(a))
    r[order] = np.arange(1, len(a) + 1)
    values, inverse = np.unique(a, return_inverse=True)
    sums = np.bincount(inverse, weights=r)
    counts = np.bincount(inverse)
    return (sums / counts)[inverse]


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(ranks(a), ranks(b))[0, 1])


def auroc(score: np.ndarray, positive: np.ndarray) -> float:
    """P(score of a positive > score of a negative), ties half: the Mann-Whitney statistic."""
    r = ranks(score)
    n_pos, n_neg = int(positive.sum()), int((~positive).sum())
    return float((r[positive].sum() - n_pos * (n_pos + 1) / 2) / (n_pos * n_neg))


def risk_coverage(u: np.ndarray, sq_err: np.ndarray, points: int = 50) -> dict:
    """Mean squared error of the states kept when only the least uncertain fraction is kept."""
    order = np.argsort(u, kind="stable")
    cum = np.cumsum(sq_err[order]) / np.arange(1, len(u) + 1)
    coverage = np.linspace(1 / points, 1, points)
    idx = np.maximum(1, np.round(coverage * len(u)).astype(int)) - 1
    return {"coverage": coverage.tolist(), "risk": cum[idx].tolist(), "aurc": float(cum.mean())}


def latency_ms(fn, xs: np.ndarray) -> dict:
    """Per-scan wall time of fn on each scan alone, on one thread, as the policy service runs."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        for x in xs[:10]:
            fn(x[None])
        times = []
        for x in xs:
            t0 = time.perf_counter()
            fn(x[None])
            times.append((time.perf_counter() - t0) * 1e3)
    finally:
        torch.set_num_threads(threads)
    return {"p50": float(np.percentile(times, 50)), "p99": float(np.percentile(times, 99)), "scans": len(times)}


def mean_std(values) -> dict:
    v = np.array([x for x in values if x is not None], dtype=np.float64)
    if not len(v):
        return {"mean": None, "std": None, "n": 0}
    return {"mean": float(v.mean()), "std": float(v.std()), "n": int(len(v))}


# -- the study ----------------------------------------------------------------------------

class Study:
    def __init__(self, out: Path, plan: Plan, robot: str, rrd: bool = False):
        self.out, self.plan, self.robot, self.rrd = out, plan, robot, rrd
        self.console = sys.stdout
        self.t0 = time.monotonic()
        self.runs: dict[tuple, dict] = {}          # a configuration run twice is run once
        self.series: dict[str, dict] = {}          # run name -> series
        self.steps = 0
        import torch

        self.m: dict = {"plan": asdict(plan), "seeds": {
            "collection": "wary collect --seed 0: world spawn, then random_spawn(rng([0, k])), LiDAR seed k",
            "deploy": f"spawn_plan(world, n, {DEPLOY_SEED}); policy --seed = LiDAR seed",
            "dagger_phase2.5": "wary dagger --seed 0 (round 1 spawns seed 1000); training seed 0",
            "q1": f"wary dagger --seed s for s in 1..{plan.q1_seeds}; final deploys spawn_plan(tb3, 1, {Q1_DEPLOY_SEED} + s)",
            "ensemble": f"members trained with seeds 0..{plan.ensemble - 1} (member 0 is the Phase 1 model)",
            "mc_offline": "network.mask_rng(0) for every offline MC-dropout pass"},
            "machine": {**machine(), "torch": torch.__version__, "numpy": np.__version__}}

    # progress on the console, everything else into logs/
    def say(self, text: str) -> None:
        elapsed = time.monotonic() - self.t0
        print(f"[{int(elapsed // 60):02d}:{int(elapsed % 60):02d}] {text}", file=self.console, flush=True)

    @contextlib.contextmanager
    def quiet(self, name: str):
        self.steps += 1
        log_dir = self.out / "logs"
        log_dir.mkdir(parents=True, exist_ok=True)
        with open(log_dir / f"{self.steps:03d}-{name}.log", "w") as log, \
                contextlib.redirect_stdout(log), contextlib.redirect_stderr(log):
            yield

    def command(self, module_name: str, argv: list[str], name: str, clean: Path | None = None) -> None:
        """One of wary's own commands, in this process, its output into a log.

        A service of a stack can exit non-zero on its way down after a complete run (the
        recorder has died in Zenoh's teardown with "FATAL: exception not rethrown"), so a
        failed command is run once more from scratch (`clean` removed first); every run is
        lockstep and seeded, so the retry gives the same numbers. Retries are counted."""
        import importlib

        module = importlib.import_module(module_name)
        parser = argparse.ArgumentParser(prog=f"wary {module_name.rsplit('.', 1)[-1]}")
        module.add_arguments(parser)
        for attempt in (1, 2):
            with self.quiet(name):
                print("$ wary", module_name.rsplit(".", 1)[-1], " ".join(argv), flush=True)
                code = module.run(parser.parse_args(argv))
            if code == 0:
                return
            if attempt == 1:
                self.m.setdefault("retries", []).append(name)
                self.say(f"    {name} failed (status {code}); running it again from scratch")
                if clean is not None:
                    shutil.rmtree(clean, ignore_errors=True)
        raise RuntimeError(f"{module_name} {' '.join(argv)} failed twice (status {code}); see {self.out / 'logs'}")

    def deploy(self, name: str, world: str, model: Path, run: dict, duration: float, mode: str = "full",
               deterministic: bool = False, matrix: Path | None = None, lockstep: bool = True) -> dict:
        key = (world, str(model), mode, deterministic, str(matrix), run["spawn"], run["sim_seed"], duration, lockstep)
        if key in self.runs:
            return self.runs[key]
        options = {"policy": ("--deterministic",) if deterministic else ()}
        if matrix is not None:
            options["arbiter"] = ("--matrix", str(matrix))
        config = StackConfig(world=world, spawn=run["spawn"], seed=run["sim_seed"], duration=duration,
                             lockstep=lockstep, model=str(model), mode=mode, robot=self.robot, only=STACK,
                             options=options)
        folder = self.out / "runs" / name
        for attempt in (1, 2):     # once more after a failed stack, as command() does
            try:
                with self.quiet(name):
                    one_run(config, folder)
                break
            except RuntimeError:
                if attempt == 2:
                    raise
                self.m.setdefault("retries", []).append(name)
                self.say(f"    run {name} failed; running it again")
        if self.rrd:
            self.command("wary.replay", [str(folder / "run.mcap"), "--save", str(folder / "run.rrd")], f"{name}-rrd")
        figures = json.loads((folder / "summary.json").read_text())["figures"]
        s = series(folder / "run.mcap")
        self.series[name] = s
        record = {"name": name, "world": world, "model": model.name, "mode": mode, "deterministic": deterministic,
                  "matrix": str(matrix) if matrix else None, "spawn": run["spawn"], "sim_seed": run["sim_seed"],
                  "duration_s": duration, "lockstep": lockstep, "recording": str(folder.relative_to(self.out) / "run.mcap"),
                  "figures": {**figures, **run_figures(s, figures)}}
        self.runs[key] = record
        f = record["figures"]
        self.say(f"    run {name}: {f.get('distance_m', 0):.1f} m, {f['collisions']} collision(s), "
                 f"final speed {f.get('mean_final_speed', float('nan')):.3f} m/s, u mean {f.get('u_mean', float('nan')):.3f}")
        return record

    def deploys(self, prefix: str, world: str, model: Path, n: int, seed: int, duration: float, **kw) -> list[dict]:
        plan = spawn_plan(world, n, seed)
        return [self.deploy(f"{prefix}-{world}-{k}", world, model, run, duration, **kw) for k, run in enumerate(plan)]

    # -- the phases ---------------------------------------------------------------------
    def phase1(self) -> None:
        p = self.plan
        self.say(f"Phase 1: {p.p1_seconds:.0f} s of expert demonstrations ({p.p1_spawns} spawns), then training")
        data = self.out / "phase1" / "data"
        self.command("wary.collect", ["--world", TB3, "--duration", f"{p.p1_seconds / p.p1_spawns:g}",
                                      "--spawns", str(p.p1_spawns), "--seed", "0", "--out", str(data),
                                      "--robot", self.robot], "phase1-collect", clean=data)
        collect = json.loads((data / "collect.json").read_text())
        for k, r in enumerate(collect["runs"]):
            self.series[f"expert-{k}"] = series(Path(r["recording"]))
        self.say(f"    {collect['samples']} samples, collisions {[r['collisions'] for r in collect['runs']]}")
        model = self.out / "models" / "phase1.pt"
        self.command("wary.train", [str(data), "--out", str(model), "--name", "phase1", "--epochs", str(p.epochs),
                                    "--seed", "0", "--cache", str(self.out / "cache")], "phase1-train")
        card = self.card(model)
        self.say(f"    trained: test MSE {card['metrics']['test_mse']:.5f} in {card['training']['wall_s']:.1f} s")
        self.m["phase1"] = {"collect": collect, "model": str(model.relative_to(self.out)), "card": card_summary(card),
                            "demonstration_s": p.p1_seconds}

    def phase2(self) -> None:
        p = self.plan
        self.say(f"Phase 2: the Phase 1 model in the full stack, {p.deploy_spawns} x {p.deploy_s:.0f} s")
        runs = self.deploys("p2", TB3, self.out / "models" / "phase1.pt", p.deploy_spawns, DEPLOY_SEED, p.deploy_s)
        self.m["phase2"] = {"runs": runs, "table": aggregate(runs)}

    def phase25(self) -> None:
        p = self.plan
        self.say(f"Phase 2.5: one uncertainty-gated DAgger round (u > {U_GATE}, {p.dagger_s:.0f} s), retrain, redeploy")
        folder = self.out / "phase2.5"
        self.command("wary.dagger", ["--world", TB3, "--data", str(self.out / "phase1" / "data"),
                                     "--model", str(self.out / "models" / "phase1.pt"), "--rounds", "1",
                                     "--duration", f"{p.dagger_s:g}", "--gate", "uncertainty",
                                     "--u-threshold", str(U_GATE), "--budget", "1000", "--seed", "0",
                                     "--name", "phase2.5", "--epochs", str(p.epochs), "--out", str(folder),
                                     "--cache", str(self.out / "cache"), "--robot", self.robot,
                                     "--final", str(self.out / "models" / "phase2.5.pt")], "phase2.5-dagger",
                     clean=folder)
        rnd = json.loads((folder / "dagger.json").read_text())["rounds"][0]
        self.say(f"    {rnd['visited']} states visited, {rnd['u']['above_threshold'] if rnd['u'] else 0} with u > {U_GATE}, "
                 f"{rnd['labels']} labels; {rnd['aggregate_samples']} samples; test MSE {rnd['model']['metrics']['test_mse']:.5f}")
        card = self.card(self.out / "models" / "phase2.5.pt")
        runs = self.deploys("p25", TB3, self.out / "models" / "phase2.5.pt", p.deploy_spawns, DEPLOY_SEED, p.deploy_s)
        self.m["phase2.5"] = {"round": {k: v for k, v in rnd.items() if k != "runs"},
                              "dagger_run": rnd["runs"][0]["figures"], "card": card_summary(card),
                              "runs": runs, "table": aggregate(runs)}

    def multi_env(self) -> None:
        p = self.plan
        self.say(f"Phase 4: the Phase 2.5 model in {', '.join(WORLDS)}, {p.env_spawns} spawns x {p.deploy_s:.0f} s each")
        self.m["multi_env"] = {}
        for world in WORLDS:
            runs = self.deploys("p25", world, self.out / "models" / "phase2.5.pt", p.env_spawns, DEPLOY_SEED, p.deploy_s)
            self.m["multi_env"][world] = {"runs": runs, "table": aggregate(runs)}

    def ablation(self) -> None:
        p = self.plan
        self.say(f"Phase 5: the seed's five configurations, {p.deploy_spawns} x {p.deploy_s:.0f} s each")
        self.m["ablation"] = {}
        for name, model, mode, deterministic in ABLATIONS:
            prefix = {"phase1": "p2", "phase2.5": "p25"}[model] if mode == "full" else f"abl-{mode}"
            runs = self.deploys(prefix, TB3, self.out / "models" / f"{model}.pt", p.deploy_spawns, DEPLOY_SEED,
                                p.deploy_s, mode=mode, deterministic=deterministic)
            self.m["ablation"][name] = {"model": model, "mode": mode, "deterministic_policy": deterministic,
                                        "runs": [r["name"] for r in runs], "table": aggregate(runs)}

    def system(self) -> None:
        p = self.plan
        self.say(f"Phase 6: system figures; one {p.wall_s:.0f} s wall-clock run at 5 Hz for the latency")
        run = spawn_plan(TB3, 1, DEPLOY_SEED)[0]
        wall = self.deploy("wall-clock", TB3, self.out / "models" / "phase2.5.pt", run, p.wall_s, lockstep=False)
        s = self.series["wall-clock"]
        f = wall["figures"]
        deploys = list(self.runs.values())
        cards = {"phase1": self.m["phase1"]["card"], "phase2.5": self.m["phase2.5"]["card"]}
        self.m["system"] = {
            "wall_clock_run": wall,
            "update_rate_hz": f["ticks"] / f["sim_time_s"] if f.get("sim_time_s") else None,
            "mc_samples": MC_SAMPLES,
            "latency_p50_ms": f.get("latency_p50_ms"), "latency_p99_ms": f.get("latency_p99_ms"),
            "policy_infer_p50_ms": float(np.nanmedian(s["policy"][:, 5])) if len(s["policy"]) else None,
            "policy_infer_p99_ms": float(np.nanpercentile(s["policy"][:, 5], 99)) if len(s["policy"]) else None,
            "training_s": {k: c["wall_s"] for k, c in cards.items()},
            "deploy_runs": len(deploys),
            "test_sim_s": float(sum(r["figures"].get("sim_time_s", 0) for r in deploys)),
            "test_distance_m": float(sum(r["figures"].get("distance_m", 0) for r in deploys)),
            "collisions": int(sum(r["figures"]["collisions"] for r in deploys)),
            "min_clearance_m": min((r["figures"]["min_clearance_m"] for r in deploys
                                    if r["figures"]["min_clearance_m"] is not None), default=None),
        }

    # -- the open questions -------------------------------------------------------------
    def held_out(self, world: str):
        """Learner-visited states of the Phase 4 runs in `world`, labelled by the expert: no model trained on them."""
        from navpolicy import dataset

        paths = [self.out / r["recording"] for r in self.m["multi_env"][world]["runs"]]
        return dataset.load(paths, cache=self.out / "cache")

    def q1_dagger(self) -> None:
        from navpolicy.modelfile import load_model

        p = self.plan
        self.say(f"Q1: uncertainty vs uniform vs classic DAgger, {p.q1_budget} labels per round, "
                 f"{p.q1_rounds} round(s) x {p.q1_seeds} seed(s), {p.q1_epochs} epochs per training")
        test = self.held_out(TB3)
        phase1 = load_model(self.out / "models" / "phase1.pt").net
        base = {"test_mse": float(np.mean((mc_predict(phase1, test.x, 0)[0] - test.y) ** 2))}
        arms: dict = {}
        for gate in GATES:
            arms[gate] = []
            for s in range(1, p.q1_seeds + 1):
                folder = self.out / "q1" / f"{gate}-s{s}"
                # Classic DAgger labels every state it visits: at the same budget it drives
                # only budget / 5 Hz seconds per round. The uncertainty gate ranks by u
                # (threshold 0) so that it, too, spends the whole budget.
                duration = p.q1_budget / 5.0 if gate == "all" else p.q1_round_s
                self.say(f"  {gate} DAgger, seed {s}: {p.q1_rounds} round(s) of {duration:.0f} s")
                self.command("wary.dagger", [
                    "--world", TB3, "--data", str(self.out / "phase1" / "data"),
                    "--model", str(self.out / "models" / "phase1.pt"), "--rounds", str(p.q1_rounds),
                    "--duration", f"{duration:g}", "--gate", gate, "--u-threshold", "0",
                    "--budget", str(p.q1_budget), "--seed", str(s), "--name", f"{gate}-s{s}",
                    "--epochs", str(p.q1_epochs), "--out", str(folder), "--cache", str(self.out / "cache"),
                    "--robot", self.robot], f"q1-{gate}-s{s}", clean=folder)
                record = json.loads((folder / "dagger.json").read_text())
                curve = []
                for rnd in record["rounds"]:
                    net = load_model(rnd["model"]["path"]).net
                    pred, u = mc_predict(net, test.x, 0)
                    curve.append({"round": rnd["round"], "labels": rnd["labels"], "aggregate": rnd["aggregate_samples"],
                                  "held_out_mse": float(np.mean((pred - test.y) ** 2)), "held_out_u": float(u.mean()),
                                  "rollout_collisions": rnd["runs"][0]["figures"]["collisions"]})
                final = Path(record["rounds"][-1]["model"]["path"])
                run = spawn_plan(TB3, 1, Q1_DEPLOY_SEED + s)[0]
                dep = self.deploy(f"q1-{gate}-s{s}", TB3, final, run, p.deploy_s)
                arms[gate].append({"seed": s, "rounds": curve, "labels": sum(c["labels"] for c in curve),
                                   "deploy": dep["name"], "deploy_figures": dep["figures"]})
        table = {}
        for gate, rows in arms.items():
            table[gate] = {"held_out_mse": mean_std([r["rounds"][-1]["held_out_mse"] for r in rows]),
                           "held_out_u": mean_std([r["rounds"][-1]["held_out_u"] for r in rows]),
                           "labels": mean_std([r["labels"] for r in rows]),
                           "u_mean": mean_std([r["deploy_figures"].get("u_mean") for r in rows]),
                           "final_speed": mean_std([r["deploy_figures"].get("mean_final_speed") for r in rows]),
                           "collisions": int(sum(r["deploy_figures"]["collisions"] for r in rows)
                                             + sum(c["rollout_collisions"] for r in rows for c in r["rounds"]))}
        self.m["q1"] = {"held_out_states": len(test), "phase1": base, "arms": arms, "table": table}

    def q2_ensemble(self) -> None:
        from navpolicy import dataset
        from navpolicy.modelfile import load_model, save_model
        from navpolicy.training import TrainConfig, model_card, train

        p = self.plan
        self.say(f"Q2: MC dropout (T = {MC_SAMPLES}) vs a deep ensemble of {p.ensemble} (offline, in-process)")
        data = dataset.load([self.out / "phase1" / "data"], cache=self.out / "cache")
        nets = [load_model(self.out / "models" / "phase1.pt").net]
        walls = []
        for k in range(1, p.ensemble):
            path = self.out / "models" / f"ensemble-{k}.pt"
            with self.quiet(f"q2-train-{k}"):
                result = train(data, TrainConfig(epochs=p.epochs, seed=k))
                save_model(path, result.net, model_card(result, data, TrainConfig(epochs=p.epochs, seed=k),
                                                        f"ensemble-{k}", "wary reproduce (Q2)"),
                           result.novelty_reference)
            walls.append(result.wall_s)
            nets.append(result.net)
            self.say(f"    member {k}: test MSE {result.metrics['test_mse']:.5f} in {result.wall_s:.1f} s")
        tb3, house = self.held_out(TB3), self.held_out("house")
        x = np.concatenate([tb3.x, house.x])
        y = np.concatenate([tb3.y, house.y])
        is_house = np.r_[np.zeros(len(tb3), bool), np.ones(len(house), bool)]
        sources = {"mc_dropout": mc_predict(nets[0], x, 0), "ensemble": ensemble_predict(nets, x)}
        rng = np.random.default_rng(0)
        timing = x[rng.choice(len(x), size=min(200, len(x)), replace=False)]
        gen_fn = lambda xb: mc_predict(nets[0], xb, 0)   # noqa: E731
        lat = {"mc_dropout": latency_ms(gen_fn, timing), "ensemble": latency_ms(lambda xb: ensemble_predict(nets, xb), timing)}
        out = {"members": p.ensemble, "member_training_s": walls, "states": {TB3: len(tb3), "house": len(house)},
               "sources": {}}
        for name, (pred, u) in sources.items():
            sq = np.sum((pred - y) ** 2, axis=1)
            out["sources"][name] = {
                "latency_ms": lat[name],
                "spearman_u_error": spearman(u, np.sqrt(sq)),
                "spearman_u_error_tb3": spearman(u[~is_house], np.sqrt(sq[~is_house])),
                "auroc_house_vs_tb3": auroc(u, is_house),
                "u_mean": {TB3: float(u[~is_house].mean()), "house": float(u[is_house].mean())},
                "mse": {TB3: float(sq[~is_house].mean() / 2), "house": float(sq[is_house].mean() / 2)},
                "risk_coverage": risk_coverage(u, sq / 2),
                "oracle_aurc": risk_coverage(sq, sq / 2)["aurc"]}
            self.series[f"q2-{name}"] = {"u": u, "err": np.sqrt(sq), "house": is_house}
        self.m["q2"] = out

    def q3_thresholds(self) -> None:
        from navpolicy import dataset
        from navpolicy.modelfile import load_model
        from navpolicy.training import TrainConfig, held_out
        import torch

        p = self.plan
        lo, hi = THRESHOLD_QUANTILES
        self.say(f"Q3: thresholds learned as the {lo:.0%} / {hi:.0%} quantiles of u on held-out training-world states")
        model = load_model(self.out / "models" / "phase2.5.pt")
        data = dataset.load([self.out / "phase1" / "data", self.out / "phase2.5" / "round-1" / "labels.npz"],
                            cache=self.out / "cache")
        config = TrainConfig.from_options(model.card["training"])
        _, test_idx = held_out(data, config, torch.Generator().manual_seed(config.seed))
        u = mc_predict(model.net, data.x[test_idx.numpy()], 0)[1]
        tau_m, tau_h = (float(np.quantile(u, q)) for q in THRESHOLD_QUANTILES)
        if not tau_h > tau_m > 0:       # a degenerate u distribution (tiny --quick models)
            tau_m, tau_h = max(tau_m, 1e-4), max(tau_h, tau_m * 1.5, 2e-4)
        matrix = self.out / "q3-matrix.json"
        matrix.write_text(json.dumps({"uncertainty": {"medium": tau_m, "high": tau_h}}))
        house_u = mc_predict(model.net, self.held_out("house").x, 0)[1]
        tb3_u = mc_predict(model.net, self.held_out(TB3).x, 0)[1]
        worlds = {}
        for world in ("house", TB3):
            fixed = self.m["multi_env"][world]["runs"][:p.q3_spawns]
            learned = self.deploys("q3", world, self.out / "models" / "phase2.5.pt", p.q3_spawns, DEPLOY_SEED,
                                   p.deploy_s, matrix=matrix)
            worlds[world] = {"fixed": aggregate(fixed), "learned": aggregate(learned),
                             "learned_runs": [r["name"] for r in learned]}
        flag = lambda arr, t: float(100 * np.mean(arr >= t))   # noqa: E731
        self.m["q3"] = {"quantiles": list(THRESHOLD_QUANTILES), "tau_m": tau_m, "tau_h": tau_h,
                        "fixed": [U_MEDIUM, U_HIGH], "held_out_states": int(len(u)), "matrix_file": matrix.name,
                        "offline_high_pct": {"learned": {"house": flag(house_u, tau_h), TB3: flag(tb3_u, tau_h)},
                                             "fixed": {"house": flag(house_u, U_HIGH), TB3: flag(tb3_u, U_HIGH)}},
                        "worlds": worlds}
        self.series["q3"] = {"held_out_u": u, "house_u": house_u, "tb3_u": tb3_u}

    def card(self, path: Path) -> dict:
        from navpolicy.modelfile import load_model
        return load_model(path).card


def card_summary(card: dict) -> dict:
    return {"name": card["name"], "samples": card["data"]["samples"], "parameters": card["parameters"],
            "input": card["architecture"]["beams"], "output": card["architecture"]["outputs"],
            "metrics": card["metrics"], "wall_s": card["training"]["wall_s"], "epochs": card["training"]["epochs"],
            "threads": card["training"].get("threads", 1), "seed": card["training"]["seed"], "loss_curve": card["training"]["loss_curve"],
            "data_sha256": card["data"]["sha256"]}


AGGREGATED = ("u_mean", "u_std", "u_min", "u_high_pct", "mean_policy_speed", "mean_final_speed",
              "speed_reduction_pct", "mean_risk", "distance_m", "min_clearance_m", "stop_pct",
              "collisions_per_km", "policy_vs_expert_mse", "mean_speed")


def aggregate(runs: list[dict]) -> dict:
    """Each figure's mean and spread across runs (seeded spawns); sums where a sum means more."""
    t = {k: mean_std([r["figures"].get(k) for r in runs]) for k in AGGREGATED}
    t["collisions"] = int(sum(r["figures"]["collisions"] for r in runs))
    t["stops"] = int(sum(r["figures"]["stops"] for r in runs))
    t["distance_total_m"] = float(sum(r["figures"].get("distance_m", 0) for r in runs))
    t["collisions_per_km_total"] = (1000 * t["collisions"] / t["distance_total_m"]) if t["distance_total_m"] else None
    t["min_clearance_min_m"] = min((r["figures"]["min_clearance_m"] for r in runs
                                    if r["figures"]["min_clearance_m"] is not None), default=None)
    t["runs"] = len(runs)
    return t


def run(args: argparse.Namespace) -> int:
    from wary import report
    from wary.train import command_line

    plan = QUICK if args.quick else Plan()
    out = Path(args.out or f"reports/{plan.name}")
    if args.report_only:
        report.rewrite(out)
        print(f"wary reproduce: rewrote {out / 'report.md'}")
        return 0
    if out.exists():
        shutil.rmtree(out)     # a report is regenerated whole: no stale runs beside new ones
    out.mkdir(parents=True)
    study = Study(out, plan, args.robot, args.rrd)
    study.m["command"] = command_line()
    study.m["started"] = time.strftime("%Y-%m-%d %H:%M:%S")
    study.say(f"wary reproduce ({plan.name}) into {out}")
    steps = (study.phase1, study.phase2, study.phase25, study.multi_env, study.ablation, study.system,
             study.q1_dagger, study.q2_ensemble, study.q3_thresholds)
    try:
        for k, step in enumerate(steps, 1):
            t = time.monotonic()
            step()
            study.m.setdefault("step_wall_s", {})[step.__name__] = round(time.monotonic() - t, 1)
            study.say(f"  step {k}/{len(steps)} done in {time.monotonic() - t:.0f} s")
    except (RuntimeError, KeyboardInterrupt) as exc:
        print(f"wary reproduce: error: {exc}", file=sys.stderr)
        (out / "metrics.json").write_text(json.dumps(study.m, indent=1, default=float))
        return 1
    study.m["wall_s"] = round(time.monotonic() - study.t0, 1)
    study.say("writing the report and figures")
    # The series are kept so that the report can be rewritten without the hour of runs.
    with open(out / "series.pickle", "wb") as f:
        pickle.dump(study.series, f)
    report.write(out, study.m, study.series)
    study.say(f"done in {study.m['wall_s'] / 60:.1f} min: {out / 'report.md'}")
    return 0
