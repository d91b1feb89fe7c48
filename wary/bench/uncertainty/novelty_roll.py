"""What if the novelty distance were invariant to small turns? Offline, on wary.bench.uncertainty.dagger_new_world's runs.

    .venv/bin/python -m wary.bench.uncertainty.novelty_roll --out runs/dagger_new_world [--report FILE]

Issue 26 found that a place the robot was taught, seen at a slightly different heading,
counts as unknown: scan-space nearest-neighbour distance is not invariant to pose. Here the
novelty of a scan is the least distance over the scan turned by -R..R beams (its cells of 4
beams rolled by whole cells, so turns are multiples of 4 degrees), its scale refitted the same
way on the model's held-out split, and the reference u rebuilt from each evaluation scan's
recorded gap, MC spread and sensor score (the policy messages) with that novelty. The runs
are not driven again: speed under such a u is not measured here, only the u the arbiter
would have been given on the same states.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from wary.compose import ROOT

ROLLS = (0, 4, 8, 12, 20)       # beams either way (multiples of the 4-beam cell)


def rolled_novelty(index, cells: np.ndarray, beams: int, cell: int = 4) -> np.ndarray:
    """(B,) least novelty distance over the scans' cells rolled by -beams..beams (whole cells)."""
    k = beams // cell
    return np.min([index.distance(np.roll(cells, j, axis=1)) for j in range(-k, k + 1)], axis=0)


def training_data(model_path: Path, phase1: Path):
    """The dataset the model was trained on: phase1 and the labels of every round up to its own."""
    from navpolicy import dataset

    parts = [str(phase1)]
    if model_path.parent.name.startswith("round-"):
        k = int(model_path.parent.name.split("-")[1])
        parts += [str(model_path.parent.parent / f"round-{j}" / "labels.npz") for j in range(1, k + 1)]
    return dataset.load(parts, dataset.ExtractOptions())


def what_if(model_path: Path, recordings: list[Path], phase1: Path) -> dict:
    import torch

    from common.recording import read_messages
    from navpolicy import dataset
    from navpolicy.inference import load
    from navpolicy.reference import ReferenceScales, reference_u
    from navpolicy.training import TrainConfig, held_out
    from navpolicy.uncertainty import scan_cells

    m = load(model_path)
    data = training_data(model_path, phase1)
    config = TrainConfig(**{k: m.card["training"][k] for k in TrainConfig.__dataclass_fields__})
    _, test_idx = held_out(data, config, torch.Generator().manual_seed(config.seed))
    held = scan_cells(data.x[test_idx.numpy()], m.calibration.config.cell)
    rows = []
    for rec in recordings:
        seen = dataset.extract(rec, dataset.ExtractOptions(), m.net.prep, cache=None)
        msgs = {}
        for r in read_messages(rec, "nav/*/policy"):
            msg = r.decode()
            msgs[msg["seq"]] = msg
        keep = [i for i, s in enumerate(seen.seq) if int(s) in msgs and "reference_gap" in msgs[int(s)]]
        cells = scan_cells(seen.x[keep], m.calibration.config.cell)
        ms = [msgs[int(seen.seq[i])] for i in keep]
        rows.append((cells, np.array([[x["reference_gap"], x["u_mc"], x["sensor"], x["u"]] for x in ms])))
    cells = np.concatenate([c for c, _ in rows])
    terms = np.concatenate([t for _, t in rows])
    out = {"scans": len(cells)}
    for beams in ROLLS:
        q = max(float(np.quantile(rolled_novelty(m.novelty, held, beams), 0.9)), 1e-6)
        scales = ReferenceScales(m.reference_scales.gap_at_quantile, m.reference_scales.mc_at_quantile, q,
                                 m.reference_scales.config)
        nov = rolled_novelty(m.novelty, cells, beams)
        u = reference_u(terms[:, 0], terms[:, 1], nov, terms[:, 2], scales)
        out[f"roll {beams}"] = {"novelty_q": q, "novelty_over_q_median": float(np.median(nov / q)),
                                "u_mean": float(u.mean()), "u_high_pct": float(100 * np.mean(u > 0.15)),
                                "u_medium_pct": float(100 * np.mean(u > 0.10))}
    out["recorded_u_mean"] = float(terms[:, 3].mean())
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", default="runs/dagger_new_world", help="wary.bench.uncertainty.dagger_new_world's --out")
    p.add_argument("--report", help="append the markdown table to this file")
    args = p.parse_args(argv)
    out = Path(args.out)
    results = json.loads((out / "results.json").read_text())
    arm = results["arms"]["reference"]
    table = {}
    for label, ev in arm["eval"].items():
        folder = out / "reference" / f"eval-r{label.split()[-1]}"
        recordings = sorted(folder.glob("eval-*/run.mcap"))
        table[label] = what_if(Path(ev["model"]), recordings, ROOT / "data" / "phase1")
        print(label, json.dumps(table[label]), flush=True)
    (out / "novelty_roll.json").write_text(json.dumps(table, indent=1))
    lines = ["", "## What if novelty were invariant to small turns (offline, wary.bench.uncertainty.novelty_roll)", "",
             "| model | turns tried (beams either way) | novelty_q (held-out split) | novelty / q, median | mean u | "
             "% u > 0.10 | % u > 0.15 |", "|---|---|---|---|---|---|---|"]
    for label, t in table.items():
        for beams in ROLLS:
            r = t[f"roll {beams}"]
            lines.append(f"| {label} | {beams} | {r['novelty_q']:.3f} | {r['novelty_over_q_median']:.2f} | "
                         f"{r['u_mean']:.3f} | {r['u_medium_pct']:.0f} | {r['u_high_pct']:.0f} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if args.report:
        with open(args.report, "a") as f:
            f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
