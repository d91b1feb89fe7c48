"""A bench run's record: the versions measured, the targets met, the table printed."""
from __future__ import annotations

import platform
import subprocess

from wary.bench.plan import TARGETS
from wary.bench.stats import value
from wary.compose import ROOT


def versions() -> dict:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for dist in ("torch", "numpy", "eclipse-zenoh", "mujoco", "mcap", "msgpack"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = None
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True).stdout.strip()
        dirty = bool(subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=ROOT,
                                    capture_output=True, text=True).stdout.strip())
        out["wary"] = commit + (" (with uncommitted changes)" if dirty else "")
    except OSError:
        out["wary"] = None
    return out


def _measured(section: dict, figure: str, stat: str):
    f = section.get("figures", {}).get(figure)
    return None if f is None else f.get(stat)


# Each service of a robot-tick in the stack, and the floor's stages that run its code in one
# process (wary/bench/sections/floor.py).
FLOOR_STAGES = {"sim": ("physics_ms", "sensing_ms"), "policy": ("policy_ms",), "safety": ("safety_ms",),
                "arbiter": ("arbiter_ms",)}


def side_by_side(result: dict) -> None:
    """With the floor and the campaign measured in the same run, the campaign's figures against
    the floor's, added to the campaign's section: its aggregate over the floor's ceiling
    (`floor_ratio`), its CPU per robot-tick over the floor's fleet process's
    (`cpu_vs_floor`), and each service's ticking CPU over its stages' in-process cost."""
    floor, campaign = (result["sections"].get(s, {}).get("figures") for s in ("floor", "campaign"))
    if not floor or not campaign:
        return
    added = {"floor_ratio": value(campaign["real_time_factor"]["value"] / floor["aggregate_ceiling_x"]["value"], "x",
                                  note="campaign real_time_factor / floor aggregate_ceiling_x, this run")}
    if "cpu_ms_per_robot_tick" in campaign:
        added["cpu_vs_floor"] = value(campaign["cpu_ms_per_robot_tick"]["value"]
                                      / floor["fleet_ms_per_robot_tick"]["value"], "x",
                                      note="campaign cpu_ms_per_robot_tick / floor fleet_ms_per_robot_tick")
    for service, stages in FLOOR_STAGES.items():
        if f"ticking_ms.{service}" in campaign:
            in_process = sum(floor[s]["median"] for s in stages)
            added[f"ticking_vs_floor.{service}"] = value(campaign[f"ticking_ms.{service}"]["value"] / in_process, "x",
                                                         floor_ms=round(in_process, 3), note=" + ".join(stages))
    campaign.update(added)


def evaluate_targets(result: dict) -> list[dict]:
    out = []
    for section, figure, stat, op, bound, seed in TARGETS:
        if section not in result["sections"]:
            continue
        m = _measured(result["sections"][section], figure, stat)
        met = None if m is None else (m <= bound if op == "<=" else m >= bound)
        out.append({"section": section, "figure": figure, "statistic": stat, "target": f"{op} {bound:g}",
                    "measured": m, "met": met, "seed": seed})
    return out


def _cell(x) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.3g}" if abs(x) < 1000 else f"{x:,.0f}"
    return str(x)


def table(result: dict) -> str:
    targets = {(t["section"], t["figure"]): t for t in result.get("targets", [])}
    rows = ["| section | figure | median / value | p99 | min | max | unit | target | met |",
            "|---|---|---|---|---|---|---|---|---|"]
    for name, section in result["sections"].items():
        if "error" in section:
            rows.append(f"| {name} | error: {section['error']} | | | | | | | |")
            continue
        for fig, f in section["figures"].items():
            t = targets.get((name, fig))
            main = f.get("median", f.get("value"))
            met = "" if t is None else {True: "yes", False: "**no**", None: "-"}[t["met"]]
            rows.append(f"| {name} | {fig} | {_cell(main)} | {_cell(f.get('p99'))} | {_cell(f.get('min'))} | "
                        f"{_cell(f.get('max'))} | {f.get('unit', '')} | {t['target'] if t else ''} | {met} |")
    load = result["machine"]["load_at_start"]
    rows.append(f"\n{result['machine']['cpu']}, {result['machine']['cores']} cores; load average at start "
                f"{load[0]:.2f} / {load[1]:.2f} / {load[2]:.2f}" + (" (shared machine)" if result["shared"] else ""))
    return "\n".join(rows)
