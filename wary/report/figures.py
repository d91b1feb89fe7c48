"""The report's figures: one function per figure, each returning (file, caption)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from common.contract import DEFAULT_WORLD as TB3
from common.contract import U_HIGH, U_MEDIUM
from wary.study import seed
from wary.study.phases import SEED_ABLATIONS
from wary.study.questions import Q1_ARMS, asked_estimators
from wary.study.seed import U_GATE
from wary.study.statistics import mean_ci

WORLD_ORDER = ("empty", "house", TB3)


def _plt():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _save(fig, out: Path, name: str, caption: str) -> tuple[str, str]:
    fig.tight_layout()
    fig.savefig(out / name, dpi=90)
    _plt().close(fig)
    return name, caption


def _bars(ax, labels: list[str], groups: dict[str, list[list]], seed_values: list | None = None) -> None:
    """Bars of the mean per label and group, whiskers the 95% interval; seed values as black marks."""
    width = 0.8 / max(1, len(groups))
    for k, (group, values) in enumerate(groups.items()):
        cis = [mean_ci(v) for v in values]
        means = np.array([c["mean"] if c["mean"] is not None else np.nan for c in cis])
        err = np.array([[c["mean"] - c["lo"], c["hi"] - c["mean"]] if c["lo"] is not None else [0, 0] for c in cis]).T
        ax.bar(np.arange(len(labels)) + (k - (len(groups) - 1) / 2) * width, means, width, yerr=err, capsize=2,
               label=group)
    if seed_values is not None:
        ax.scatter(np.arange(len(labels)), [np.nan if v is None else v for v in seed_values], marker="_", s=300,
                   color="k", zorder=5, label="seed")
    ax.set_xticks(range(len(labels)), labels, fontsize=7)


def demonstrations(out: Path, m: dict, series: dict):
    plt = _plt()
    fig, axes = plt.subplots(1, len(m["regimes"]), figsize=(5 * len(m["regimes"]), 4.5), squeeze=False)
    for ax, g in zip(axes[0], m["regimes"]):
        for k in range(len(m["reps"][g][0]["phase1"]["collect"]["runs"])):
            o = series[f"{g}/0/expert-{k}"]["odom"]
            ax.plot(o[:, 1], o[:, 2], lw=0.8)
            ax.plot(o[:1, 1], o[:1, 2], "ko", ms=3)
        for s in m["reps"][g][0]["phase2.5"]["starts"]:
            x, y, _ = (float(v) for v in s["spawn"].split(","))
            ax.plot(x, y, "r^", ms=6)
        ax.set_aspect("equal")
        ax.set_title(f"{g}: Phase 1 demonstrations (dots), targeted starts (red)", fontsize=8)
    return _save(fig, out, "fig01_demonstrations.png",
                 "Repetition 0: each regime's Phase 1 demonstrations and the starts of its targeted DAgger drives.")


def u_over_time(out: Path, m: dict, series: dict):
    plt = _plt()
    fig, axes = plt.subplots(len(m["regimes"]), 1, figsize=(8, 2.8 * len(m["regimes"])), squeeze=False)
    for ax, g in zip(axes[:, 0], m["regimes"]):
        for name, label in ((f"p2-{TB3}-0", "Phase 2 (before DAgger)"), (f"p25-{TB3}-0", "Phase 2.5 (after)")):
            s = series[f"{g}/0/{name}"]["policy"]
            ax.plot(s[:, 1], s[:, 4], lw=0.8, label=label)
        for t, style in ((U_MEDIUM, "--"), (U_HIGH, "-."), (U_GATE, ":")):
            ax.axhline(t, color="k", ls=style, lw=0.7)
        ax.set_ylabel("u")
        ax.set_title(f"{g}, repetition 0, same spawn", fontsize=8)
        ax.legend(fontsize=7)
    axes[-1, 0].set_xlabel("sim time (s)")
    return _save(fig, out, "fig02_u_over_time.png",
                 "MC-dropout u before and after the seed's DAgger (lines: 0.10, 0.15 and the 0.20 gate).")


def paired_changes(out: Path, m: dict, series: dict):
    plt = _plt()
    keys = (("u_mean", "mean u"), ("u_high_pct", "% high u"), ("mean_final_speed", "final speed (m/s)"))
    fig, axes = plt.subplots(1, len(keys), figsize=(12, 3.5))
    for ax, (key, title) in zip(axes, keys):
        for k, g in enumerate(m["regimes"]):
            for r in m["reps"][g]:
                b, a = r["phase2"]["table"][key]["mean"], r["phase2.5"]["table"][key]["mean"]
                ax.plot([2 * k, 2 * k + 1], [b, a], "o-", color=f"C{k}", alpha=0.7)
        row = {"u_mean": "mean u", "u_high_pct": "% high u (u > 0.15)", "mean_final_speed": "final speed (m/s)"}[key]
        ax.plot([0, 1], [seed.seed("3", row, 0), seed.seed("3", row, 1)], "k--", lw=1, label="seed")
        ax.set_xticks(range(2 * len(m["regimes"])), [f"{g}\n{ph}" for g in m["regimes"] for ph in ("P2", "P2.5")],
                      fontsize=7)
        ax.set_title(title, fontsize=9)
        ax.legend(fontsize=7)
    return _save(fig, out, "fig03_dagger_paired.png",
                 "Table 3's change per repetition (one line each), both regimes; dashed: the seed's before and after.")


def multi_environment(out: Path, m: dict, series: dict):
    plt = _plt()
    keys = (("u_mean", "mean u"), ("u_high_pct", "% high u"), ("mean_final_speed", "final speed (m/s)"), ("mean_risk", "risk"))
    fig, axes = plt.subplots(1, len(keys), figsize=(14, 3.4))
    for ax, (key, row) in zip(axes, keys):
        groups = {g: [[r["multi_env"][w]["table"][key]["mean"] for r in m["reps"][g]] for w in WORLD_ORDER]
                  for g in m["regimes"]}
        _bars(ax, list(WORLD_ORDER), groups, [seed.seed("5", w, row) for w in WORLD_ORDER])
        ax.set_title(row, fontsize=9)
    axes[0].legend(fontsize=7)
    return _save(fig, out, "fig04_multi_environment.png",
                 "Table 5: the Phase 2.5 model in three worlds, mean and 95% interval over repetitions; black: the seed.")


def ablation(out: Path, m: dict, series: dict):
    plt = _plt()
    names = [n for n, *_ in SEED_ABLATIONS]
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.6))
    for ax, (key, row) in zip(axes, (("mean_final_speed", "final speed (m/s)"), ("speed_reduction_pct", "speed reduction (%)"))):
        groups = {g: [[r["ablation"][n]["table"][key]["mean"] for r in m["reps"][g]] for n in names] for g in m["regimes"]}
        _bars(ax, [n.replace(" + ", "+\n").replace(" DAgger", "\nDAgger") for n in names], groups,
              [seed.seed("6", n, row) for n in names])
        ax.set_title(row, fontsize=9)
    axes[0].legend(fontsize=7)
    return _save(fig, out, "fig05_ablation.png", "Table 6: the five configurations, mean and 95% interval; black: the seed.")


def q1_labels(out: Path, m: dict, series: dict):
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 3.4))
    groups = {g: [[r["q1"]["arms"][a]["held_out_mse"] for r in m["reps"][g]] for a in Q1_ARMS] for g in m["regimes"]}
    _bars(ax, list(Q1_ARMS), groups)
    ax.set_ylabel("MSE vs expert on Phase 4 states")
    ax.legend(fontsize=7)
    return _save(fig, out, "fig06_q1_labels.png", "Q1: held-out error by the labels DAgger added (mean, 95% interval).")


def q2_sources(out: Path, m: dict, series: dict):
    plt = _plt()
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.4))
    for ax, key in zip(axes, ("auroc_house_vs_tb3", "auroc_empty_vs_tb3")):
        asked = asked_estimators(m)
        groups = {g: [[r["q2"]["sources"][e][key] for r in m["reps"][g]] for e in asked] for g in m["regimes"]}
        _bars(ax, asked, groups)
        ax.axhline(0.5, color="k", ls=":", lw=0.8)
        ax.set_title(key.replace("_", " "), fontsize=9)
    axes[0].legend(fontsize=7)
    return _save(fig, out, "fig07_q2_sources.png", "Q2: how well each estimator tells an unseen world's states apart (0.5: chance).")


FIGURES = (demonstrations, u_over_time, paired_changes, multi_environment, ablation, q1_labels, q2_sources)


def all_figures(out: Path, m: dict, series: dict) -> list[tuple[str, str]]:
    return [f(out, m, series) for f in FIGURES]
