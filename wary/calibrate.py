"""wary calibrate: does u know when the policy doesn't? Every estimator on fixed state sets.

The state sets are seeded and expert-labelled (wary/states.py: the scripted expert drives,
every scan gets its label), so every state has a true command and the policy's error
|policy - expert| (v and w summed) is known:

  train      the training runs' own states: the expert driving again from the spawns and
             LiDAR seeds of the shipped model's collection (`wary collect --seed 0 --spawns 4`)
  id         the training world (turtlebot3_world) from spawns the training runs never used:
             whole runs held out of training, the near shift that `train` is compared with
  clockwise  the training world from id's spawns, the expert mirrored (wary/states.py) so it
             goes round the other way: the issue's "clockwise circuit" near shift
  house      an unfamiliar house
  empty      an empty floor (no return at all: a state no demonstration contains)
  indoor_N   procedural indoor worlds (worlds/generate.py)
  noise5     the id scans with the LiDAR's range noise five times larger
  dropped    the id scans with a quarter of the beams NaN (no reading)
  occluded   the id scans with a 60 degree sector reading 0.25 m (something on the sensor)
  stuck      the id scans with a 90 degree sector frozen at its first beam's value

Per estimator (navpolicy/uncertainty.py: mc, novelty, combined, and ensemble for a model
file with members): AUROC of id against train (a held-out run: the near shift) and of each
shifted set against id (0.5 is chance); Spearman rank correlation of u with the error, pooled over every
set and inside id; the area under the risk-coverage curve (AURC: keep the states with the
lowest u first, mean error of what is kept) against the oracle that ranks by the error
itself; calibration of (sigma_v, sigma_w) as a Gaussian predictive spread (NLL, the share of
errors within 1 and 2 sigma; MC dropout only has a sigma); and the cost per scan.

  wary calibrate --quick                         # the suite's form: ~1 minute
  wary calibrate --out docs/results/uncertainty  # the committed benchmark
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

from wary.places import check_output_place, make_output_place

CORRUPTIONS = ("noise5", "dropped", "occluded", "stuck")
# The training world driven differently: no new world, no corrupted sensor.
NEAR_SHIFTS = ("clockwise",)
LIDAR_NOISE_SIGMA = 0.01     # the sim's range noise (navsim/core.py), as the seed's LiDAR model


def corrupt(kind: str, scans: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """A copy of `scans` (N, beams) with one sensor fault."""
    out = scans.copy()
    n, beams = out.shape
    if kind == "noise5":
        # Five times the sigma: add the independent part, sqrt(5^2 - 1) sigma.
        finite = np.isfinite(out)
        out[finite] += rng.normal(0.0, math.sqrt(24) * LIDAR_NOISE_SIGMA, finite.sum()).astype(np.float32)
    elif kind == "dropped":
        out[rng.random(out.shape) < 0.25] = np.nan
    elif kind in ("occluded", "stuck"):
        width = beams // 6 if kind == "occluded" else beams // 4
        for i in range(n):
            sector = (rng.integers(beams) + np.arange(width)) % beams
            out[i, sector] = 0.25 if kind == "occluded" else out[i, sector[0]]
    else:
        raise ValueError(f"unknown corruption {kind!r}")
    return out


# The shipped model's collection (models/README.md): `wary collect --spawns 4 --seed 0`.
COLLECTION_SPAWNS, COLLECTION_SEED = 4, 0


def _joined(parts: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def training_states(runs: int, ticks: int) -> tuple[np.ndarray, np.ndarray]:
    """The first `ticks` states of each of the collection's first `runs` runs, driven again."""
    from navsim.world import default_spawn
    from wary.collect import spawn_plan
    from wary.states import expert_drive
    world = "turtlebot3_world"
    plan = spawn_plan(world, COLLECTION_SPAWNS, COLLECTION_SEED)[:runs]
    return _joined([expert_drive(world, p["sim_seed"], ticks, default_spawn(world) if p["spawn"] is None
                                 else tuple(float(v) for v in p["spawn"].split(","))) for p in plan])


def state_sets(quick: bool, generated: int) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """name -> (scans, expert labels); seeds 100+ so no state but train's is from a training run."""
    from wary.states import expert_drive
    runs, ticks = (2, 100) if quick else (4, 250)

    def drive(world: str, mirrored: bool = False) -> tuple[np.ndarray, np.ndarray]:
        return _joined([expert_drive(world, 100 + k, ticks, mirrored=mirrored) for k in range(runs)])

    sets = {"train": training_states(runs, ticks), "id": drive("turtlebot3_world"),
            "clockwise": drive("turtlebot3_world", mirrored=True), "house": drive("house"), "empty": drive("empty")}
    if generated:
        import tempfile

        from worlds.generate import write_world
        folder = Path(tempfile.mkdtemp(prefix="wary-calibrate-"))
        for seed in range(generated):
            path = folder / f"indoor_{seed}.xml"
            write_world(seed, path)
            sets[f"indoor_{seed}"] = drive(str(path))
    rng = np.random.default_rng(0)
    for kind in CORRUPTIONS:
        sets[kind] = (corrupt(kind, sets["id"][0], rng), sets["id"][1])
    return sets


def estimators_of(model) -> tuple[str, ...]:
    from navpolicy.inference import available
    return available(model)


def estimate(predictor, scans: np.ndarray, seed: int) -> dict[str, np.ndarray]:
    """Each estimator's command and u for each scan, MC dropout's sigmas, and the bands of
    each estimator's command (navpolicy/inference.py: the policy's own numbers)."""
    from common.robot import RANGE_MIN
    from navpolicy.inference import mask_rng
    preds = predictor.every_estimator(scans, RANGE_MIN, rng=mask_rng(seed))
    mc = preds["mc"].components
    result = {"command": {name: p.commands for name, p in preds.items()}, "sigma": preds["mc"].sigma,
              "u_mc": mc["u_mc"], "novelty": mc["novelty"], "collapsed": mc["collapsed"]}
    result.update({name: p.u for name, p in preds.items()})
    result["bands"] = {name: (p.components["band_v"], p.components["band_w"]) for name, p in preds.items()
                       if "band_v" in p.components}
    return result


COST_QUANTILE = 0.1   # of the per-scan times: a machine shared with other work slows the rest


def cost_per_scan(predictor, scan: np.ndarray, repeats: int) -> dict[str, float]:
    """ms per scan of each estimator as the policy service runs it (one scan at a time:
    Predictor.predict, with the bands where the card has them): the COST_QUANTILE of
    `repeats` timed passes, the estimators interleaved so a busy spell slows them alike."""
    from common.robot import RANGE_MIN
    judges = {name: predictor.like(name) for name in estimators_of(predictor.model)}
    times = {name: [] for name in judges}
    for i in range(20 + repeats):
        for name, judge in judges.items():
            t0 = time.perf_counter()
            judge.predict(scan[None], RANGE_MIN)
            if i >= 20:     # the first passes pick kernels and fill caches
                times[name].append((time.perf_counter() - t0) * 1e3)
    return {name: float(np.quantile(t, COST_QUANTILE)) for name, t in times.items()}


# -- metrics ------------------------------------------------------------------------------

def auroc(positive: np.ndarray, negative: np.ndarray) -> float:
    """P(a positive scores above a negative), ties counted half (Mann-Whitney U)."""
    scores = np.concatenate([negative, positive])
    ranks = _average_ranks(scores)
    n1, n0 = len(positive), len(negative)
    return float((ranks[n0:].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def _average_ranks(x: np.ndarray) -> np.ndarray:
    order = np.argsort(x, kind="mergesort")
    ranks = np.empty(len(x))
    ranks[order] = np.arange(1, len(x) + 1)
    values, inverse, counts = np.unique(x, return_inverse=True, return_counts=True)
    sums = np.bincount(inverse, weights=ranks)
    return (sums / counts)[inverse]


def spearman(a: np.ndarray, b: np.ndarray) -> float:
    ra, rb = _average_ranks(a), _average_ranks(b)
    return float(np.corrcoef(ra, rb)[0, 1])


def risk_coverage(u: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Mean error of the states kept when keeping the lowest-u first, at each coverage."""
    kept = error[np.argsort(u, kind="mergesort")]
    return np.cumsum(kept) / np.arange(1, len(kept) + 1)


def aurc(u: np.ndarray, error: np.ndarray) -> float:
    return float(risk_coverage(u, error).mean())


def gaussian_calibration(sigma: np.ndarray, residual: np.ndarray) -> dict:
    """NLL per component and the shares of |residual| within 1 and 2 sigma (0.683 and 0.954
    for a calibrated Gaussian)."""
    s = np.maximum(sigma, 1e-6)
    z = np.abs(residual) / s
    nll = 0.5 * np.log(2 * np.pi * s ** 2) + 0.5 * z ** 2
    return {"nll": float(nll.mean()), "within_1_sigma": float((z <= 1).mean()),
            "within_2_sigma": float((z <= 2).mean())}


def band_coverage(per_set: dict, sets: dict, est: str) -> dict | None:
    """Per set, the share of the expert's v and w inside the bands of `est`'s command, and
    their mean half-widths (navpolicy/conformal.py); None without bands."""
    from navpolicy.conformal import covered
    if est not in per_set["id"]["bands"]:
        return None
    return {name: covered(per_set[name]["command"][est], labels, *per_set[name]["bands"][est])
            for name, (_, labels) in sets.items()}


def evaluate(sets: dict, predictor, seed: int) -> dict:
    per_set = {name: estimate(predictor, scans, seed) for name, (scans, _) in sets.items()}
    worlds = [name for name in sets if name in WORLD_POOL or name.startswith("indoor_")]
    results = {}
    for est in estimators_of(predictor.model):
        errors = {name: np.abs(per_set[name]["command"][est] - labels).sum(axis=1)
                  for name, (_, labels) in sets.items()}
        pooled_error = np.concatenate(list(errors.values()))
        pooled_u = np.concatenate([per_set[name][est] for name in sets])
        auroc_of = {"held-out run": auroc(per_set["id"][est], per_set["train"][est])}
        auroc_of.update({name: auroc(per_set[name][est], per_set["id"][est]) for name in sets
                         if name not in ("id", "train")})
        results[est] = {
            "auroc": auroc_of,
            "spearman_pooled": spearman(pooled_u, pooled_error),
            "spearman_id": spearman(per_set["id"][est], errors["id"]),
            "spearman_worlds": spearman(np.concatenate([per_set[n][est] for n in worlds]),
                                        np.concatenate([errors[n] for n in worlds])),
            "spearman_per_set": {name: spearman(per_set[name][est], errors[name]) for name in sets},
            "aurc": aurc(pooled_u, pooled_error),
            # against the oracle of the estimator's own command's errors (the ensemble's differ)
            "aurc_over_oracle": aurc(pooled_u, pooled_error) / aurc(pooled_error, pooled_error),
            "mean_u": {name: float(per_set[name][est].mean()) for name in sets},
            "mean_error": {name: float(e.mean()) for name, e in errors.items()},
        }
    residual = np.concatenate([per_set[n]["command"]["mc"] - sets[n][1] for n in sets])
    sigma = np.concatenate([per_set[n]["sigma"] for n in sets])
    results["mc"]["gaussian"] = gaussian_calibration(sigma, residual)
    sizes = {name: len(labels) for name, (_, labels) in sets.items()}
    collapsed = {name: float(per_set[name]["collapsed"].mean()) for name in sets}
    # The bands belong to a command, not an estimator: mc's serves every MC-mean estimator.
    conformal = {source: cov for source in ("mc", "ensemble") if source in results
                 and (cov := band_coverage(per_set, sets, source)) is not None}
    return {"estimators": results, "states": sizes, "mean_error": results["mc"]["mean_error"],
            "collapsed_share": collapsed, "conformal": conformal, "_per_set": per_set}


# The pool for "does u rank the policy's errors": the training world from unseen spawns,
# its clockwise circuit, and every unfamiliar indoor world (no corrupted sensor, no empty floor).
WORLD_POOL = ("id", "clockwise", "house")


# -- report -------------------------------------------------------------------------------

TARGETS = ("AUROC >= 0.95 unfamiliar worlds; >= 0.90 near shifts (a held-out run, the clockwise circuit, "
           "corrupted sensors); "
           "Spearman(u, error) >= 0.6 pooled and inside id; AURC within 1.5x the oracle; <= 1.5 ms a scan")


def markdown(report: dict, command: str, machine: str) -> str:
    ests = report["estimators"]
    shifted = list(next(iter(ests.values()))["auroc"])
    lines = ["# wary calibrate", "", f"`{command}` on {machine}; model `{report['model']}`.", "",
             f"Targets (issue 15): {TARGETS}.", "",
             "| estimator | " + " | ".join(f"AUROC {s}" for s in shifted)
             + " | Spearman pooled | Spearman id | AURC / oracle | ms a scan |",
             "|" + "---|" * (len(shifted) + 5)]
    for name, r in ests.items():
        lines.append(f"| {name} | " + " | ".join(f"{r['auroc'][s]:.3f}" for s in shifted)
                     + f" | {r['spearman_pooled']:.3f} | {r['spearman_id']:.3f} | "
                       f"{r['aurc_over_oracle']:.2f} | {report['cost_ms'][name]:.2f} |")
    sets = list(report["states"])
    lines += ["", "Spearman(u, error) inside each set, and pooled over the worlds (id, clockwise, house, indoor_*):", "",
              "| estimator | worlds pooled | " + " | ".join(sets) + " |", "|" + "---|" * (len(sets) + 2)]
    for name, r in ests.items():
        lines.append(f"| {name} | {r['spearman_worlds']:.3f} | "
                     + " | ".join(f"{r['spearman_per_set'][s]:.3f}" for s in sets) + " |")
    g = ests["mc"]["gaussian"]
    lines += ["", f"MC dropout's (sigma_v, sigma_w) as a Gaussian predictive spread: NLL {g['nll']:.2f}, "
                  f"{g['within_1_sigma']:.1%} of errors within 1 sigma (0.683 if calibrated), "
                  f"{g['within_2_sigma']:.1%} within 2 (0.954).", "",
              "| set | states | mean error | collapsed | " + " | ".join(f"mean u {e}" for e in ests) + " |",
              "|" + "---|" * (4 + len(ests))]
    for s, n in report["states"].items():
        lines.append(f"| {s} | {n} | {report['mean_error'][s]:.3f} | {report['collapsed_share'][s]:.1%} | "
                     + " | ".join(f"{ests[e]['mean_u'][s]:.3f}" for e in ests) + " |")
    lines += conformal_lines(report)
    lines += ["", "Error: |v - v_expert| + |w - w_expert| of the policy's MC mean (the ensemble's: of its members' "
                  "mean). AUROC held-out run: id (runs never trained on) against train (the training runs' states). "
                  "Clockwise: id's spawns driven by the mirrored expert, the other way round (labels: the expert's "
                  "own commands). "
                  "AURC: mean over coverages of the mean error of the states kept, lowest u first; the oracle keeps "
                  "the lowest error first. ms a scan: the 10th percentile of single-scan passes of the policy's own "
                  "Predictor (bands included), the estimators interleaved.",
              "Figures: roc.png (pooled unfamiliar worlds against id), risk_coverage.png, reliability.png."]
    return "\n".join(lines) + "\n"


def conformal_lines(report: dict) -> list[str]:
    """The conformal bands' coverage and mean half-width per set, for each command's bands."""
    conformal = report.get("conformal") or {}
    if not conformal:
        return ["", "Conformal bands: the model's card has no conformal calibration (`wary conformal` adds one)."]
    lines = []
    for source, per in conformal.items():
        band = report["bands"][source]
        lines += ["", f"Conformal {band['coverage']:.0%} bands of the {source} command (navpolicy/conformal.py; card: "
                      f"{band['n']} held-out training-world states, normaliser {band['normaliser']}, "
                      f"q_v {band['q_v']:.3f}, q_w {band['q_w']:.3f}): the share of the expert's v and w inside "
                      "their band, and the mean half-widths. id is the in-distribution judge (states the "
                      "calibration never used); the other sets are shifts, reported as they are.", "",
                  "| set | states | covered v | covered w | both | mean band_v (m/s) | mean band_w (rad/s) |",
                  "|---|---|---|---|---|---|---|"]
        for name, c in per.items():
            lines.append(f"| {name} | {c['states']} | {c['v']:.1%} | {c['w']:.1%} | {c['both']:.1%} | "
                         f"{c['width_v']:.3f} | {c['width_w']:.3f} |")
    return lines


def _save(fig, ax, title: str, path: Path) -> None:
    import matplotlib.pyplot as plt
    ax.legend(fontsize=8)
    ax.set_title(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plots(report: dict, sets: dict, out: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    per_set = report["_per_set"]
    unfamiliar = [s for s in sets if s not in ("id", "train") + NEAR_SHIFTS + CORRUPTIONS]
    ests = list(report["estimators"])
    fig, ax = plt.subplots(figsize=(5, 5))
    for est in ests:
        neg = per_set["id"][est]
        pos = np.concatenate([per_set[s][est] for s in unfamiliar])
        thresholds = np.unique(np.concatenate([neg, pos]))[::-1]
        tpr = [(pos >= t).mean() for t in thresholds]
        fpr = [(neg >= t).mean() for t in thresholds]
        ax.plot([0] + fpr, [0] + tpr, label=f"{est} (AUROC {auroc(pos, neg):.2f})")
    ax.plot([0, 1], [0, 1], "k:", lw=1)
    ax.set_xlabel("false positive rate (id states flagged)")
    ax.set_ylabel(f"true positive rate ({', '.join(unfamiliar)})")
    _save(fig, ax, "unfamiliar worlds against the training world", out / "roc.png")

    fig, ax = plt.subplots(figsize=(6, 4))
    for est in ests:     # each against the errors of its own command, and MC's oracle
        error = np.concatenate([np.abs(per_set[s]["command"][est] - sets[s][1]).sum(axis=1) for s in sets])
        coverage = np.arange(1, len(error) + 1) / len(error)
        ax.plot(coverage, risk_coverage(np.concatenate([per_set[s][est] for s in sets]), error), label=est)
        if est == "mc":
            ax.plot(coverage, risk_coverage(error, error), "k--", label="oracle (MC's errors)")
    ax.set_xlabel("coverage (share of states kept, lowest u first)")
    ax.set_ylabel("mean error of the states kept")
    _save(fig, ax, "risk-coverage, every set pooled", out / "risk_coverage.png")

    residual = np.abs(np.concatenate([per_set[s]["command"]["mc"] - sets[s][1] for s in sets]))
    sigma = np.maximum(np.concatenate([per_set[s]["sigma"] for s in sets]), 1e-6)
    ks = np.linspace(0.25, 3, 12)
    from math import erf
    expected = [erf(k / math.sqrt(2)) for k in ks]
    fig, ax = plt.subplots(figsize=(5, 5))
    for i, label in enumerate(("v", "w")):
        ax.plot(expected, [(residual[:, i] <= k * sigma[:, i]).mean() for k in ks], "o-", label=f"sigma_{label}")
    ax.plot([0, 1], [0, 1], "k:", lw=1)
    ax.set_xlabel("expected share within k sigma (Gaussian)")
    ax.set_ylabel("observed share of |error| within k sigma")
    _save(fig, ax, "MC dropout's spread as a predictive sigma", out / "reliability.png")


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--model", help="the model file to judge (default: the shipped models/driver.pt)")
    p.add_argument("--generated", type=int, default=3, metavar="N",
                   help="procedural indoor worlds among the unfamiliar sets (default 3)")
    p.add_argument("--seed", type=int, default=0, help="dropout masks' seed (default 0)")
    p.add_argument("--quick", action="store_true",
                   help="2 short drives a world, one generated world: the suite's form")
    p.add_argument("--out", default="runs/calibrate", metavar="DIR",
                   help="where calibrate.json, report.md and the plots go (default runs/calibrate)")


def run(args: argparse.Namespace) -> int:
    import torch

    from common.host import describe, machine
    from navpolicy.inference import ModelError, Predictor
    torch.set_num_threads(1)
    try:
        predictor = Predictor.load(args.model, seed=args.seed)
    except ModelError as exc:
        print(f"wary calibrate: {exc}", file=sys.stderr)
        return 2
    model = predictor.model
    if model.calibration is None:
        print(f"wary calibrate: model {model.name} has no novelty reference and calibration; retrain it "
              f"with this version (wary train) to judge the novelty estimators", file=sys.stderr)
        return 2
    if args.generated < 0:
        print(f"wary calibrate: --generated must be 0 or more, got {args.generated}", file=sys.stderr)
        return 2
    out = check_output_place(args.out)
    make_output_place(out)
    t0 = time.monotonic()
    print("wary calibrate: driving the expert for the state sets ...", file=sys.stderr, flush=True)
    sets = state_sets(args.quick, 1 if args.quick else args.generated)
    print(f"wary calibrate: {sum(len(labels) for _, labels in sets.values())} states in {len(sets)} sets "
          f"({time.monotonic() - t0:.0f} s); estimating ...", file=sys.stderr, flush=True)
    report = evaluate(sets, predictor, args.seed)
    report["model"] = model.name
    report["bands"] = {source: model.card["conformal"]["sources"][source] for source in report["conformal"]}
    if predictor.band_problem:
        print(f"wary calibrate: {predictor.band_problem}", file=sys.stderr)
    report["cost_ms"] = cost_per_scan(predictor, sets["id"][0][0], 50 if args.quick else 500)
    command = "wary calibrate " + " ".join(sys.argv[2:]) if len(sys.argv) > 2 else "wary calibrate"
    machine_text = describe(machine())
    (out / "report.md").write_text(markdown(report, command, machine_text))
    plots(report, sets, out)
    public = {k: v for k, v in report.items() if not k.startswith("_")}
    (out / "calibrate.json").write_text(json.dumps({**public, "command": command, "machine": machine_text}, indent=1))
    print((out / "report.md").read_text())
    print(f"wary calibrate: {out / 'report.md'}, calibrate.json, roc.png, risk_coverage.png, reliability.png "
          f"({time.monotonic() - t0:.0f} s)")
    return 0
