"""The report of `wary reproduce`: report.md (every table with the seed's value beside ours,
the verdict of each claim), PNG figures and metrics.json.

`write(out, metrics, series)` takes what the study measured and the runs' time series; every
number in the markdown comes from `metrics`, which is written out whole. One function per
table (tables.py) and per figure (figures.py).
"""
from __future__ import annotations

import json
import pickle
from pathlib import Path

from wary.report import figures, tables


def stale_stops(out: Path) -> dict:
    """Stops for a late or unusable input, per run: the one thing that can make a lockstep run
    differ from its rerun (the arbiter's deadline is on the wall clock)."""
    per_run = {}
    for path in sorted(out.glob("**/runs/*/summary.json")):
        stops = json.loads(path.read_text())["figures"].get("stops", {})
        per_run[str(path.parent.relative_to(out))] = stops.get("stale", 0) + stops.get("invalid", 0)
    return {"total": sum(per_run.values()), "runs": len(per_run),
            "runs_with_any": {k: v for k, v in per_run.items() if v}}


def shipped_estimator(out: Path, m: dict) -> str:
    """The u the shipped model's runs computed, as each run's config.json recorded its policy's
    command (compose.yaml's at the time of the run, which a later compose.yaml may not be)."""
    from common.options import from_argv
    from services.policy.config import PolicyConfig

    used = set()
    for world in m["system"]["shipped"].values():
        for run in world["runs"]:
            config = json.loads(((out / run["recording"]).parent / "config.json").read_text())
            policy = next(c for c in config["services"] if "services.policy" in c)
            used.add(from_argv(PolicyConfig, policy[policy.index("services.policy") + 1:])[0].uncertainty)
    return ", ".join(sorted(used))


def write(out: Path, m: dict, series: dict) -> None:
    m["stale_or_invalid_stops"] = stale_stops(out)
    m["system"]["shipped_estimator"] = shipped_estimator(out, m)
    made = figures.all_figures(out, m, series)
    m["figures"] = [name for name, _ in made]
    (out / "metrics.json").write_text(json.dumps(m, indent=1, default=float))
    (out / "report.md").write_text(tables.markdown(m, made))


def rewrite(out: Path) -> None:
    """report.md and the figures again from a finished study's metrics.json and series.pickle."""
    from wary.study.claims import conclude

    with open(out / "series.pickle", "rb") as f:
        series = pickle.load(f)
    m = json.loads((out / "metrics.json").read_text())
    conclude(m)
    write(out, m, series)
