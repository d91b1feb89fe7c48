"""A campaign's drivers beside the scripted expert, world by world: the table docs/driver.md shows.

    .venv/bin/python -m wary.bench.driver_table docs/results/driver/judge/results.csv

The campaign must hold `--policy expert` rows from the same worlds and spawns (the yardstick).
For each driver and world: its mean speed over the expert's from the same spawns (the issue's
target: >= 0.7), collisions, the share of ticks the shield changed (<= 2%), ticks with u above
the matrix's high threshold, the arbiter's recoveries, and the runs that stayed stuck (moved
less than STUCK_BELOW_M in the whole run).
"""
from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path

EXPERT = "policy:expert"
STUCK_BELOW_M = 1.0


def rows_by(path: Path) -> dict:
    """(driver, world) -> that pair's rows, spawn by spawn."""
    out = defaultdict(list)
    with path.open(newline="") as f:
        for row in csv.DictReader(f):
            out[(row["driver"], Path(row["world"]).stem)].append(row)
    return out


def table(path: Path) -> list[str]:
    runs = rows_by(path)
    worlds = sorted({w for _, w in runs})
    drivers = sorted({d for d, _ in runs if d != EXPERT})
    missing = [w for w in worlds if (EXPERT, w) not in runs]
    if missing:
        raise SystemExit(f"driver_table: {path} has no `--policy expert` rows for {', '.join(missing)}")
    lines = ["| driver | world | speed / expert's | collisions | shield changed | u > 0.15 | recoveries | "
             "runs stuck |", "|---|---|---|---|---|---|---|---|"]
    for driver in drivers:
        for world in worlds:
            mine, expert = runs.get((driver, world), []), runs[(EXPERT, world)]
            if not mine:
                continue
            ratio = sum(float(r["mean_speed"]) for r in mine) / sum(float(r["mean_speed"]) for r in expert)
            shield = [float(r["shield_pct"]) for r in mine if r["shield_pct"]]
            lines.append(f"| {Path(driver).name} | {world} | {ratio:.2f} ({len(mine)} runs) | "
                         f"{sum(int(r['collisions']) for r in mine)} | "
                         f"{max(shield):.1f} % at most | "
                         f"{max(float(r['u_high_pct']) for r in mine):.1f} % at most | "
                         f"{sum(int(r['recoveries'] or 0) for r in mine)} | "
                         f"{sum(float(r['distance_m']) < STUCK_BELOW_M for r in mine)} |")
    return lines


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1 or not Path(args[0]).is_file():
        print("usage: python -m wary.bench.driver_table RESULTS.csv (a campaign's, with --policy expert rows)",
              file=sys.stderr)
        return 2
    print("\n".join(table(Path(args[0]))))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
