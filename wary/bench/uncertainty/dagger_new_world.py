"""Does u-gated DAgger in a world the model never saw make it confident and fast there?
(issue 26, done-when's second bullet; docs/uncertainty.md "DAgger in a new building").

    .venv/bin/python -m wary.bench.uncertainty.dagger_new_world --out runs/dagger_new_world \\
        --report docs/results/uncertainty/dagger_new_world.md

Demonstrations from the training world only (data/phase1: `wary collect --world
turtlebot3_world --duration 105 --spawns 4 --seed 0`, made when missing). Round 0 is the model
trained on them alone (models/seed-phase2.5.pt's network: its DAgger round kept no state, so it is
the Phase 1 model bit for bit; the data's sha256 is checked), with the reference network
carried the way `wary train` carries it, scales on its held-out split, so every model of the
study has scales fitted alike. Then, for each estimator (an arm), --rounds rounds of
`wary dagger --gate uncertainty --u-threshold 0.20` in a generated indoor world (worlds/,
seed --world-seed: none of the reference's corpus indoor_5-39), at most --budget labels a
round, the learner's policy running that estimator. Each arm's models are then driven from
--eval-spawns spawns DAgger never used (seeds EVAL_SEED...), with the same estimator: mean
speed (odometry), mean u, % of u above the matrix's high threshold, collisions, the on-policy
error |v - v_expert| + |w - w_expert|, and each term of u over its scale (from the policy
messages), so what keeps u up is named.

`--gate uniform` asks the seed's open question 1 here: as many labels as the u-gate would
keep, drawn uniformly at random from the same round's visited states (wary/dagger.py `gate`);
`--repetitions OUT...` tables several runs (seeds, worlds, gates) side by side.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from wary.compose import ROOT

EVAL_SEED = 5000          # DAgger's rounds use seeds 1000 K (wary/dagger.py ROUND_SEED_STRIDE)
PHASE1 = ["collect", "--world", "turtlebot3_world", "--duration", "105", "--spawns", "4", "--seed", "0"]


def wary(*argv: str) -> None:
    done = subprocess.run([sys.executable, "-m", "wary.cli", *argv], cwd=ROOT)
    if done.returncode != 0:
        raise SystemExit(f"wary {' '.join(argv)} failed ({done.returncode})")


def round_zero(phase1: Path, out: Path) -> Path:
    """models/seed-phase2.5.pt's network and calibration with the reference carried as `wary train`
    carries it (scales on the held-out split of the seed's recipe on data/phase1)."""
    from navpolicy import dataset
    from navpolicy.carry import carry, reference_source
    from navpolicy.modelcard import DEFAULT_MODEL
    from navpolicy.modelfile import load_model, save_model
    from navpolicy.training import TrainConfig

    shipped = load_model(DEFAULT_MODEL)
    data = dataset.load([str(phase1)], dataset.ExtractOptions())
    if data.sha256() != shipped.card["data"]["sha256"]:
        raise SystemExit(f"{phase1} is not the data models/seed-phase2.5.pt was trained on (sha256 differs)")
    config = TrainConfig(**{k: shipped.card["training"][k] for k in TrainConfig.__dataclass_fields__})
    source, _ = reference_source(DEFAULT_MODEL, shipped.net.config, shipped.net.prep, explicit=True)
    card = {k: v for k, v in shipped.card.items() if k != "reference"}
    card, judge = carry(source, SimpleNamespace(net=shipped.net, calibration=shipped.calibration), data, config,
                        {**card, "name": "r0-phase1"})
    path = out / "r0.pt"
    save_model(path, shipped.net, card, shipped.novelty.reference, (), judge)
    return path


def policy_terms(recording: Path, scales, calibration) -> dict:
    """Medians of each term of u over its scale, and the on-policy error, from a run's messages."""
    from common.recording import read_messages

    policy, expert = {}, {}
    for rec in read_messages(recording, ["nav/*/policy", "nav/*/expert"]):
        msg = rec.decode()
        (policy if rec.key.endswith("/policy") else expert)[msg["seq"]] = msg
    rows = [(p, expert[s]) for s, p in policy.items() if s in expert]
    error = [abs(p["v"] - e["v"]) + abs(p["w"] - e["w"]) for p, e in rows]
    out = {"error_mean": float(np.mean(error)) if error else None}
    msgs = list(policy.values())

    def median(values):
        values = [v for v in values if v is not None]
        return float(np.median(values)) if values else None

    out["mc_over_q"] = median([m["u_mc"] / calibration.mc_at_quantile for m in msgs if "u_mc" in m])
    out["novelty_over_q_card"] = median([m["novelty"] / calibration.novelty_at_quantile for m in msgs if "novelty" in m])
    out["sensor"] = median([m.get("sensor") for m in msgs])
    if scales is not None and any("reference_gap" in m for m in msgs):
        out["gap_over_q"] = median([m["reference_gap"] / scales.gap_at_quantile for m in msgs if "reference_gap" in m])
        out["mc_over_q"] = median([m["u_mc"] / scales.mc_at_quantile for m in msgs if "u_mc" in m])
        nov = np.array([m["novelty"] / scales.novelty_at_quantile for m in msgs if "novelty" in m])
        out["novelty_over_q"] = float(np.median(nov))
        out["step_full_pct"] = float(100 * np.mean(nov >= scales.config.step_start + scales.config.step_width))
    return out


def evaluate(model: Path, estimator: str, world: str, spawns: int, duration: float, folder: Path) -> dict:
    from common.contract import DEFAULT_ROBOT
    from navpolicy.modelfile import load_model
    from wary.collect import spawn_plan
    from wary.dagger import learner_run
    from wary.stack import one_run

    m = load_model(model)
    runs = []
    for j, planned in enumerate(spawn_plan(world, spawns + 1, EVAL_SEED, None)[1:]):   # not the world's own spawn
        result = one_run(learner_run(world, duration, planned, str(model), DEFAULT_ROBOT,
                                     {"policy": ("--uncertainty", estimator)}), folder / f"eval-{j:02d}")
        if not result.ok:
            raise SystemExit(f"evaluation run {folder / f'eval-{j:02d}'} failed: {result.failure}")
        f = result.figures
        runs.append({"spawn": planned["spawn"], "mean_speed": f.get("mean_speed"), "u_mean": f.get("u_mean"),
                     "u_high_pct": f.get("u_high_pct"), "collisions": f["collisions"],
                     "distance_m": f.get("distance_m"),
                     **policy_terms(result.recording, m.reference_scales, m.calibration)})
        print(f"  {model.name} {estimator} eval {j}: speed {f.get('mean_speed'):.3f} m/s u {f.get('u_mean'):.3f} "
              f"collisions {f['collisions']}", flush=True)
    keys = [k for k in runs[0] if k != "spawn"]
    mean = {k: (float(np.mean([r[k] for r in runs if r[k] is not None])) if any(r[k] is not None for r in runs)
                else None) for k in keys}
    mean["collisions"] = int(sum(r["collisions"] for r in runs))
    return {"model": str(model), "runs": runs, "mean": mean}


def machine() -> str:
    name = next((line.split(":", 1)[1].strip() for line in subprocess.run(
        ["lscpu"], capture_output=True, text=True).stdout.splitlines() if line.startswith("Model name")), "?")
    return f"{name}, {os.cpu_count()} CPUs, {platform.system()}"


def load_avg() -> str:
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


def run(args) -> dict:
    from worlds.generate import write_world

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    world = str(write_world(args.world_seed, out / f"indoor_{args.world_seed}.xml"))
    phase1 = ROOT / "data" / "phase1"
    if not phase1.is_dir():
        wary(*PHASE1, "--out", str(phase1))
    r0 = out / "r0.pt" if (out / "r0.pt").exists() else round_zero(phase1, out)
    results = {"world": f"indoor_{args.world_seed}", "args": vars(args), "machine": machine(),
               "load_start": load_avg(), "arms": {}}
    t0 = time.time()
    for estimator in args.arms.split(","):
        folder = out / estimator
        done = folder / "dagger.json"
        if not done.exists() or json.loads(done.read_text())["interrupted"]:   # an interrupted one writes it too
            wary("dagger", "--world", world, "--data", str(phase1), "--model", str(r0), "--rounds", str(args.rounds),
                 "--budget", str(args.budget), "--spawns", str(args.spawns), "--duration", str(args.duration),
                 "--gate", args.gate, "--u-threshold", "0.20", "--uncertainty", estimator, "--seed", str(args.seed),
                 "--epochs", str(args.epochs), "--threads", str(args.threads), "--name", f"new-world-{estimator}", "--out", str(folder))
        record = json.loads((folder / "dagger.json").read_text())
        models = [r0] + [Path(r["model"]["path"]) for r in record["rounds"]]
        arm = {"rounds": [{k: r[k] for k in ("round", "visited", "labels", "aggregate_samples", "u")}
                          | {"collisions": [x["figures"].get("collisions") for x in r["runs"]],
                             "test_mse": r["model"]["metrics"]["test_mse"]} for r in record["rounds"]],
               "eval": {}}
        for k, model in enumerate(models):
            if k in (0, len(models) - 1) or args.every_round:
                arm["eval"][f"round {k}"] = evaluate(model, estimator, world, args.eval_spawns, args.eval_duration,
                                                     folder / f"eval-r{k}")
        results["arms"][estimator] = arm
        (out / "results.json").write_text(json.dumps(results, indent=1))
    results["wall_s"] = round(time.time() - t0, 1)
    results["load_end"] = load_avg()
    (out / "results.json").write_text(json.dumps(results, indent=1))
    return results


def fmt(x, spec="{:.3f}"):
    return "—" if x is None else spec.format(x)


def report(results: dict, command: str) -> str:
    a = results["args"]
    lines = [
        "# DAgger in a world the model never saw (issue 26)", "",
        f"Generated by `{command}` ({results['machine']}; {results['load_start']} at the start, "
        f"{results.get('load_end', '?')} at the end; {results.get('wall_s', '?')} s)"
        + "".join(f"; arm(s) {', '.join(m['arms'])} from `--out {m['out']}` run beside it ({m['load_start']} at "
                  f"the start, {m['load_end']} at the end; {m['wall_s']} s)" for m in results.get("merged", []))
        + ".", "",
        f"World `{results['world']}` (worlds/generate.py, seed {a['world_seed']}: not in the reference's corpus "
        f"indoor_5-39). Demonstrations: turtlebot3_world only (data/phase1). Round 0: the model trained on them "
        f"alone (models/seed-phase2.5.pt's network, the reference carried with held-out-split scales). Then "
        f"{a['rounds']} rounds of `wary dagger --gate {a.get('gate', 'uncertainty')} --u-threshold 0.20 "
        f"--budget {a['budget']} --seed {a.get('seed', 0)}` in "
        f"the new world ({a['spawns']} runs x {a['duration']:g} s a round, {a['epochs']} epochs on {a['threads']} "
        f"thread(s)), the learner's "
        f"policy running the arm's estimator. Evaluation: {a['eval_spawns']} spawns DAgger never used (seeds "
        f"{EVAL_SEED}+), {a['eval_duration']:g} s each, the full stack in lockstep with the same estimator.", "",
        "| estimator | model | mean speed m/s | mean u | % u > 0.15 | collisions | on-policy error | "
        "gap/q | MC/q | novelty/q | step full % |",
        "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, arm in results["arms"].items():
        for label, ev in arm["eval"].items():
            m = ev["mean"]
            lines.append(f"| {name} | {label} | {fmt(m['mean_speed'])} | {fmt(m['u_mean'])} | "
                         f"{fmt(m['u_high_pct'], '{:.0f}')} | {m['collisions']} | {fmt(m['error_mean'])} | "
                         f"{fmt(m.get('gap_over_q'), '{:.2f}')} | {fmt(m.get('mc_over_q'), '{:.2f}')} | "
                         f"{fmt(m.get('novelty_over_q', m.get('novelty_over_q_card')), '{:.2f}')} | "
                         f"{fmt(m.get('step_full_pct'), '{:.0f}')} |")
    lines += ["", "Terms: medians over the policy messages of each run, then the mean over runs; each over its "
              "scale in the model's card (`reference`: its reference section's; `combined`: the uncertainty "
              "section's). `step full %`: messages whose novelty is past the step's top (1.2 quantiles).", "",
              "| estimator | after | speed ratio | u change |", "|---|---|---|---|"]
    for name, arm in results["arms"].items():
        evs = list(arm["eval"].values())
        first, last = evs[0]["mean"], evs[-1]["mean"]
        lines.append(f"| {name} | {list(arm['eval'])[-1]} | x{last['mean_speed'] / first['mean_speed']:.2f} | "
                     f"{100 * (last['u_mean'] / first['u_mean'] - 1):+.0f}% |")
    lines += ["", "DAgger's rounds:", "", "| estimator | round | visited | labels | u median | u p90 | "
              "collisions | test MSE |", "|---|---|---|---|---|---|---|---|"]
    for name, arm in results["arms"].items():
        for r in arm["rounds"]:
            u = r["u"] or {}
            lines.append(f"| {name} | {r['round']} | {r['visited']} | {r['labels']} | {fmt(u.get('median'))} | "
                         f"{fmt(u.get('p90'))} | {r['collisions']} | {r['test_mse']:.5f} |")
    return "\n".join(lines) + "\n"


def repetitions(folders: list[str], estimator: str = "reference") -> str:
    """One row a repetition (an --out folder's results.json) and their means with Student-t 95%
    intervals (wary/study/statistics.py); where a world and --seed ran under both gates, the
    paired difference u-gated - uniform of each figure and a verdict on the seed's open question
    1 (labels chosen by u beat as many drawn uniformly)."""
    from wary.study.statistics import mean_ci

    def ci(c, spec="{:.2f}"):
        return f"{spec.format(c['mean'])} [{spec.format(c['lo'])}, {spec.format(c['hi'])}]" if c["lo"] is not None \
            else spec.format(c["mean"])
    lines = [f"# DAgger in a world the model never saw: {len(folders)} repetitions (issue 26)", "",
             "Each row: `python -m wary.bench.uncertainty.dagger_new_world --out OUT --world-seed W --seed S "
             "--gate G --arms reference` (its defaults otherwise: 2 rounds of 8 runs x 30 s, at most 600 labels a "
             "round, 3 evaluation spawns DAgger never used, 90 s each); this table: `python -m "
             "wary.bench.uncertainty.dagger_new_world --repetitions OUT...`. Round 0 is the same model in every "
             "row of a world.", "",
             "| world | --seed | --gate | machine, load average 1 / 5 min at the start, 5 min at the end | speed "
             "round 0 -> 2 m/s | speed ratio | mean u round 0 -> 2 | u change | on-policy error | collisions | "
             "novelty/q after | step full % after | u > 0.15 after |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    rows, collisions = {}, 0
    for folder in folders:
        r = json.loads((Path(folder) / "results.json").read_text())
        evs = list(r["arms"][estimator]["eval"].values())
        first, last = evs[0]["mean"], evs[-1]["mean"]
        gate, seed = r["args"].get("gate", "uncertainty"), r["args"].get("seed", 0)
        figures = {"ratio": last["mean_speed"] / first["mean_speed"],
                   "change": 100 * (last["u_mean"] / first["u_mean"] - 1), "error": last["error_mean"]}
        rows[(r["world"], gate, seed)] = figures
        collisions += first["collisions"] + last["collisions"]
        load = r["load_start"].replace("load average ", "").split(", ")
        lines.append(f"| {r['world']} | {seed} | {gate} | {r['machine'].split(',')[0]}, {load[0]} / {load[1]}, "
                     f"{r.get('load_end', '?, ?').replace('load average ', '').split(', ')[1]} | "
                     f"{first['mean_speed']:.3f} -> {last['mean_speed']:.3f} | x{figures['ratio']:.2f} | "
                     f"{first['u_mean']:.3f} -> {last['u_mean']:.3f} | {figures['change']:+.0f}% | "
                     f"{fmt(first['error_mean'])} -> {fmt(last['error_mean'])} | "
                     f"{first['collisions']} / {last['collisions']} | {fmt(last.get('novelty_over_q'), '{:.2f}')} | "
                     f"{fmt(last.get('step_full_pct'), '{:.0f}')} | {fmt(last.get('u_high_pct'), '{:.0f}')} |")
    lines += ["", f"Collisions (round 0 and round 2, every evaluation run): {collisions}. Means over repetitions "
              "with 95% intervals:", "", "| world, gate | repetitions | speed ratio | x2 or more | u change % | "
              "on-policy error after |", "|---|---|---|---|---|---|"]
    groups = {}
    for (world, gate, _), f in rows.items():
        groups.setdefault(f"{world}, {gate}", []).append(f)
    for each in ("uncertainty", "uniform"):
        groups[f"all worlds, {each}"] = [f for (_, gate, _), f in rows.items() if gate == each]
    for name, fs in groups.items():
        if fs:
            lines.append(f"| {name} | {len(fs)} | x{ci(mean_ci([f['ratio'] for f in fs]))} | "
                         f"{sum(f['ratio'] >= 2 for f in fs)} of {len(fs)} | {ci(mean_ci([f['change'] for f in fs]), '{:+.0f}')} | "
                         f"{ci(mean_ci([f['error'] for f in fs]), '{:.3f}')} |")
    return "\n".join(lines + targeted_against_uniform(rows, ci)) + "\n"


def targeted_against_uniform(rows: dict, ci) -> list[str]:
    """The paired comparison of repetitions() where a world and --seed ran under both gates."""
    from wary.study.statistics import direction_verdict, paired

    pairs = [(k, rows[(k[0], "uniform", k[2])]) for k in rows if k[1] == "uncertainty" and (k[0], "uniform", k[2]) in rows]
    if not pairs:
        return []
    lines = ["", f"The seed's open question 1 at equal labels: u-gated - uniform, paired by world and --seed "
             f"({len(pairs)} pairs):", "", "| claim | paired difference, 95% interval | verdict |", "|---|---|---|"]
    for key, label, sign in (("ratio", "labels chosen by u make the robot faster (speed ratio)", +1),
                             ("change", "labels chosen by u lower u more (u change, points)", -1),
                             ("error", "labels chosen by u leave a smaller on-policy error", -1)):
        # paired() gives uniform - targeted; the table says targeted - uniform.
        d = paired([rows[k][key] for k, _ in pairs], [uniform[key] for _, uniform in pairs])
        d = {**d, "mean": -d["mean"], "lo": None if d["hi"] is None else -d["hi"],
             "hi": None if d["lo"] is None else -d["lo"]}
        lines.append(f"| {label} | {ci(d, '{:+.3f}')} | **{direction_verdict(d, sign)}** |")
    return lines


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="runs/dagger_new_world", help="folder of the runs and models")
    p.add_argument("--report", help="write the markdown report here")
    p.add_argument("--world-seed", type=int, default=101)
    p.add_argument("--arms", default="reference,combined", help="estimators, comma-separated")
    p.add_argument("--rounds", type=int, default=2)
    p.add_argument("--budget", type=int, default=600)
    # 8 runs of 30 s a round: the same ~1,200 visited states as 2 of 120 s, from four times as
    # many places (a learner that crawls labels only the neighbourhood of its spawns).
    p.add_argument("--spawns", type=int, default=8, help="runs a round, from seeded spawns (default 8)")
    p.add_argument("--duration", type=float, default=30.0, help="simulated seconds a run (default 30)")
    p.add_argument("--seed", type=int, default=0,
                   help="wary dagger's --seed: its rounds' spawns and sims (a repetition of the same setting)")
    p.add_argument("--gate", choices=("uncertainty", "uniform"), default="uncertainty",
                   help="wary dagger's --gate: labels where u > 0.20 (the seed's), or as many drawn uniformly")
    p.add_argument("--epochs", type=int, default=100)
    p.add_argument("--threads", type=int, default=1,
                   help="torch threads of the rounds' training (1: on a busy 2-core host two threads ran 8x slower)")
    p.add_argument("--eval-spawns", type=int, default=3)
    p.add_argument("--eval-duration", type=float, default=90.0)
    p.add_argument("--every-round", action="store_true", help="evaluate round 1 too")
    p.add_argument("--report-only", action="store_true", help="rewrite the report from OUT/results.json")
    p.add_argument("--merge", nargs="*", default=[], metavar="OUT",
                   help="with --report-only: add the arms of these --out folders' results.json (arms run as "
                        "separate invocations side by side)")
    p.add_argument("--repetitions", nargs="+", metavar="OUT",
                   help="instead of running: one table of these --out folders' results (repetitions: seeds, worlds)")
    args = p.parse_args(argv)
    if args.repetitions:
        text = repetitions(args.repetitions)
        print(text)
        if args.report:
            Path(args.report).write_text(text)
        return 0
    results = json.loads((Path(args.out) / "results.json").read_text()) if args.report_only else run(args)
    for other in args.merge:
        more = json.loads((Path(other) / "results.json").read_text())
        added = {k: v for k, v in more["arms"].items() if k not in results["arms"]}
        results["arms"].update(added)
        results["merged"] = results.get("merged", []) + [{"out": other, "arms": list(added),
                                                           "load_start": more["load_start"],
                                                           "load_end": more.get("load_end"),
                                                           "wall_s": more.get("wall_s")}]
    text = report(results, "python -m wary.bench.uncertainty.dagger_new_world " + " ".join(
        a for a in (argv if argv is not None else sys.argv[1:])))
    print(text)
    if args.report:
        Path(args.report).write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
