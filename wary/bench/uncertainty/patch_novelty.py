"""A local detector for near shifts: the scan's least familiar arc, not the whole scan (issue 26).

    OPENBLAS_NUM_THREADS=1 .venv/bin/python -m wary.bench.uncertainty.patch_novelty --model M \
        --out docs/results/uncertainty/patch_novelty.md [--judge]

OPENBLAS_NUM_THREADS=1 as the services run numpy (services/__init__.py): a scan's product is
too small to split, and on two threads, with the other core busy, it ran several times slower.

A near shift (reference_study's near_K: the training world with a box, a cylinder and a box
added) changes a few of a scan's 90 cells; a nearest-neighbour distance over the whole scan
moves little for them. Patch novelty (after PatchCore, Roth et al. 2022, for images): every
arc of W consecutive cells of every training scan (all 90 starting cells: a taught place seen
at another heading gives the same arcs) is a bank; a scan's arcs (every second starting
cell) each take their distance to the nearest arc of the bank, and the scan scores the
largest, over its 90th percentile on the training world's held-out runs, as the heading-free
novelty is scaled. The bank is the model file's novelty reference cells' (its training
scans') arcs, one kept of those that round to the same point of a GRID grid (consecutive
scans give near-copies: 151,470 arcs of 4 cells become 22,840 for seed-phase2.5.pt).

On reference_study's sets (its state sets and seeds, `--judge` its sets never used before):
each detector's AUROC against id, far (least over the unfamiliar worlds) and near (each
shift, and its states that see an added obstacle), its cost per scan; then the step of the
shipped u (max(gap, mc) + HEIGHT step(START, WIDTH), reference_study's grid) on the patch
novelty and on the larger of the two novelties: how many steps keep issue 26's ranking
targets, and the best far and near AUROC among them.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import time

import numpy as np

from wary.bench.uncertainty.reference_study import (
    JUDGE,
    NEAR,
    UNFAMILIAR,
    Seeds,
    cpu_model,
    drive_sets,
    frontier,
    meets_ranking,
    run_study,
    score_sets,
    seeds_line,
    study_predictor,
    write_report,
)
from wary.calibrate import auroc

WIDTHS = (3, 4, 6)        # arc widths tried, in cells (4 beams each: 12, 16 and 24 degrees)
GRID = 0.02               # the bank keeps one arc a cube of this side (cells are ranges / 3.5 m)
QUERY_STRIDE = 2          # a scan's arcs start every second cell
CHUNK = 4096              # arcs a distance product takes at once


def arcs(cells: np.ndarray, width: int, stride: int = 1) -> np.ndarray:
    """(B, D / stride, width): every arc of `width` consecutive cells of each scan, round the ring."""
    d = cells.shape[1]
    index = (np.arange(0, d, stride)[:, None] + np.arange(width)[None, :]) % d
    return np.asarray(cells, dtype=np.float32)[:, index]


class PatchNovelty:
    """The largest distance of a scan's arcs to their nearest arcs of the training scans'."""

    def __init__(self, training_cells: np.ndarray, width: int, grid: float | None = GRID):
        every = arcs(training_cells, width).reshape(-1, width)
        if grid:
            _, kept = np.unique(np.round(every / grid).astype(np.int32), axis=0, return_index=True)
            every = every[np.sort(kept)]
        self.width = width
        self.bank = every
        self._bank_t = np.ascontiguousarray(every.T)     # the product's operand, laid out once
        self._norms = (self.bank ** 2).sum(axis=1)

    def distance(self, cells: np.ndarray) -> np.ndarray:
        """(B,) each scan's least familiar arc's distance to the bank."""
        query = arcs(cells, self.width, QUERY_STRIDE)
        flat = query.reshape(-1, self.width)
        nearest = np.empty(len(flat), np.float32)
        for s in range(0, len(flat), CHUNK):
            x = flat[s:s + CHUNK]
            sq = (x ** 2).sum(axis=1)[:, None] - 2.0 * x @ self._bank_t + self._norms[None, :]
            nearest[s:s + CHUNK] = np.sqrt(np.maximum(sq.min(axis=1), 0.0))
        return nearest.reshape(len(query), -1).max(axis=1).astype(np.float64)


def detectors_of(model, sets: dict, terms: dict) -> tuple[dict, dict, dict]:
    """Each detector's score by set (on its scale), each arc width's ms a scan and bank size."""
    from common.robot import RANGE_MIN
    from navpolicy.preprocess import preprocess
    from navpolicy.uncertainty import scan_cells

    cells = {n: scan_cells(preprocess(s[0], RANGE_MIN, model.net.prep), model.calibration.config.cell)
             for n, s in sets.items()}
    detectors = {"heading-free novelty (the shipped step's)": {n: free for n, (_, free) in terms.items()}}
    costs, banks = {}, {}
    for width in WIDTHS:
        patch = PatchNovelty(model.novelty.reference, width)
        raw = {n: patch.distance(c) for n, c in cells.items()}
        t = time.perf_counter()
        for row in cells["id"][:200]:                        # one scan at a time, as the policy gets them
            patch.distance(row[None])
        costs[width] = (time.perf_counter() - t) * 1e3 / 200
        banks[width] = len(patch.bank)
        scale = float(np.quantile(raw["heldout"], 0.9))
        detectors[f"patch novelty, arcs of {width} cells"] = {n: raw[n] / scale for n in terms}
        print(f"arcs of {width}: {costs[width]:.2f} ms a scan", file=sys.stderr)
    chosen = f"patch novelty, arcs of {WIDTHS[1]} cells"
    detectors[f"the larger of the two, {WIDTHS[1]} cells"] = {
        n: np.maximum(detectors["heading-free novelty (the shipped step's)"][n], detectors[chosen][n]) for n in terms}
    return detectors, costs, banks


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--model", required=True, help="a model file with a reference network (as reference_study)")
    p.add_argument("--out", required=True, help="the markdown report to write")
    p.add_argument("--judge", action="store_true", help="reference_study's sets never used before")
    args = p.parse_args()
    predictor = study_predictor(p, args.model, args.out)
    model = predictor.model
    seeds = JUDGE if args.judge else Seeds()
    sets, sight = drive_sets(seeds)
    _, errors, terms = score_sets(predictor, sets)
    detectors, costs, banks = detectors_of(model, sets, terms)

    lines = ["# Patch novelty: a local detector for near shifts", "",
             f"`OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', '(unset)')} .venv/bin/python -m "
             f"wary.bench.uncertainty.patch_novelty --model {args.model} --out {args.out}"
             f"{' --judge' if args.judge else ''}` on {cpu_model()}, {platform.machine()}; model `{model.name}`; "
             f"banks of {', '.join(f'{banks[w]} arcs of {w} cells' for w in WIDTHS)} from its "
             f"{len(model.novelty.reference)} training scans' (one a {GRID} cube); "
             f"sets: {seeds_line(seeds)}.", "",
             "Targets (issue 26): AUROC >= 0.95 far, >= 0.90 near; with the ranking kept (Spearman >= 0.6 pooled, "
             ">= 0.4 inside each unfamiliar world, AURC <= 1.5x the oracle's).", "",
             "| detector | least AUROC far | " + " | ".join(f"AUROC {n} (seeing)" for n in NEAR)
             + " | ms a scan | steps keeping the ranking / of 378 | among them: best far, best near, both met |",
             "|---|---|" + "---|" * len(NEAR) + "---|---|---|"]
    for name, score in detectors.items():
        far = min(auroc(score[n], score["id"]) for n in UNFAMILIAR)
        near = [f"{auroc(score[n], score['id']):.3f} ({auroc(score[n][sight[n]], score['id']):.3f})" for n in NEAR]
        width = next((w for w in WIDTHS if f"arcs of {w} cells" in name), None)
        cost = f"{costs[width]:.2f}" if width else ("-" if "larger" not in name else f"{costs[WIDTHS[1]]:.2f} more")
        points = frontier({n: (e, score[n]) for n, (e, _) in terms.items()}, errors)
        ok = [q for q in points if meets_ranking(q)]
        both = sum(q["far"] >= 0.95 and q["near"] >= 0.90 for q in ok)
        best = (f"{max(q['far'] for q in ok):.3f}, {max(q['near'] for q in ok):.3f}, {both}" if ok else "none")
        lines.append(f"| {name} | {far:.3f} | " + " | ".join(near) + f" | {cost} | {len(ok)} | {best} |")
    lines += ["", "Seeing: the shift's states with a beam on an added obstacle within the LiDAR's range "
                  "(reference_study's `sees_added`). ms a scan: the arcs' distances alone, one scan at a time "
                  "(200 of id); the shipped u's novelty is not counted."]
    write_report(args.out, lines)
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    run_study(main, "patch_novelty")
