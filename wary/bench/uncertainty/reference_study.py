"""Does u rank the policy's own errors? Every estimator, and the reference estimate's variants,
on expert-labelled states of worlds the reference never saw (issue 26; docs/uncertainty.md).

    .venv/bin/python -m wary.bench.uncertainty.reference_study --model M --out docs/results/uncertainty/reference_study.md

M is a model file with a reference network (`wary reference`, whose corpus is turtlebot3_world
and indoor_5... indoor_39). The pool, each set 4 runs of 250 expert-driven scans (seeds 100-103):
  id          the training world from spawns no training run used
  clockwise   id's spawns, the expert mirrored (the other way round the circuit)
  house       the hand-made house (no generated world is like it)
  near_K      the training world with three obstacles added (a box, a cylinder, a box; seeded K)
  indoor_0-4  procedural indoor worlds held out of the reference's corpus
The training world from seeds 200-203 (`wary reference`'s held-out runs) scales the heading-free
novelty, which is in no row's pool.
`--judge` draws every set afresh, from seeds this study and `wary reference` never used (spawns
300-303, generated worlds 1000-1004, near shifts 10-12, the held-out runs 400-403): the
variants' steps were chosen on the default sets, and are judged on these.
Per estimator: Spearman(u, error) pooled and inside each set, AURC over the oracle's (keep the
lowest u first), AUROC of each set against id. Error: |v - v_expert| + |w - w_expert| of the
policy's MC mean. The variants rebuild u from the same terms, so the step's parameters and the
combination can be compared; the shipped formula is navpolicy/reference.py's.

What a near shift can show: a state of near_K whose beams hit none of the added obstacles
(within the LiDAR's range) has the scan the training world gives at that pose, ray for ray, so
no function of the scan tells it from the training world but by where the robot is. With f
the share of near_K's states that see an added obstacle, a u that ranked every such state
above every id state and the rest at chance reaches AUROC 0.5 + f / 2; the report gives f,
that bound, and each estimator's AUROC on the seeing states alone.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from common.contract import U_MEDIUM
from wary.calibrate import aurc, auroc, estimate, spearman
from wary.compose import ROOT

UNFAMILIAR = ["house"] + [f"indoor_{k}" for k in range(5)]
NEAR = ["near_0", "near_1", "near_2"]
POOL = ["id", "clockwise"] + UNFAMILIAR + NEAR


@dataclass(frozen=True)
class Seeds:
    """Where each set's states come from."""
    spawns: int = 100        # the expert's runs: seeds spawns ... spawns + 3
    worlds: int = 0          # indoor_k is worlds/generate's world of seed worlds + k
    near: int = 0            # near_k is near_shift(near + k)
    heldout: int = 200       # the heading-free novelty's scale: the training world's runs


JUDGE = Seeds(spawns=300, worlds=1000, near=10, heldout=400)


def near_shift(k: int, folder: Path) -> str:
    """turtlebot3_world with three obstacles added, away from the pillars and the spawn."""
    rng = np.random.default_rng(1000 + k)
    geoms = []
    for j in range(3):
        while True:
            x, y = rng.uniform(-2.2, 2.2, 2)
            pillars = min(np.hypot(x - px, y - py) for px in (-1.1, 0, 1.1) for py in (-1.1, 0, 1.1))
            if pillars > 0.45 and np.hypot(x + 2, y + 0.5) > 0.5:
                break
        shape = 'type="box" size="0.15 0.15 0.25"' if j % 2 == 0 else 'type="cylinder" size="0.12 0.25"'
        geoms.append(f'<geom name="shift_{j}" {shape} pos="{x:.3f} {y:.3f} 0.25" rgba="0.8 0.3 0.2 1"/>')
    text = (ROOT / "worlds" / "turtlebot3_world.xml").read_text()
    text = text.replace("</worldbody>", "\n".join(geoms) + "\n</worldbody>", 1)
    path = folder / f"near_{k}.xml"
    path.write_text(text.replace('model="turtlebot3_world"', f'model="near_{k}"'))
    return str(path)


def state_sets(folder: Path, seeds: Seeds = Seeds()) -> dict:
    from wary.states import expert_drive
    from worlds.generate import write_world

    def drive(world, first=seeds.spawns, mirrored=False, watch=None):
        parts = [expert_drive(world, s, 250, mirrored=mirrored, watch=watch) for s in range(first, first + 4)]
        return np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts])

    worlds = {"id": "turtlebot3_world", "house": "house"}
    worlds.update({f"indoor_{k}": str(write_world(seeds.worlds + k, folder / f"indoor_{k}.xml")) for k in range(5)})
    sets = {name: drive(world) for name, world in worlds.items()}
    sight = {}
    for k in range(3):
        sight[f"near_{k}"] = seen = []
        sets[f"near_{k}"] = drive(near_shift(seeds.near + k, folder), watch=lambda sim: seen.append(sees_added(sim)))
    sets["clockwise"] = drive("turtlebot3_world", mirrored=True)
    sets["heldout"] = drive("turtlebot3_world", first=seeds.heldout)
    return sets, {name: np.array(seen) for name, seen in sight.items()}


def sees_added(sim) -> bool:
    """Whether a beam of the newest scan hit one of near_shift's obstacles within the range."""
    import mujoco

    from common.robot import RANGE_MAX
    added = [mujoco.mj_name2id(sim.model, mujoco.mjtObj.mjOBJ_GEOM, f"shift_{j}") for j in range(3)]
    geoms, distances = sim.beam_hits()
    return bool(np.any(np.isin(geoms, added) & (distances <= RANGE_MAX)))


def variants(terms: dict, scales, cells_at_quantile: float, free_at_quantile: float) -> dict:
    """u rebuilt from the terms, each on its scale (the card's held-out training-world
    quantiles for gap and MC; each novelty's own 90th percentile on the held-out runs)."""
    gap, mc, nov = terms["gap"] / scales.gap_at_quantile, terms["u_mc"] / scales.mc_at_quantile, \
        terms["novelty"] / cells_at_quantile
    free = terms["heading_free"] / free_at_quantile
    e = np.maximum(gap, mc)
    out = {"gap alone": gap, "max(gap, mc)": e, "max(gap, mc) * sqrt(novelty)": e * np.sqrt(nov),
           "max(gap, mc, novelty) (a max, as combined)": np.maximum(e, nov)}
    for height, start, width in ((1, 1.0, 0.5), (3, 0.8, 0.4), (4, 1.0, 0.3), (6, 0.9, 0.6)):
        out[f"max(gap, mc) + {height} step({start}, {width})"] = \
            e + height * np.clip((nov - start) / width, 0, 1)
    out["heading-free novelty"] = free
    # (6, 1.0, 1.0): of a grid (heights 2-8, starts 0.8-2, widths 0.5-3) on the default sets,
    # the step that met every target but the near one with the widest margins.
    for height, start, width in ((3, 0.8, 0.4), (3, 1.0, 0.5), (4, 1.0, 1.0), (6, 1.0, 1.0)):
        out[f"max(gap, mc) + {height} step({start}, {width}) of heading-free novelty"] = \
            e + height * np.clip((free - start) / width, 0, 1)
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="a model file with a reference network")
    p.add_argument("--out", required=True, help="the markdown report to write")
    p.add_argument("--judge", action="store_true", help="draw every set from seeds never used before (above)")
    p.add_argument("--frontier", metavar="PNG", help="also score a grid of steps on the heading-free novelty "
                   "(heights x starts x widths) and plot AURC against the least far AUROC: the trade the step makes")
    args = p.parse_args()
    predictor = study_predictor(p, args.model, args.out)
    model = predictor.model
    sets, sight = drive_sets(JUDGE if args.judge else Seeds())
    scores, errors, terms = score_sets(predictor, sets)
    lines = report_lines(args, model, scores, errors) + sight_lines(scores, sight)
    if args.frontier:
        lines += frontier_lines(frontier(terms, errors), args.frontier) + bound_lines(terms, errors)
    write_report(args.out, lines)
    print("\n".join(lines))
    return 0


def study_predictor(parser: argparse.ArgumentParser, path: str, out: str):
    """The predictor (seed 0) of the model file at `path`; the parser's one-line error when
    the file is not a model or holds no reference network and novelty reference, or when the
    report `out` would be written over it, before any state is driven."""
    from navpolicy.inference import ModelError, Predictor

    if Path(out).resolve() == Path(path).resolve():
        parser.error(f"--out {out} is the model file: give the report a path of its own")
    above = next((a for a in Path(out).absolute().parents if a.exists()), None)
    if above is not None and not above.is_dir():
        parser.error(f"--out {out}: {above} is a file, not a folder: give the report a path in a folder")
    if Path(out).is_dir():
        parser.error(f"--out {out} is a folder: give the report's file name (e.g. {Path(out) / 'report.md'})")

    try:
        predictor = Predictor.load(path, seed=0)
    except ModelError as exc:
        parser.error(str(exc))
    if predictor.model.reference is None or predictor.model.novelty is None:
        parser.error(f"{path} has no reference network or novelty reference: give one `wary reference` wrote")
    return predictor


def write_report(out: str, lines: list[str]) -> None:
    """The markdown report at `out`, whole or not at all (an interrupted run leaves none)."""
    from common.files import atomic_write

    with atomic_write(out, text=True) as f:
        f.write("\n".join(lines) + "\n")


def run_study(main, name: str) -> None:
    """main() as the command runs it: its exit status, or one line and 130 on Ctrl-C."""
    try:
        sys.exit(main())
    except KeyboardInterrupt:
        print(f"{name}: interrupted: the report was not written", file=sys.stderr)
        sys.exit(130)


def drive_sets(seeds: Seeds) -> tuple[dict, dict]:
    """state_sets in a folder of its own, saying on stderr how many states and how long."""
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory() as folder:
        sets, sight = state_sets(Path(folder), seeds)
    print(f"states: {sum(len(s[1]) for s in sets.values())} in {time.monotonic() - t0:.0f} s", file=sys.stderr)
    return sets, sight


def score_sets(predictor, sets: dict) -> tuple[dict, dict]:
    """Each set's u by estimator and variant, its error, and its (max(gap, mc), heading-free
    novelty) on their scales: (scores, errors, terms) by set name."""
    import torch

    from common.robot import RANGE_MIN
    from navpolicy.preprocess import preprocess
    from navpolicy.reference import ReferenceConfig, reference_gap, step_cells
    from navpolicy.uncertainty import NoveltyIndex, scan_cells
    model = predictor.model
    cell, quantile = model.calibration.config.cell, model.calibration.config.quantile
    free = ReferenceConfig(novelty="heading_free")
    free_index = NoveltyIndex(step_cells(model.novelty.reference, free), model.novelty.k)

    def cells_of(scans):
        return scan_cells(preprocess(scans, RANGE_MIN, model.net.prep), cell)

    def free_novelty(scans):
        return free_index.distance(step_cells(cells_of(scans), free))
    cells_at_quantile = float(np.quantile(model.novelty.distance(cells_of(sets["heldout"][0])), quantile))
    free_at_quantile = float(np.quantile(free_novelty(sets["heldout"][0]), quantile))
    scores, errors, e_and_free = {}, {}, {}
    for name in POOL:
        scans, labels = sets[name]
        est = estimate(predictor, scans, seed=0)
        command = est["command"]["mc"]
        errors[name] = np.abs(command - labels).sum(axis=1)
        x = torch.from_numpy(preprocess(scans, RANGE_MIN, model.net.prep))
        # est["novelty"] is the novelty estimator's u; the term is the distance itself.
        novelty = model.novelty.distance(scan_cells(x.numpy(), cell))
        terms = {"gap": reference_gap(model.reference, x, command), "u_mc": est["u_mc"], "novelty": novelty,
                 "heading_free": free_novelty(scans)}
        scores[name] = {e: est[e] for e in ("mc", "novelty", "combined", "reference")}
        scores[name].update(variants(terms, model.reference_scales, cells_at_quantile, free_at_quantile))
        scales = model.reference_scales
        e_and_free[name] = (np.maximum(terms["gap"] / scales.gap_at_quantile, terms["u_mc"] / scales.mc_at_quantile),
                            terms["heading_free"] / free_at_quantile)
    return scores, errors, e_and_free


def report_lines(args: argparse.Namespace, model, scores: dict, errors: dict) -> list[str]:
    """The markdown report: one row an estimator or variant, then the per-set figures."""
    rows = []
    for estimator in scores["id"]:
        u = np.concatenate([scores[n][estimator] for n in POOL])
        err = np.concatenate([errors[n] for n in POOL])
        within = {n: spearman(scores[n][estimator], errors[n]) for n in POOL}
        far = {n: auroc(scores[n][estimator], scores["id"][estimator]) for n in UNFAMILIAR + NEAR}
        rows.append((estimator, spearman(u, err), aurc(u, err) / aurc(err, err), within, far))
    world_mean = np.concatenate([np.full(len(errors[n]), errors[n].mean()) for n in POOL])
    err = np.concatenate([errors[n] for n in POOL])

    lines = ["# The reference estimate against the others: does u rank the policy's errors?", "",
             f"`.venv/bin/python -m wary.bench.uncertainty.reference_study --model {args.model} --out {args.out}"
             f"{' --judge' if args.judge else ''}` on "
             f"{cpu_model()}, {platform.machine()}; model `{model.name}`, reference corpus "
             f"{', '.join(model.card['reference']['corpus']['worlds'][:2])} ... "
             f"{model.card['reference']['corpus']['worlds'][-1]} ({model.card['reference']['corpus']['samples']} scans).",
             "", f"Sets: {seeds_line(JUDGE if args.judge else Seeds())}.",
             "", "Targets (issue 26): Spearman >= 0.6 pooled and >= 0.4 inside each unfamiliar world; AURC <= 1.5x "
             "the oracle's; AUROC >= 0.95 far, >= 0.90 near.", "",
             "| estimator | Spearman pooled | AURC / oracle | least Spearman inside an unfamiliar world | "
             + " | ".join(f"Spearman {n}" for n in POOL) + " | least AUROC far | " + " | ".join(f"AUROC {n}" for n in NEAR) + " |",
             "|" + "---|" * (len(POOL) + len(NEAR) + 5)]
    for estimator, pooled, ratio, within, far in rows:
        lines.append(f"| {estimator} | {pooled:.3f} | {ratio:.2f} | {min(within[n] for n in UNFAMILIAR):.3f} | "
                     + " | ".join(f"{within[n]:.3f}" for n in POOL)
                     + f" | {min(far[n] for n in UNFAMILIAR):.3f} | " + " | ".join(f"{far[n]:.3f}" for n in NEAR) + " |")
    lines += ["", f"A score that knew each set's mean error exactly: Spearman {spearman(world_mean, err):.3f}, "
                  f"AURC / oracle {aurc(world_mean, err) / aurc(err, err):.2f} (telling worlds apart alone).",
              "Mean error per set: " + ", ".join(f"{n} {errors[n].mean():.3f}" for n in POOL) + ".",
              f"`reference` is the model file's formula (U_MEDIUM = {U_MEDIUM} times max(gap, mc) + 3 step(0.8, 0.4) "
              f"of its card's novelty, `{model.reference_scales.config.novelty}`, or the sensor's score where above "
              "1, and collapsed states raised); the variants leave out the sensor and the collapse; those without "
              "`of heading-free novelty` step on the scan-cell distance, over its 90th percentile on the training "
              "world's held-out runs.",
              "`heading-free novelty` is the same nearest-neighbour distance to the same training cells, each "
              "scan's cells sorted first (`heading_free`), over its 90th percentile on the training world's "
              "held-out runs."]
    return lines


# The frontier's grid: max(gap, mc) + HEIGHT step(START, WIDTH) of the heading-free novelty.
HEIGHTS = (1, 2, 3, 4, 6, 8)
STARTS = (0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5, 2.0)
WIDTHS = (0.2, 0.4, 0.7, 1.0, 1.5, 2.0, 3.0)
SHIPPED = (3, 0.8, 0.4)


def frontier(terms: dict, errors: dict, steps=None) -> list[dict]:
    """Every grid step's figures against issue 26's targets (`steps`: (height, start, width)
    triples, by default the grid's)."""
    err = np.concatenate([errors[n] for n in POOL])
    oracle = aurc(err, err)
    points = []
    for height, start, width in steps or [(h, s, w) for h in HEIGHTS for s in STARTS for w in WIDTHS]:
        u = {n: e + height * np.clip((free - start) / width, 0, 1) for n, (e, free) in terms.items()}
        pooled = np.concatenate([u[n] for n in POOL])
        points.append({"step": (height, start, width), "spearman": spearman(pooled, err),
                       "aurc": aurc(pooled, err) / oracle,
                       "inside": min(spearman(u[n], errors[n]) for n in UNFAMILIAR),
                       "far": min(auroc(u[n], u["id"]) for n in UNFAMILIAR),
                       "near": min(auroc(u[n], u["id"]) for n in NEAR)})
    return points


def meets_ranking(p: dict) -> bool:
    return p["spearman"] >= 0.6 and p["inside"] >= 0.4 and p["aurc"] <= 1.5


# A perfect detector's step: HEIGHT on every state of an unfamiliar world or near shift, none
# on id and clockwise (the training world), for these heights.
DETECTOR_HEIGHTS = (0.1, 0.25, 0.5, 0.75, 1, 1.5, 2, 3, 4, 6, 8, 12, 16)


def bounds(terms: dict, errors: dict) -> list[tuple[str, str, list[dict]]]:
    """What limits the trade: the step grid again with the ranking term, the detector or both
    replaced by a perfect one. The true error on the estimate's scale (over its 90th
    percentile on id, as the gap is over the training world's) ranks every set perfectly; a
    perfect detector flags exactly the unfamiliar states. (ranking term, detector, points)."""
    scale = float(np.quantile(errors["id"], 0.9))
    unfamiliar = {n: np.full(len(errors[n]), 0.0 if n in ("id", "clockwise") else 1.0) for n in POOL}
    true_error = {n: (errors[n] / scale, free) for n, (_, free) in terms.items()}
    flagged = lambda ranking: {n: (r, unfamiliar[n]) for n, (r, _) in ranking.items()}  # noqa: E731
    perfect = [(h, 0.5, 0.5) for h in DETECTOR_HEIGHTS]   # step(0.5, 0.5) of a 0/1 flag: H on, 0 off
    return [("the estimate, max(gap, mc)", "the heading-free novelty's step (the grid)", frontier(terms, errors)),
            ("the estimate, max(gap, mc)", "perfect", frontier(flagged(terms), errors, perfect)),
            ("the true error", "the heading-free novelty's step (the grid)", frontier(true_error, errors)),
            ("the true error", "perfect", frontier(flagged(true_error), errors, perfect))]


def bound_lines(terms: dict, errors: dict) -> list[str]:
    """The bounds' section of the report."""
    lines = ["", "## What limits the trade: the ranking term and the detector, each made perfect", "",
             "The same steps with the estimate's ranking term (max(gap, mc) on its scales) or the detector (the "
             "heading-free novelty) replaced by a perfect one: the true error over its 90th percentile on id, and a "
             "flag that is 1 on exactly the unfamiliar worlds' and near shifts' states (then HEIGHT x the flag, "
             f"HEIGHT in {DETECTOR_HEIGHTS}). A row that reaches the targets where the shipped terms do not says "
             "which term is short.", "",
             "| ranking term | detector | steps | meeting the ranking targets | of those, least far AUROC >= 0.95 "
             "| best least far AUROC among them | best least near AUROC among them "
             "| with far >= 0.95: best Spearman pooled, least AURC / oracle |",
             "|---|---|---|---|---|---|---|---|"]
    for ranking, detector, points in bounds(terms, errors):
        ok = [p for p in points if meets_ranking(p)]
        far_ok = [p for p in points if p["far"] >= 0.95]
        best = lambda key, ps: f"{max(p[key] for p in ps):.3f}" if ps else "none"  # noqa: E731
        least_aurc = f"{min(p['aurc'] for p in far_ok):.2f}" if far_ok else "none"
        lines.append(f"| {ranking} | {detector} | {len(points)} | {len(ok)} | {sum(p['far'] >= 0.95 for p in ok)} | "
                     f"{best('far', ok)} | {best('near', ok)} | {best('spearman', far_ok)}, {least_aurc} |")
    return lines


def frontier_lines(points: list[dict], png: str) -> list[str]:
    """The frontier's section of the report, and its plot at `png`."""
    ranking = [p for p in points if meets_ranking(p)]
    best = sorted(points, key=lambda p: (p["aurc"], -p["far"]))
    pareto = [p for i, p in enumerate(best) if all(q["far"] < p["far"] for q in best[:i])]
    plot_frontier(points, pareto, png)
    with open(Path(png).with_suffix(".csv"), "w") as f:     # every step, for comparing pools
        f.write("height,start,width,spearman,aurc_over_oracle,least_inside,least_far,least_near\n")
        for p in points:
            f.write(",".join(f"{v:g}" for v in p["step"]) + "," + ",".join(
                f"{p[k]:.4f}" for k in ("spearman", "aurc", "inside", "far", "near")) + "\n")
    row = lambda p: (f"| {p['step'][0]} step({p['step'][1]}, {p['step'][2]}) | {p['spearman']:.3f} | "  # noqa: E731
                     f"{p['aurc']:.2f} | {p['inside']:.3f} | {p['far']:.3f} | {p['near']:.3f} |")
    return ["", "## The step's trade: a grid", "",
            f"max(gap, mc) + HEIGHT step(START, WIDTH) of the heading-free novelty for HEIGHT in {HEIGHTS}, START "
            f"in {STARTS}, WIDTH in {WIDTHS} ({len(points)} steps; plot: `{png}`, every step's "
            f"figures beside it in `{Path(png).with_suffix('.csv')}`). Meeting the ranking targets "
            f"(Spearman >= 0.6 pooled, >= 0.4 inside, AURC <= 1.5): {len(ranking)}; of those, far AUROC >= 0.95: "
            f"{sum(p['far'] >= 0.95 for p in ranking)}, near >= 0.90 as well: "
            f"{sum(p['far'] >= 0.95 and p['near'] >= 0.90 for p in ranking)}. Best far AUROC among them: "
            f"{max((p['far'] for p in ranking), default=float('nan')):.3f}; best near: "
            f"{max((p['near'] for p in ranking), default=float('nan')):.3f}. The frontier (no step has both a lower "
            "AURC and a higher least far AUROC):", "",
            "| step | Spearman pooled | AURC / oracle | least Spearman inside | least AUROC far | least AUROC near |",
            "|---|---|---|---|---|---|"] + [row(p) for p in pareto]


def plot_frontier(points: list[dict], pareto: list[dict], png: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4.5))
    ok = np.array([p["spearman"] >= 0.6 and p["inside"] >= 0.4 for p in points])
    x, y = np.array([p["aurc"] for p in points]), np.array([p["far"] for p in points])
    ax.scatter(x[~ok], y[~ok], s=8, c="0.7", label="Spearman pooled < 0.6 or inside < 0.4")
    ax.scatter(x[ok], y[ok], s=8, c="tab:blue", label="Spearman targets met")
    ax.plot([p["aurc"] for p in pareto], [p["far"] for p in pareto], "k-", lw=1, label="frontier")
    shipped = next(p for p in points if p["step"] == SHIPPED)
    ax.scatter([shipped["aurc"]], [shipped["far"]], s=60, marker="*", c="tab:red", label="shipped: 3 step(0.8, 0.4)")
    ax.axvline(1.5, ls=":", c="k")
    ax.axhline(0.95, ls=":", c="k")
    ax.fill_between([ax.get_xlim()[0], 1.5], 0.95, 1.0, color="tab:green", alpha=0.15, label="issue 26's targets")
    ax.set_xlabel("AURC / oracle (lower: errors ranked better)")
    ax.set_ylabel("least AUROC over the far worlds")
    ax.legend(fontsize=7, loc="lower right")
    ax.set_title("the novelty step: ranking against detection")
    fig.tight_layout()
    Path(png).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def sight_lines(scores: dict, sight: dict) -> list[str]:
    """The near shifts' ceiling (the module's docstring, last paragraph)."""
    lines = ["", "## What a near shift can show", "",
             "| set | states | seeing an added obstacle | AUROC ceiling 0.5 + f/2 | "
             + " | ".join(f"AUROC {e}, seeing / all" for e in ("reference", "heading-free novelty")) + " |",
             "|---|---|---|---|---|---|"]
    for name in NEAR:
        seen = sight[name]
        cells = [f"{auroc(scores[name][e][seen], scores['id'][e]):.3f} / {auroc(scores[name][e], scores['id'][e]):.3f}"
                 for e in ("reference", "heading-free novelty")]
        lines.append(f"| {name} | {seen.size} | {seen.mean():.1%} | {0.5 + seen.mean() / 2:.3f} | " + " | ".join(cells) + " |")
    return lines


def seeds_line(seeds: Seeds) -> str:
    return (f"the expert's runs from seeds {seeds.spawns}-{seeds.spawns + 3}; indoor_0-4 are worlds/generate's "
            f"worlds {seeds.worlds}-{seeds.worlds + 4}; near_0-2 are near shifts {seeds.near}-{seeds.near + 2}; "
            f"the heading-free scale from the training world's runs {seeds.heldout}-{seeds.heldout + 3}")


def cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return f"{line.split(':', 1)[1].strip()}, {os.cpu_count()} cores"
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


if __name__ == "__main__":
    run_study(main, "reference_study")
