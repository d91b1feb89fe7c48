"""One repetition of the seed's study in one demonstrator regime, as the seed ran it.

  1    Phase 1: 197 s of demonstrations in turtlebot3_world (the regime's expert drives), trained
  2    Phase 2: the Phase 1 model in the full stack (MC dropout + safety + arbiter + shield)
  2.5  the seed's DAgger: the expert drives 197 s from the poses where the Phase 1 model's u was
       highest in Phase 2 (u > 0.20 first) and every state of those drives is labelled; the
       model is retrained from scratch on Phase 1's data and these, and deployed again
  4    the Phase 2.5 model in empty, house and turtlebot3_world
  5    the seed's five ablation configurations, and plain BC with the seed's arbiter (--shield off)

A repetition draws everything anew from its index: the demonstrations' spawns and LiDAR noise,
the training seed, the deployment spawns, the teleop-like person's slips. The two regimes of
one index share those seeds, so they differ only in the demonstrator. Everything goes under
OUT/REGIME/rep-K/; `repetition()` returns the numbers and the runs' series.
"""
from __future__ import annotations

import json
import pickle
from dataclasses import asdict, dataclass
from pathlib import Path

from common.contract import DEFAULT_WORLD as TB3  # the seed's training world
from common.contract import WORLDS
from wary.study.runner import logged, retried
from wary.study.seed import U_GATE
from wary.study.series import run_figures, series, uncertain_poses

REGIMES = ("scripted", "teleop-like")
STACK = ("sim", "policy", "safety", "arbiter", "expert", "recorder")
# Seeds of repetition K: every stream moves by K * SEED_STRIDE.
SEED_STRIDE = 100
DEPLOY_SEED = 500        # spawn plan and LiDAR noise of every evaluation run
DAGGER_SEED = 2000       # LiDAR noise (and the person's slips) of the targeted drives
POSE_CLEARANCE_M = 0.20  # a targeted drive starts this far from any obstacle at least
POSE_SPACING_M = 0.5     # and this far from the other starts, so the drives see different places
ABLATIONS = (            # name, model, arbiter mode, policy without dropout, shield
    ("BC", "phase1", "passthrough", True, True),
    ("BC + uncertainty", "phase1", "uncertainty", False, True),
    ("BC + safety", "phase1", "safety", True, True),
    ("full without DAgger", "phase1", "full", False, True),
    ("full with DAgger", "phase2.5", "full", False, True),
    ("BC, shield off", "phase1", "passthrough", True, False),
)
SEED_ABLATIONS = ABLATIONS[:5]   # the seed's Table 6


@dataclass(frozen=True)
class Plan:
    name: str = "full"
    repeats: int = 5
    p1_seconds: float = 197.0     # the seed's 3 min 17 s, split over spawns
    p1_spawns: int = 3            # the memoryless expert loops: several short runs see more
    # The seed's recipe is 100 epochs. Training is most of a repetition's cost on this loaded
    # 2-core machine, and the held-out MSE of a 100-epoch run is flat from epoch 30 on
    # (0.00425 at 30, 0.00426 at 100, a teleop-like Phase 1 run): 30 is the cut.
    epochs: int = 30
    deploy_s: float = 45.0        # the seed's were 60-90 s; start-up, not driving, is a run's cost
    # One spawn per configuration and repetition: a run costs its stack's start-up, and the
    # repetitions, not the spawns within one, are what the verdicts are drawn over.
    deploy_spawns: int = 1
    dagger_s: float = 197.0       # the seed's DAgger collection, 3 min 17 s
    dagger_starts: int = 3        # drives of dagger_s / dagger_starts from as many uncertain poses
    env_spawns: int = 1
    wall_s: float = 20.0
    shipped_spawns: int = 1
    workers: int = 2              # the pool's default on this 2-core machine (docs/campaigns.md)


QUICK = Plan(name="quick", repeats=2, p1_seconds=30.0, p1_spawns=2, epochs=3, deploy_s=10.0, deploy_spawns=1,
             dagger_s=16.0, dagger_starts=2, env_spawns=1, wall_s=6.0, shipped_spawns=1)


def rep_seeds(index: int) -> dict:
    base = SEED_STRIDE * index
    return {"collection": base, "training": index, "deploy": DEPLOY_SEED + base, "dagger": DAGGER_SEED + base}


class Repetition:
    def __init__(self, out: Path, plan: Plan, regime: str, index: int, robot: str):
        self.out, self.plan, self.regime, self.index, self.robot = out, plan, regime, index, robot
        self.folder = out / regime / f"rep-{index}"
        self.seeds = rep_seeds(index)
        self.runs: dict[tuple, dict] = {}          # a configuration run twice is run once
        self.series: dict[str, dict] = {}
        self.retries: list[str] = []
        self.m: dict = {"regime": regime, "index": index, "seeds": self.seeds}

    def model(self, name: str) -> Path:
        return self.folder / "models" / f"{name}.pt"

    def train(self, name: str, inputs: list[Path], epochs: int, ensemble: int = 1) -> dict:
        from navpolicy.training import TrainConfig
        from wary.train import train_model

        config = TrainConfig(epochs=epochs, seed=self.seeds["training"], threads=1)
        self.model(name).parent.mkdir(parents=True, exist_ok=True)
        return train_model(inputs, self.model(name), config, name=f"{self.regime}-{self.index}-{name}",
                           cache=self.folder / "cache", progress=False, ensemble=ensemble)

    def collect(self, name: str, duration: float, plan: list[dict]) -> dict:
        from wary.collect import collect

        data = self.folder / name / "data"
        return retried(lambda: collect(TB3, duration, plan, data, self.robot, self.regime), data, name, self.retries)

    def deploy(self, name: str, world: str, model: Path, planned: dict, mode: str = "full",
               deterministic: bool = False, shield: bool = True, duration: float | None = None,
               lockstep: bool = True, uncertainty: str | None = "mc") -> dict:
        from wary.collect import expert_options
        from wary.stack import StackConfig, one_run

        duration = duration or self.plan.deploy_s
        key = (world, str(model), mode, deterministic, shield, planned["spawn"], planned["sim_seed"], duration,
               lockstep, uncertainty)
        if key in self.runs:
            return self.runs[key]
        options = {"policy": (("--uncertainty", uncertainty) if uncertainty else ())
                   + (("--deterministic",) if deterministic else ()),
                   **({"arbiter": ("--shield", "off")} if not shield else {}),
                   **expert_options(self.regime, planned["sim_seed"])}
        config = StackConfig(world=world, spawn=planned["spawn"], seed=planned["sim_seed"], duration=duration,
                             lockstep=lockstep, model=str(model), mode=mode, robot=self.robot, only=STACK,
                             options=options)
        folder = self.folder / "runs" / name
        retried(lambda: one_run(config, folder), folder, name, self.retries)
        figures = json.loads((folder / "summary.json").read_text())["figures"]
        s = series(folder / "run.mcap")
        self.series[name] = s
        record = {"name": name, "world": world, "model": model.stem, "mode": mode, "deterministic": deterministic,
                  "shield": shield, "uncertainty": uncertainty, "spawn": planned["spawn"],
                  "sim_seed": planned["sim_seed"], "duration_s": duration, "lockstep": lockstep,
                  "recording": str((folder / "run.mcap").relative_to(self.out)),
                  "figures": {**figures, **run_figures(s, figures)}}
        self.runs[key] = record
        f = record["figures"]
        print(f"run {name}: {f.get('distance_m', 0):.1f} m, {f['collisions']} collision(s), final speed "
              f"{f.get('mean_final_speed', float('nan')):.3f} m/s, u mean {f.get('u_mean', float('nan')):.3f}", flush=True)
        return record

    def deploys(self, prefix: str, world: str, model: str, n: int, **kw) -> list[dict]:
        from wary.collect import spawn_plan

        plan = spawn_plan(world, n, self.seeds["deploy"])
        return [self.deploy(f"{prefix}-{world}-{k}", world, self.model(model), run, **kw) for k, run in enumerate(plan)]

    # -- the phases ---------------------------------------------------------------------
    def phase1(self) -> None:
        from wary.collect import spawn_plan

        p = self.plan
        plan = spawn_plan(TB3, p.p1_spawns, self.seeds["collection"])
        collect = self.collect("phase1", p.p1_seconds / p.p1_spawns, plan)
        for k, r in enumerate(collect["runs"]):
            self.series[f"expert-{k}"] = series(Path(r["recording"]))
        card = self.train("phase1", [self.folder / "phase1" / "data"], p.epochs)
        self.m["phase1"] = {"collect": collect, "card": card_summary(card), "demonstration_s": p.p1_seconds,
                            "collisions": sum(r["collisions"] or 0 for r in collect["runs"])}

    def phase2(self) -> None:
        runs = self.deploys("p2", TB3, "phase1", self.plan.deploy_spawns)
        self.m["phase2"] = {"runs": runs, "table": aggregate(runs)}

    def phase25(self) -> None:
        p = self.plan
        starts = uncertain_poses([{**r, "series": self.series[r["name"]]} for r in self.m["phase2"]["runs"]],
                                 p.dagger_starts, U_GATE, POSE_CLEARANCE_M, POSE_SPACING_M)
        if not starts:
            raise RuntimeError("Phase 2 left no pose to start the targeted collection from")
        plan = [{"spawn": s["spawn"], "sim_seed": self.seeds["dagger"] + k} for k, s in enumerate(starts)]
        collect = self.collect("phase2.5", p.dagger_s / len(plan), plan)
        card = self.train("phase2.5", [self.folder / "phase1" / "data", self.folder / "phase2.5" / "data"], p.epochs)
        runs = self.deploys("p25", TB3, "phase2.5", p.deploy_spawns)
        self.m["phase2.5"] = {"starts": starts, "collect": collect, "labels": collect["samples"],
                              "collisions": sum(r["collisions"] or 0 for r in collect["runs"]),
                              "card": card_summary(card), "runs": runs, "table": aggregate(runs)}

    def multi_env(self) -> None:
        self.m["multi_env"] = {}
        for world in WORLDS:
            runs = self.deploys("p25", world, "phase2.5", self.plan.env_spawns)
            self.m["multi_env"][world] = {"runs": runs, "table": aggregate(runs)}

    def ablation(self) -> None:
        self.m["ablation"] = {}
        for name, model, mode, deterministic, shield in ABLATIONS:
            prefix = ({"phase1": "p2", "phase2.5": "p25"}[model] if mode == "full" else f"abl-{mode}") \
                + ("" if shield else "-noshield")
            runs = self.deploys(prefix, TB3, model, self.plan.deploy_spawns, mode=mode, deterministic=deterministic,
                                shield=shield)
            self.m["ablation"][name] = {"model": model, "mode": mode, "deterministic_policy": deterministic,
                                        "shield": shield, "runs": [r["name"] for r in runs], "table": aggregate(runs)}


def card_summary(card: dict) -> dict:
    return {"name": card["name"], "samples": card["data"]["samples"], "parameters": card["parameters"],
            "input": card["architecture"]["beams"], "output": card["architecture"]["outputs"],
            "metrics": card["metrics"], "wall_s": card["training"]["wall_s"], "epochs": card["training"]["epochs"],
            "threads": card["training"].get("threads", 1), "seed": card["training"]["seed"],
            "loss_curve": card["training"]["loss_curve"], "data_sha256": card["data"]["sha256"]}


AGGREGATED = ("u_mean", "u_std", "u_min", "u_high_pct", "mean_policy_speed", "mean_final_speed",
              "speed_reduction_pct", "mean_risk", "distance_m", "min_clearance_m", "stop_pct",
              "collisions_per_km", "policy_vs_expert_mse", "mean_speed", "shield_pct", "shield_speed_given_up_pct")


def aggregate(runs: list[dict]) -> dict:
    """Each figure's mean over a repetition's runs (its seeded spawns); sums where a sum means more."""
    from wary.study.statistics import mean_std

    t = {k: mean_std([r["figures"].get(k) for r in runs]) for k in AGGREGATED}
    t["collisions"] = int(sum(r["figures"]["collisions"] for r in runs))
    t["stops"] = int(sum(r["figures"]["stops"] for r in runs))
    t["distance_total_m"] = float(sum(r["figures"].get("distance_m", 0) for r in runs))
    t["min_clearance_min_m"] = min((r["figures"]["min_clearance_m"] for r in runs
                                    if r["figures"]["min_clearance_m"] is not None), default=None)
    t["sim_s"] = float(sum(r["figures"].get("sim_time_s", 0) for r in runs))
    t["runs"] = len(runs)
    return t


# A repetition's steps, in order; each finished one is a line of STEPS_FILE in its folder
# (how `wary reproduce` shows the study's progress while the repetitions run in workers).
STEPS = ("phase1", "phase2", "phase2.5", "multi_env", "ablation", "q1", "q2", "q3")
STEPS_FILE = "steps.txt"


def repetition(out: Path, plan: Plan, regime: str, index: int, robot: str) -> tuple[dict, dict]:
    """One repetition, start to end: its numbers and its runs' series (keys REGIME/K/RUN)."""
    import time

    from wary.study import questions

    rep = Repetition(out, plan, regime, index, robot)
    rep.folder.mkdir(parents=True, exist_ok=True)
    finished = rep.folder / STEPS_FILE
    finished.write_text("")       # a retried repetition starts again from its first step
    walls = {}
    actions = {"phase1": rep.phase1, "phase2": rep.phase2, "phase2.5": rep.phase25, "multi_env": rep.multi_env,
               "ablation": rep.ablation, "q1": lambda: questions.q1_labels(rep),
               "q2": lambda: questions.q2_sources(rep), "q3": lambda: questions.q3_thresholds(rep)}
    with logged(rep.folder / "log.txt"):
        for name in STEPS:
            t0 = time.monotonic()
            print(f"== {regime} rep {index}: {name}", flush=True)
            actions[name]()
            walls[name] = round(time.monotonic() - t0, 1)
            with open(finished, "a") as f:
                f.write(name + "\n")
    rep.m.update(runs=list(rep.runs.values()), step_wall_s=walls, retries=rep.retries, plan=asdict(rep.plan))
    return rep.m, {f"{regime}/{index}/{k}": v for k, v in rep.series.items()}


# The study's pool task: `RepetitionTask` is a task of the campaign pool (wary/campaign/pool.py),
# a frozen dataclass whose `run` executes one repetition in a worker process. It writes under
# OUT/REGIME/rep-K/ itself (no pool folder: the paths it records must stay valid), keeps the
# runs' time series in series.pickle there (numpy, not JSON) and returns the repetition's
# numbers (JSON-able, as the pool's journal needs).
SERIES_FILE = "series.pickle"


@dataclass(frozen=True)
class RepetitionTask:
    name: str
    out: str
    plan: Plan
    regime: str
    index: int
    robot: str
    folder: None = None

    def run(self, folder: None) -> dict:
        metrics, series = repetition(Path(self.out), self.plan, self.regime, self.index, self.robot)
        with open(Path(self.out) / self.regime / f"rep-{self.index}" / SERIES_FILE, "wb") as f:
            pickle.dump(series, f)
        # The journal is JSON: numpy scalars become floats on the way.
        return json.loads(json.dumps(metrics, default=float))


def load_series(out: Path, regime: str, index: int) -> dict:
    with open(out / regime / f"rep-{index}" / SERIES_FILE, "rb") as f:
        return pickle.load(f)
