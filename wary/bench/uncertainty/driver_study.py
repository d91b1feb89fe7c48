"""Does the pretrained driver's u rank its own errors, and does its novelty say "this building is new"?

    .venv/bin/python -m wary.bench.uncertainty.driver_study --model models/driver.pt --out docs/results/driver/uncertainty.md

The model is one `wary pretrain` wrote: its corpus is turtlebot3_world and generated worlds of
five styles (wary/pretrain.py). Every set is 4 runs of 250 scans, the scripted expert driving
from seeds 300-303, each scan labelled with the expert's command:
  taught_*   worlds the driver was taught (turtlebot3_world and each style's first world),
             from spawns no corpus run used: the familiar side of every comparison
  new_*      a generated world of each style that the corpus does not hold
  house      the shipped hand-made house (no style of the generator)
  judge_*    the held-out judge (worlds/judge/): styles the generator does not make
  near_*     turtlebot3_world with three obstacles added (reference_study.near_shift 10-12)
The judge_* sets are the held-out judge, reported apart: new_*, house and near_* are where
a choice may be made (a window, a threshold), judge_* only where it is reported.
Error: |v - v_expert| + |w - w_expert| of the driver's MC mean. u: the model file's
`reference` estimator as the policy publishes it, and that formula without its novelty step
(max(gap, mc) on the card's scales). Familiarity: the heading-free novelty the step reads, per
scan and as its mean over the last 25 or 50 scans of a run (a building is new for a while, not
for one scan), with AUROC against the taught sets (near shifts: against taught_turtlebot3_world).
"""
from __future__ import annotations

import argparse
import platform
import tempfile
from pathlib import Path

import numpy as np

from common.contract import U_MEDIUM
from wary.bench.uncertainty.reference_study import cpu_model, near_shift, run_study, study_predictor, write_report
from wary.calibrate import aurc, auroc, estimate, spearman
from wary.compose import ROOT

RUNS, TICKS, FIRST_SEED = 4, 250, 300
WINDOWS = (25, 50)   # scans (5 s and 10 s at 5 Hz) a windowed familiarity may average
# A style's unseen world: this far past its first corpus world (the corpus takes fewer a style).
UNSEEN_OFFSET = 50


def judge_worlds() -> dict[str, str]:
    return {f"judge_{p.stem}": str(p) for p in sorted((ROOT / "worlds" / "judge").glob("*.xml"))}


def world_sets(folder: Path) -> tuple[dict, list[str], list[str], list[str]]:
    """name -> world, and the names of the taught, the unfamiliar and the near-shift sets."""
    from wary.pretrain import FIRST_WORLD, corpus_styles
    from worlds.generate import write_world

    taught = {"taught_turtlebot3_world": "turtlebot3_world"}
    unseen = {}
    for k, (style, params) in enumerate(corpus_styles().items()):
        first = FIRST_WORLD + 100 * k
        taught[f"taught_{style}"] = str(write_world(first, folder / f"{style}_{first}.xml", params))
        seed = first + UNSEEN_OFFSET
        unseen[f"new_{style}"] = str(write_world(seed, folder / f"{style}_{seed}.xml", params))
    unseen["house"] = "house"
    unseen.update(judge_worlds())
    near = {f"near_{k}": near_shift(10 + k, folder) for k in range(3)}
    return {**taught, **unseen, **near}, list(taught), list(unseen), list(near)


def drive(world: str) -> tuple[np.ndarray, np.ndarray]:
    from wary.states import expert_drive

    parts = [expert_drive(world, s, TICKS) for s in range(FIRST_SEED, FIRST_SEED + RUNS)]
    return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])


def windowed(values: np.ndarray, window: int) -> np.ndarray:
    """Each scan's mean over the last `window` scans of its own run (fewer at a run's start)."""
    out = np.empty(len(values))
    for start in range(0, len(values), TICKS):
        run = values[start:start + TICKS]
        sums = np.cumsum(run)
        lo = np.maximum(np.arange(len(run)) - window, -1)
        out[start:start + TICKS] = (sums - np.where(lo >= 0, sums[np.maximum(lo, 0)], 0.0)) / (np.arange(len(run)) - lo)
    return out


def score(predictor, scans: np.ndarray, labels: np.ndarray) -> dict:
    """The set's error, u (shipped and without the step) and familiarity terms."""
    import torch

    from common.robot import RANGE_MIN
    from navpolicy.preprocess import preprocess
    from navpolicy.reference import reference_gap, step_cells
    from navpolicy.uncertainty import scan_cells

    model, scales = predictor.model, predictor.model.reference_scales
    est = estimate(predictor, scans, seed=0)
    command = est["command"]["mc"]
    x = torch.from_numpy(preprocess(scans, RANGE_MIN, model.net.prep))
    cells = step_cells(scan_cells(x.numpy(), model.calibration.config.cell), scales.config)
    novelty = model.step_novelty.distance(cells) / scales.novelty_at_quantile
    gap = reference_gap(model.reference, x, command)
    e = np.maximum(gap / scales.gap_at_quantile, est["u_mc"] / scales.mc_at_quantile)
    return {"error": np.abs(command - labels).sum(axis=1), "expert_speed": labels[:, 0],
            "u": {"reference (as published)": est["reference"], "max(gap, mc), no step": U_MEDIUM * e},
            "novelty": novelty, **{f"novelty, mean of {w} scans": windowed(novelty, w) for w in WINDOWS}}


def report(args, model, scored: dict, taught: list, unfamiliar: list, near: list) -> list[str]:
    pool = taught + unfamiliar + near
    err = np.concatenate([scored[n]["error"] for n in pool])
    lines = ["# The pretrained driver: does its u rank its errors, does its novelty know a new building?", "",
             f"`.venv/bin/python -m wary.bench.uncertainty.driver_study --model {args.model} --out {args.out}` on "
             f"{cpu_model()}, {platform.machine()}; model `{model.name}` "
             f"({model.card.get('pretraining', {}).get('samples', '?')} corpus scans).", "",
             f"Sets: {RUNS} runs of {TICKS} expert-driven scans each, seeds {FIRST_SEED}-{FIRST_SEED + RUNS - 1}. "
             "Targets (issue 39): Spearman >= 0.6 pooled and >= 0.4 inside each unfamiliar world, AURC <= 1.5x "
             "the oracle's; familiarity AUROC >= 0.97 for unfamiliar buildings, >= 0.93 for near shifts.", "",
             "## u against the driver's own error", "",
             "| u | Spearman pooled | AURC / oracle | least Spearman inside an unfamiliar world | "
             + " | ".join(f"Spearman {n}" for n in taught + unfamiliar) + " |",
             "|" + "---|" * (4 + len(taught) + len(unfamiliar))]
    for name in scored[pool[0]]["u"]:
        u = np.concatenate([scored[n]["u"][name] for n in pool])
        within = {n: spearman(scored[n]["u"][name], scored[n]["error"]) for n in taught + unfamiliar}
        lines.append(f"| {name} | {spearman(u, err):.3f} | {aurc(u, err) / aurc(err, err):.2f} | "
                     f"{min(within[n] for n in unfamiliar):.3f} | "
                     + " | ".join(f"{within[n]:.3f}" for n in taught + unfamiliar) + " |")
    lines += ["", "## Familiarity: AUROC of each set against the taught ones", "",
              "| signal | least judge_* | least new_* and house | least near | " + " | ".join(unfamiliar + near) + " |",
              "|" + "---|" * (4 + len(unfamiliar) + len(near))]
    familiar = np.concatenate([scored[n]["novelty"] for n in taught])
    for signal in ("novelty", *(f"novelty, mean of {w} scans" for w in WINDOWS)):
        base = np.concatenate([scored[n][signal] for n in taught])
        far = {n: auroc(scored[n][signal], base) for n in unfamiliar}
        close = {n: auroc(scored[n][signal], scored["taught_turtlebot3_world"][signal]) for n in near}
        judged = min(v for n, v in far.items() if n.startswith("judge_"))
        others = min(v for n, v in far.items() if not n.startswith("judge_"))
        lines.append(f"| {signal} | {judged:.3f} | {others:.3f} | {min(close.values()):.3f} | "
                     + " | ".join(f"{v:.3f}" for v in list(far.values()) + list(close.values())) + " |")
    lines += ["", "## Each set", "", "| set | mean error | expert's mean v | u >= U_HIGH (as published) | "
              "novelty over its quantile: median | share above 1 |", "|---|---|---|---|---|---|"]
    from common.contract import U_HIGH
    for n in pool:
        s = scored[n]
        lines.append(f"| {n} | {s['error'].mean():.3f} | {s['expert_speed'].mean():.3f} | "
                     f"{100 * np.mean(s['u']['reference (as published)'] >= U_HIGH):.1f} % | "
                     f"{np.median(s['novelty']):.2f} | {100 * np.mean(s['novelty'] > 1):.1f} % |")
    lines += ["", f"The taught sets' novelty over its quantile: median {np.median(familiar):.2f} (1 is the 90th "
                  "percentile of the corpus's held-out runs)."]
    return lines


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="a model file `wary pretrain` wrote")
    p.add_argument("--out", required=True, help="the markdown report to write")
    args = p.parse_args()
    predictor = study_predictor(p, args.model, args.out)
    with tempfile.TemporaryDirectory() as folder:
        worlds, taught, unfamiliar, near = world_sets(Path(folder))
        scored = {}
        for name, world in worlds.items():
            scored[name] = score(predictor, *drive(world))
            print(f"driver_study: {name} done", flush=True)
    lines = report(args, predictor.model, scored, taught, unfamiliar, near)
    write_report(args.out, lines)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    run_study(main, "driver_study")
