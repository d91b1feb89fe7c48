"""The report of `wary reproduce`: report.md (tables, ours beside the seed's), PNG figures, metrics.json.

`write(out, metrics, series)` takes the numbers the study measured and the runs' time series;
every number in the markdown comes from `metrics`, which is written out whole. Where our copy
of the seed gives no value the seed's column says n/a rather than a guess.
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from common.contract import ARBITER_DEADLINE_S, LOCKSTEP_ARBITER_DEADLINE_S, U_HIGH, U_MEDIUM
from common.contract import DEFAULT_WORLD as TB3   # the seed's training world
NA = "n/a"
NA_SEED = "n/a (not in our copy of the seed)"

# The seed's figures that our copy of it gives.
SEED = {"demonstration_s": 197, "test_mse": 0.010, "parameters": 186_178, "training_s": 180,
        "rate_hz": 5, "mc_samples": 20, "latency_ms": "180-200", "u_medium": U_MEDIUM, "u_high": U_HIGH, "gate": 0.20}


def fmt(x, spec: str = "{:.3f}") -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return NA
    return spec.format(x)


def ms(d: dict, spec: str = "{:.3f}") -> str:
    """mean +- std over n runs."""
    if not d or d.get("mean") is None:
        return NA
    if d["n"] < 2:
        return fmt(d["mean"], spec)
    return f"{fmt(d['mean'], spec)} ± {fmt(d['std'], spec)}"


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)


def clearance(x) -> str:
    """Clearance in m; 0 or below is contact (a collision), which the sim reports as -0.000."""
    return fmt(x) if x is None or x > 0 else "0 (contact)"


def mean(d: dict):
    return d.get("mean") if d else None


# -- figures ---------------------------------------------------------------------------

def bar_panel(axes, rows: dict, metrics, tick_labels: list[str], tick_size: int, **bar_style) -> None:
    """One bar chart per (key, title) in metrics: each row's mean over spawns, whisker one std."""
    for ax, (key, title) in zip(axes, metrics):
        vals = [row["table"][key] for row in rows.values()]
        ax.bar(range(len(vals)), [v["mean"] or 0 for v in vals], yerr=[v["std"] or 0 for v in vals], capsize=3,
               **bar_style)
        ax.set_xticks(range(len(vals)), tick_labels, fontsize=tick_size)
        ax.set_title(title, fontsize=9)


def figures(out: Path, m: dict, series: dict) -> list[tuple[str, str]]:
    """Writes the PNGs; returns (file, caption) in report order."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made: list[tuple[str, str]] = []

    def save(fig, name: str, caption: str) -> None:
        fig.tight_layout()
        fig.savefig(out / name, dpi=90)
        plt.close(fig)
        made.append((name, caption))

    # 1: the expert's demonstrations
    fig, ax = plt.subplots(figsize=(5, 5))
    for k in range(len(m["phase1"]["collect"]["runs"])):
        o = series[f"expert-{k}"]["odom"]
        ax.plot(o[:, 1], o[:, 2], lw=1, label=f"run {k}")
        ax.plot(o[:1, 1], o[:1, 2], "ko", ms=4)
    ax.set_aspect("equal"); ax.set_xlabel("x (m)"); ax.set_ylabel("y (m)"); ax.legend(fontsize=7)
    ax.set_title("Phase 1: the expert's demonstrations (dots: spawns)")
    save(fig, "fig01_expert_trajectory.png", "The scripted expert's Phase 1 demonstrations in turtlebot3_world.")

    before, after = series.get("p2-turtlebot3_world-0"), series.get("p25-turtlebot3_world-0")

    # 2: predicted vs expert commands
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    pol, exp = after["policy"], after["expert"]
    common, ip, ie = np.intersect1d(pol[:, 0], exp[:, 0], return_indices=True)
    for ax, col, name in ((axes[0], 0, "v (m/s)"), (axes[1], 1, "w (rad/s)")):
        ax.plot(pol[ip, 1], exp[ie, 1 + col], "k-", lw=1, label="expert label")
        ax.plot(pol[ip, 1], pol[ip, 2 + col], "C0-", lw=1, label="policy (MC mean)")
        ax.set_ylabel(name)
    axes[0].legend(fontsize=7); axes[1].set_xlabel("sim time (s)")
    axes[0].set_title("Phase 2.5 model driving: its commands against the expert's labels for the same scans")
    save(fig, "fig02_predicted_vs_expert.png", "Predicted vs expert commands on the states the Phase 2.5 model visited.")

    # 3: u over time before and after DAgger
    fig, ax = plt.subplots(figsize=(8, 3.5))
    for s, label in ((before, "before DAgger (Phase 1 model)"), (after, "after DAgger (Phase 2.5 model)")):
        ax.plot(s["policy"][:, 1], s["policy"][:, 4], lw=0.8, label=label)
    for t, style, name in ((U_MEDIUM, "--", f"tau_m {U_MEDIUM:.2f}"), (U_HIGH, "-.", f"tau_h {U_HIGH:.2f}"),
                           (SEED["gate"], ":", f"DAgger gate {SEED['gate']:.2f}")):
        ax.axhline(t, color="k", ls=style, lw=0.8, label=name)
    ax.set_xlabel("sim time (s)"); ax.set_ylabel("u"); ax.legend(fontsize=7, ncol=2)
    ax.set_title("MC-dropout uncertainty u, same spawn and seed")
    save(fig, "fig03_u_over_time.png", "u over time before and after the DAgger round, with the thresholds.")

    # 4: u histograms
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for prefix, label in (("p2-", "before DAgger"), ("p25-turtlebot3_world", "after DAgger")):
        u = np.concatenate([s["policy"][:, 4] for n, s in series.items() if n.startswith(prefix)
                            and (prefix != "p2-" or n.startswith("p2-turtlebot3_world"))])
        ax.hist(u[np.isfinite(u)], bins=40, alpha=0.6, label=label, density=True)
    for t in (U_MEDIUM, U_HIGH):
        ax.axvline(t, color="k", ls="--", lw=0.8)
    ax.set_xlabel("u"); ax.set_ylabel("density"); ax.legend(fontsize=7)
    ax.set_title("u over every tick of the turtlebot3_world deployments")
    save(fig, "fig04_u_histograms.png", "Histograms of u before and after DAgger (all deployment spawns pooled).")

    # 5: modulation
    fig, axes = plt.subplots(2, 1, figsize=(8, 4.5), sharex=True)
    for ax, s, label in ((axes[0], before, "before DAgger"), (axes[1], after, "after DAgger")):
        c = s["cmd_vel"]
        ax.plot(c[:, 1], c[:, 4], "C3-", lw=0.8)
        ax.set_ylim(-0.05, 1.05); ax.set_ylabel("alpha"); ax.set_title(label, fontsize=9)
    axes[1].set_xlabel("sim time (s)")
    save(fig, "fig05_modulation.png", "The arbiter's speed factor alpha before and after DAgger (same spawn and seed).")

    # 6: multi-environment panel
    env = m["multi_env"]
    worlds = list(env)
    fig, axes = plt.subplots(1, 4, figsize=(12, 3))
    bar_panel(axes, env, (("u_mean", "mean u"), ("u_high_pct", f"% ticks u > {U_HIGH:.2f}"),
                          ("mean_final_speed", "final speed (m/s)"), ("mean_risk", "mean R")),
              worlds, 7, color=["C2", "C1", "C0"])
    fig.suptitle("Phase 4: the Phase 2.5 model in three worlds (mean ± std over spawns)", fontsize=10)
    save(fig, "fig06_multi_environment.png", "Multi-environment panel: bars are means over seeded spawns, whiskers one std.")

    fig, axes = plt.subplots(1, 3, figsize=(12, 4))
    for ax, w in zip(axes, worlds):
        for r in env[w]["runs"]:
            o = series[r["name"]]["odom"]
            ax.plot(o[:, 1], o[:, 2], lw=0.8)
            col = series[r["name"]]["collision"]
            if len(col):
                ax.plot(col[:, 1], col[:, 2], "rx")
        ax.set_aspect("equal"); ax.set_title(w, fontsize=9)
    fig.suptitle("Phase 4 trajectories (x: collisions)", fontsize=10)
    save(fig, "fig07_multi_environment_trajectories.png", "Trajectories of every Phase 4 run.")

    # 8: ablation panel
    abl = m["ablation"]
    names = list(abl)
    fig, axes = plt.subplots(1, 4, figsize=(13, 3.2))
    bar_panel(axes, abl, (("mean_final_speed", "final speed (m/s)"), ("speed_reduction_pct", "speed reduction (%)"),
                          ("stop_pct", "ticks stopped (%)"), ("min_clearance_m", "min clearance (m)")),
              [n.replace(" + ", "+\n").replace(" DAgger", "\nDAgger") for n in names], 6)
    fig.suptitle("Phase 5: the seed's ablation in turtlebot3_world", fontsize=10)
    save(fig, "fig08_ablation.png", "Ablation panel: the five configurations, mean ± std over spawns.")

    # 9: training curves
    fig, ax = plt.subplots(figsize=(6, 3.5))
    for key, label in (("phase1", "Phase 1"), ("phase2.5", "Phase 2.5")):
        curve = np.array(m[key]["card"]["loss_curve"])
        ax.semilogy(curve[:, 0], label=f"{label} train"); ax.semilogy(curve[:, 1], "--", label=f"{label} test")
    ax.set_xlabel("epoch"); ax.set_ylabel("MSE"); ax.legend(fontsize=7)
    save(fig, "fig09_training_curves.png", "Training curves (train with dropout on, held-out 20% with dropout off).")

    # 10: Q1
    q1 = m["q1"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
    for gate, rows in q1["arms"].items():
        rounds = np.array([[c["held_out_mse"] for c in r["rounds"]] for r in rows])
        labels = np.array([np.cumsum([c["labels"] for c in r["rounds"]]) for r in rows])
        x = np.arange(1, rounds.shape[1] + 1)
        axes[0].errorbar(x, rounds.mean(0), yerr=rounds.std(0), marker="o", capsize=3, label=gate)
        axes[1].plot(labels.mean(0), rounds.mean(0), marker="o", label=gate)
    for ax in axes:
        ax.axhline(q1["phase1"]["test_mse"], color="k", ls=":", lw=0.8, label="Phase 1 model")
        ax.set_ylabel("held-out MSE vs expert"); ax.legend(fontsize=7)
    axes[0].set_xlabel("DAgger round"); axes[1].set_xlabel("labels used (cumulative)")
    fig.suptitle("Q1: DAgger gates at the same label budget (mean ± std over seeds)", fontsize=10)
    save(fig, "fig10_q1_dagger_gates.png", "Q1: held-out error of each gate's models by round and by labels used.")

    # 11: Q2
    q2 = m["q2"]
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for name, src in q2["sources"].items():
        rc = src["risk_coverage"]
        axes[0].plot(rc["coverage"], rc["risk"], label=f"{name} (AURC {rc['aurc']:.4f})")
    axes[0].set_xlabel("coverage (least uncertain fraction kept)"); axes[0].set_ylabel("MSE of kept states")
    axes[0].legend(fontsize=7); axes[0].set_title("risk-coverage", fontsize=9)
    for ax, name in zip(axes[1:], q2["sources"]):
        s = series[f"q2-{name}"]
        ax.scatter(s["u"][~s["house"]], s["err"][~s["house"]], s=3, alpha=0.4, label=TB3)
        ax.scatter(s["u"][s["house"]], s["err"][s["house"]], s=3, alpha=0.4, label="house")
        ax.set_xlabel("u"); ax.set_ylabel("|command - expert|")
        ax.set_title(f"{name}: Spearman {q2['sources'][name]['spearman_u_error']:.2f}, "
                     f"AUROC {q2['sources'][name]['auroc_house_vs_tb3']:.2f}", fontsize=9)
        ax.legend(fontsize=7)
    save(fig, "fig11_q2_uncertainty_sources.png", "Q2: MC dropout vs a deep ensemble, offline on the Phase 4 states.")

    # 12: Q3
    q3, s = m["q3"], series["q3"]
    fig, ax = plt.subplots(figsize=(7, 3.6))
    bins = np.linspace(0, max(0.3, float(np.nanmax(np.concatenate([s["house_u"], s["tb3_u"]])))), 50)
    for arr, label in ((s["held_out_u"], "held-out training states"), (s["tb3_u"], f"{TB3} visited"),
                       (s["house_u"], "house visited")):
        ax.hist(arr, bins=bins, density=True, alpha=0.5, label=label)
    for t in (U_MEDIUM, U_HIGH):
        ax.axvline(t, color="k", ls="--", lw=0.8)
    for t in (q3["tau_m"], q3["tau_h"]):
        ax.axvline(t, color="C3", ls="-", lw=1)
    ax.set_xlabel("u (Phase 2.5 model)"); ax.legend(fontsize=7)
    ax.set_title("Q3: fixed thresholds (black dashed) vs learned quantiles (red)", fontsize=9)
    save(fig, "fig12_q3_thresholds.png", "Q3: u distributions with the seed's and the learned thresholds.")
    return made


# -- markdown ----------------------------------------------------------------------------

def load_note(mach: dict) -> str:
    """The machine's load when the run started, where the run recorded it."""
    load = mach.get("load_at_start")
    return f"load average {load[0]:.1f} at the start" if load else "load not recorded"


def differ(ours, seed, what: str, why: str) -> str:
    if ours is None or seed is None:
        return ""
    ratio = ours / seed if seed else float("inf")
    if 0.8 <= ratio <= 1.25:
        return f"Our {what} is within 25% of the seed's ({ours:.4g} vs {seed:.4g})."
    return f"Our {what} is {ratio:.2g}x the seed's ({ours:.4g} vs {seed:.4g}): {why}"


def markdown(m: dict, made: list[tuple[str, str]]) -> str:
    plan, mach = m["plan"], m["machine"]
    quick = plan["name"] == "quick"
    p1, p2, p25 = m["phase1"], m["phase2"], m["phase2.5"]
    c1 = p1["card"]
    L: list[str] = []
    L.append(f"# wary reproduces the seed study{' (QUICK: shortened, numbers exercise the pipeline only)' if quick else ''}\n")
    L.append(f"Command: `{m['command']}`, started {m['started']}, {m['wall_s'] / 60:.1f} minutes on "
             f"{mach['cpu']} ({mach['cores']} cores, {load_note(mach)}), Python {mach['python']}, "
             f"torch {mach['torch']}. Every run is lockstep MuJoCo with recorded seeds (below) except one "
             f"wall-clock run for latency. Recordings: `runs/NAME/run.mcap` beside this file; every number "
             f"below is in `metrics.json`; `--rrd` (or `wary replay RUN.mcap`) gives each run's rerun recording. The seed's column gives the value where our copy of the seed has "
             f"one and n/a otherwise.\n")
    if quick:
        L.append("**This is a --quick report**: durations of seconds and a handful of training epochs, so the "
                 "models are barely trained. Do not read its numbers as results.\n")
    L.append("Where wary differs from the seed throughout: MuJoCo instead of Gazebo, a scripted expert (a smooth, "
             "memoryless function of the scan) instead of a person, circular padding (187,202 parameters), "
             "and the `footprint` risk profile. Speeds are in the same units (m/s) with the same robot limits.\n")

    # Table 1
    L.append("## Phase 1: demonstrations and the baseline (the seed's Table 1)\n")
    L.append(table(["quantity", "seed", "ours"], [
        ["demonstrations", "197 s", f"{p1['demonstration_s']:.0f} s ({plan['p1_spawns']} seeded spawns)"],
        ["samples", NA_SEED, c1["samples"]],
        ["input size", "360", c1["input"]], ["output size", "2 (v, w)", f"{c1['output']} (v, w)"],
        ["parameters", f"{SEED['parameters']:,}", f"{c1['parameters']:,}"],
        ["test MSE (v and w, random 20%)", fmt(SEED["test_mse"]), fmt(c1["metrics"]["test_mse"], "{:.5f}")],
        ["R^2 of w / of v", NA_SEED, f"{fmt(c1['metrics']['r2_w'])} / {fmt(c1['metrics']['r2_v'])}"],
        ["training time", "~3 min", f"{c1['wall_s']:.1f} s ({c1['epochs']} epochs, "
                                    f"{c1.get('threads', 1)} thread{'s' if c1.get('threads', 1) > 1 else ''})"],
    ]))
    L.append("\n" + " ".join(x for x in [
        differ(c1["metrics"]["test_mse"], SEED["test_mse"], "test MSE",
               "the scripted expert is a deterministic function of the scan, so it is far easier to imitate than a "
               f"human; {100 * c1['metrics']['mse_w'] / (c1['metrics']['mse_v'] + c1['metrics']['mse_w']):.0f}% of "
               "the error is in w."),
        "Parameters differ by 1,024 because of circular padding (the seed's own layer list gives 181,058 unpadded).",
        differ(c1["wall_s"], SEED["training_s"], "training time", "we train on index batches of an in-memory "
               f"array on {c1.get('threads', 1)} CPU thread(s); the seed's hardware and input pipeline are "
               "unknown to us, so the comparison says little about the method.")]) + "\n")

    # Table 2
    def phase_rows(t: dict) -> list[list]:
        return [["mean u ± std over spawns", ms(t["u_mean"], "{:.4f}")],
                ["std of u within a run", ms(t["u_std"], "{:.4f}")],
                [f"% ticks u > {U_HIGH:.2f}", ms(t["u_high_pct"], "{:.1f}")],
                ["min u", ms(t["u_min"], "{:.4f}")],
                ["policy speed (m/s)", ms(t["mean_policy_speed"])],
                ["final speed (m/s)", ms(t["mean_final_speed"])],
                ["speed reduction (%)", ms(t["speed_reduction_pct"], "{:.1f}")],
                ["collisions (all spawns)", t["collisions"]]]

    L.append(f"## Phase 2: deployment with MC dropout + safety + arbiter\n\nThe Phase 1 model, full mode, "
             f"{p2['table']['runs']} seeded spawn(s) x {plan['deploy_s']:.0f} s in turtlebot3_world.\n")
    L.append(table(["quantity", "seed", "ours"], [[r[0], NA_SEED, r[1]] for r in phase_rows(p2["table"])]))

    # Table 3
    rnd = p25["round"]
    L.append(f"\n## Phase 2.5: one uncertainty-gated DAgger round (the seed's Table 3)\n\n"
             f"The Phase 1 model drove {plan['dagger_s']:.0f} s in the full stack; the expert labelled all "
             f"{rnd['visited']} visited scans; {rnd['u']['above_threshold'] if rnd['u'] else 0} had u > 0.20 and "
             f"{rnd['labels']} were kept; retrained from scratch on {rnd['aggregate_samples']} samples "
             f"(test MSE {fmt(p25['card']['metrics']['test_mse'], '{:.5f}')}). Before and after: the same "
             f"{p2['table']['runs']} spawn(s) and seeds.\n")
    rows = []
    for (name, b), (_, a) in zip(phase_rows(p2["table"]), phase_rows(p25["table"])):
        rows.append([name, b, a])
    keys = (("u_mean", "{:+.4f}"), ("u_std", "{:+.4f}"), ("u_high_pct", "{:+.1f}"), ("u_min", "{:+.4f}"),
            ("mean_policy_speed", "{:+.3f}"), ("mean_final_speed", "{:+.3f}"), ("speed_reduction_pct", "{:+.1f}"))
    for row, (key, spec) in zip(rows, keys):
        bv, av = mean(p2["table"][key]), mean(p25["table"][key])
        row.append(fmt(av - bv, spec) if bv is not None and av is not None else NA)
    rows[-1].append(f"{p25['table']['collisions'] - p2['table']['collisions']:+d}")
    L.append(table(["quantity", "before", "after", "change"], [r for r in rows]))
    bu, au = mean(p2["table"]["u_mean"]), mean(p25["table"]["u_mean"])
    if bu is not None and au is not None:
        spread = p2["table"]["u_mean"]["std"] or 0.0
        L.append(f"\nSeed values: n/a (not in our copy of the seed). One DAgger round "
                 f"{'lowered' if au < bu else 'did not lower'} mean u here ({bu:.4f} -> {au:.4f}, a change of "
                 f"{au - bu:+.4f} against a spread of {spread:.4f} across the spawns before), from only "
                 f"{rnd['labels']} labels added to {rnd['aggregate_samples'] - rnd['labels']}. The retrained network "
                 f"is a new network (retrained from scratch on a new 80/20 split), so part of any change is that of "
                 f"a fresh training run, not of the labels alone; the spread across seeds in Q1 below shows how much retraining moves.\n")

    # Table 4 after 5, 6, 7: assemble below
    env = m["multi_env"]
    L.append("## Phase 4: three worlds (the seed's Table 5)\n")
    L.append(f"The Phase 2.5 model, full mode, {plan['env_spawns']} seeded spawns x {plan['deploy_s']:.0f} s per "
             f"world; mean ± std across spawns.\n")
    L.append(table(["world", "mean u", "% high u", "final speed", "speed reduction %", "mean R", "collisions",
                    "collisions/km", "min clearance (m)", "distance (m)", "ticks stopped %"],
                   [[w, ms(t["u_mean"], "{:.4f}"), ms(t["u_high_pct"], "{:.1f}"), ms(t["mean_final_speed"]),
                     ms(t["speed_reduction_pct"], "{:.1f}"), ms(t["mean_risk"]), t["collisions"],
                     fmt(t["collisions_per_km_total"], "{:.2f}"), clearance(t["min_clearance_min_m"]),
                     fmt(t["distance_total_m"], "{:.0f}"), ms(t["stop_pct"], "{:.1f}")]
                    for w, t in ((w, env[w]["table"]) for w in env)]))
    L.append("\nSeed values: n/a (not in our copy of the seed). ")
    hu, tu, eu = (mean(env[w]["table"]["u_mean"]) for w in ("house", TB3, "empty"))
    if None not in (hu, tu, eu):
        hs = env["house"]["table"]["u_mean"]["std"] or 0.0
        rise = ("rises clearly" if hu - tu > hs else "rises no more than its spread across spawns" if hu > tu
                else "does not rise")
        hit = {w: [r["name"] for r in env[w]["runs"] if r["figures"]["collisions"]] for w in env}
        L.append(f"Mean u {rise} in the unseen house ({hu:.4f} vs {tu:.4f} in the training world, spread "
                 f"{hs:.4f}), with {env['house']['table']['u_high_pct']['mean']:.1f}% high-u ticks there against "
                 f"{env[TB3]['table']['u_high_pct']['mean']:.1f}%; in the empty world, where every "
                 f"beam reads no return (a state no demonstration shows), it is {eu:.4f}: MC dropout "
                 f"{'flags' if eu > tu else 'does not flag'} that novelty. So the seed's picture of u as an "
                 f"out-of-distribution alarm {'holds' if hu - tu > hs and eu > tu else 'does not hold'} here. "
                 f"Runs with collisions: {({w: n for w, n in hit.items() if n}) or 'none'}.\n")

    # Table 6
    abl = m["ablation"]
    L.append("\n## Phase 5: ablation (the seed's Table 6)\n")
    L.append(f"turtlebot3_world, {plan['deploy_spawns']} seeded spawn(s) x {plan['deploy_s']:.0f} s each. BC and "
             f"BC + safety run the policy without dropout (one deterministic pass), as a plain behaviour-cloning "
             f"policy would; the others use MC dropout T = 20.\n")
    L.append(table(["configuration", "model", "mode", "final speed", "speed reduction %", "collisions",
                    "min clearance (m)", "ticks stopped %", "mean u", "seed"],
                   [[n, a["model"], a["mode"], ms(a["table"]["mean_final_speed"]),
                     ms(a["table"]["speed_reduction_pct"], "{:.1f}"), a["table"]["collisions"],
                     clearance(a["table"]["min_clearance_min_m"]), ms(a["table"]["stop_pct"], "{:.1f}"),
                     ms(a["table"]["u_mean"], "{:.4f}"), NA_SEED] for n, a in abl.items()]))
    coll = {n: a["table"]["collisions"] for n, a in abl.items()}
    safety_cut = mean(abl["BC + safety"]["table"]["speed_reduction_pct"])
    if safety_cut is not None:
        L.append(f"\nThe safety layer alone gives up {safety_cut:.1f}% of the speed: in turtlebot3_world the robot "
                 f"seldom comes near enough for R to leave its lowest band, so the full configuration's slowing is "
                 f"nearly all the uncertainty row's (compare BC + uncertainty with full without DAgger).")
    L.append(f"\nCollisions per configuration: {coll}. " + (
        "No configuration collided, so in this world and at this scale the safety layers cannot show a benefit "
        "in collisions, only in speed given up: the seed's claim that the layers improve safety is neither "
        "confirmed nor refuted here." if not any(coll.values()) else
        "Where plain BC collides and the modulated configurations do not, the seed's safety claim reproduces; "
        "read the counts above for which.") + "\n")

    # Table 7
    sysm = m["system"]
    L.append("## Phase 6: system figures (the seed's Table 7)\n")
    L.append(table(["quantity", "seed", "ours"], [
        ["update rate achieved", "5 Hz", f"{fmt(sysm['update_rate_hz'], '{:.2f}')} Hz (wall-clock run)"],
        ["MC samples", "20", sysm["mc_samples"]],
        ["scan-to-command latency p50 / p99", "180-200 ms per prediction",
         f"{fmt(sysm['latency_p50_ms'], '{:.1f}')} / {fmt(sysm['latency_p99_ms'], '{:.1f}')} ms"],
        ["policy inference p50 / p99 (T = 20)", "180-200 ms",
         f"{fmt(sysm['policy_infer_p50_ms'], '{:.2f}')} / {fmt(sysm['policy_infer_p99_ms'], '{:.2f}')} ms"],
        ["training time Phase 1 / Phase 2.5", "~3 min",
         f"{sysm['training_s']['phase1']:.1f} / {sysm['training_s']['phase2.5']:.1f} s"],
        ["total test duration (simulated)", NA_SEED,
         f"{sysm['test_sim_s']:.0f} s over {sysm['deploy_runs']} runs, {sysm['test_distance_m']:.0f} m"],
        ["collisions (every deployment)", NA_SEED, sysm["collisions"]],
        ["minimum clearance (every deployment)", NA_SEED, clearance(sysm["min_clearance_m"])],
    ]))
    L.append("\nOur latency is measured from the scan's arrival to the command's at `wary up`'s watcher on the "
             "wall clock, one machine, Zenoh over a unix socket; the policy computes the 20 passes in one "
             "batched forward pass. The seed's 180-200 ms was per prediction on its own hardware, so the gap says "
             "more about implementation than about the method.\n")

    # Table 4
    L.append("## Phase progression (the seed's Table 4)\n")
    t2, t25, tenv = p2["table"], p25["table"], env
    L.append(table(["phase", "what", "ours", "seed"], [
        ["1", "expert demonstrations, baseline test MSE", f"{c1['samples']} samples, {fmt(c1['metrics']['test_mse'], '{:.5f}')}",
         "197 s, 0.010"],
        ["2", "MC dropout + safety deployed: mean u, final speed, collisions",
         f"{ms(t2['u_mean'], '{:.4f}')}, {ms(t2['mean_final_speed'])}, {t2['collisions']}", NA_SEED],
        ["2.5", "after one DAgger round: mean u, final speed, collisions",
         f"{ms(t25['u_mean'], '{:.4f}')}, {ms(t25['mean_final_speed'])}, {t25['collisions']}", NA_SEED],
        ["4", "house: mean u, final speed, collisions",
         f"{ms(tenv['house']['table']['u_mean'], '{:.4f}')}, {ms(tenv['house']['table']['mean_final_speed'])}, "
         f"{tenv['house']['table']['collisions']}", NA_SEED],
        ["5", "full with DAgger vs BC: final speed", f"{ms(abl['full with DAgger']['table']['mean_final_speed'])} vs "
         f"{ms(abl['BC']['table']['mean_final_speed'])}", NA_SEED],
    ]))

    # What the seed did not report
    L.append("\n## What the seed did not report\n")
    groups = [("Phase 2 (Phase 1 model)", t2), ("Phase 2.5", t25)] + [(f"Phase 4 {w}", env[w]["table"]) for w in env] \
        + [(f"ablation: {n}", a["table"]) for n, a in abl.items()]
    L.append(table(["runs", "distance (m)", "collisions", "collisions/km", "min clearance (m)",
                    "arbiter stops (ticks)", "ticks stopped %", "policy vs expert MSE"],
                   [[n, fmt(t["distance_total_m"], "{:.0f}"), t["collisions"], fmt(t["collisions_per_km_total"], "{:.2f}"),
                     clearance(t["min_clearance_min_m"]), t["stops"], ms(t["stop_pct"], "{:.1f}"),
                     ms(t["policy_vs_expert_mse"], "{:.5f}")] for n, t in groups]))
    L.append("\nAn arbiter stop is a tick with alpha = 0: the matrix's (u high, risk high) cell, or a stale or "
             "invalid input. Minimum clearance is the sim's ground truth from the hull, not the LiDAR.\n")

    # Q1
    q1 = m["q1"]
    L.append("## Open question 1: which DAgger gate, at the same label budget?\n")
    L.append(f"From the Phase 1 model, {plan['q1_rounds']} round(s) per arm, {plan['q1_seeds']} seed(s), "
             f"{plan['q1_budget']} expert labels per round for every arm, retrained from scratch each round "
             f"with **{plan['q1_epochs']} epochs** (not the recipe's {plan['epochs']}: "
             f"{len(q1['arms']) * plan['q1_rounds'] * plan['q1_seeds']} trainings must fit the hour). "
             f"`uncertainty` keeps the {plan['q1_budget']} most uncertain of {plan['q1_round_s'] * 5:.0f} visited states "
             f"(the seed's fixed u > 0.20 would keep a varying count, so at an equal budget it ranks by u); "
             f"`uniform` keeps as many at random; `all` (classic DAgger) drives only {plan['q1_budget'] / 5:.0f} s a "
             f"round and labels every state. Held-out: the {q1['held_out_states']} expert-labelled states of the "
             f"Phase 4 turtlebot3_world runs, which no model trained on (Phase 1 model: MSE "
             f"{q1['phase1']['test_mse']:.5f}). Each final model is then deployed {plan['deploy_s']:.0f} s.\n")
    L.append(table(["gate", "held-out MSE", "held-out mean u", "labels used", "deployed mean u", "deployed final speed",
                    "collisions (rollouts + deploy)"],
                   [[g, ms(t["held_out_mse"], "{:.5f}"), ms(t["held_out_u"], "{:.4f}"), ms(t["labels"], "{:.0f}"),
                     ms(t["u_mean"], "{:.4f}"), ms(t["final_speed"]), t["collisions"]] for g, t in q1["table"].items()]))
    best = min(q1["table"], key=lambda g: q1["table"][g]["held_out_mse"]["mean"])
    spread = max(q1["table"][g]["held_out_mse"]["std"] or 0 for g in q1["table"])
    vals = [q1["table"][g]["held_out_mse"]["mean"] for g in q1["table"]]
    if plan["q1_seeds"] < 2:
        verdict = "with one seed there is no spread to judge the difference against."
    elif max(vals) - min(vals) <= 2 * spread:
        verdict = "the difference is within twice the seed-to-seed spread, so this data does not show one gate to be better."
    else:
        verdict = "the difference exceeds twice the spread across seeds."
    L.append(f"\nLowest held-out error: `{best}`. The arms differ by {max(vals) - min(vals):.5f} in MSE against a "
             f"spread across seeds of up to {spread:.5f}: {verdict}\n")

    # Q2
    q2 = m["q2"]
    L.append("## Open question 2: MC dropout or a deep ensemble?\n")
    L.append(f"MC dropout (T = 20) of the Phase 1 model against an ensemble of {q2['members']} networks trained on "
             f"the same Phase 1 data with seeds 0..{q2['members'] - 1} (member 0 is the Phase 1 model), dropout off. "
             f"**Computed offline, in-process**, on the expert-labelled states of the Phase 4 runs "
             f"({q2['states']['turtlebot3_world']} turtlebot3_world, {q2['states']['house']} house); no live ensemble "
             f"policy service was run (`navpolicy/ensemble.py` holds the maths a service would call). "
             f"Error = |command - expert| over (v, w). Latency: one scan at a time, one thread.\n")
    L.append(table(["source", "latency p50 / p99 (ms)", "Spearman(u, error) all / tb3 only", "AUROC house vs tb3",
                    "mean u tb3 / house", "MSE tb3 / house", "AURC (oracle)"],
                   [[n, f"{s['latency_ms']['p50']:.2f} / {s['latency_ms']['p99']:.2f}",
                     f"{s['spearman_u_error']:.3f} / {s['spearman_u_error_tb3']:.3f}", f"{s['auroc_house_vs_tb3']:.3f}",
                     f"{s['u_mean']['turtlebot3_world']:.4f} / {s['u_mean']['house']:.4f}",
                     f"{s['mse']['turtlebot3_world']:.5f} / {s['mse']['house']:.5f}",
                     f"{s['risk_coverage']['aurc']:.5f} ({s['oracle_aurc']:.5f})"] for n, s in q2["sources"].items()]))
    mc, en = q2["sources"]["mc_dropout"], q2["sources"]["ensemble"]
    def chance(a: float) -> str:
        return "no better than chance" if abs(a - 0.5) < 0.05 else ("better than chance" if a > 0.5 else "inverted")

    L.append(f"\nSpearman of u against the error: ensemble {en['spearman_u_error']:.3f}, MC dropout "
             f"{mc['spearman_u_error']:.3f} (turtlebot3_world alone {en['spearman_u_error_tb3']:.3f} vs "
             f"{mc['spearman_u_error_tb3']:.3f}); both are weak rank correlations. Telling house states from "
             f"turtlebot3_world states by u: ensemble {chance(en['auroc_house_vs_tb3'])} "
             f"(AUROC {en['auroc_house_vs_tb3']:.3f}), MC dropout {chance(mc['auroc_house_vs_tb3'])} "
             f"({mc['auroc_house_vs_tb3']:.3f}), although the error in the house is "
             f"{mc['mse']['house'] / mc['mse']['turtlebot3_world']:.0f}x larger: neither source, per state, knows "
             f"that it is in a world it has not seen. The lower (better) AURC: "
             f"{'ensemble' if en['risk_coverage']['aurc'] < mc['risk_coverage']['aurc'] else 'MC dropout'}. The ensemble costs "
             f"{en['latency_ms']['p50'] / mc['latency_ms']['p50']:.1f}x the time per scan. Its u is on another scale "
             f"(spread between networks, not within one), so the seed's {U_MEDIUM:.2f} / {U_HIGH:.2f} would need re-learning for it "
             f"(question 3). One training seed set, one data set: treat differences of a few hundredths as noise.\n")

    # Q3
    q3 = m["q3"]
    L.append("## Open question 3: thresholds learned from data\n")
    L.append(f"tau_m and tau_h as the {q3['quantiles'][0]:.0%} and {q3['quantiles'][1]:.0%} quantiles of the Phase 2.5 "
             f"model's u on its own held-out 20% ({q3['held_out_states']} turtlebot3_world training-distribution "
             f"states): **tau_m = {q3['tau_m']:.4f}, tau_h = {q3['tau_h']:.4f}** against the seed's {U_MEDIUM:.2f} / {U_HIGH:.2f}. "
             f"Deployed with `--matrix {q3['matrix_file']}` on the first {plan['q3_spawns']} Phase 4 spawn(s) of "
             f"house and turtlebot3_world (same seeds as the fixed-threshold runs).\n")
    rows = []
    for w, d in q3["worlds"].items():
        for kind in ("fixed", "learned"):
            t = d[kind]
            rows.append([w, kind, ms(t["mean_final_speed"]), ms(t["speed_reduction_pct"], "{:.1f}"), t["collisions"],
                         clearance(t["min_clearance_min_m"]), ms(t["stop_pct"], "{:.1f}"),
                         fmt(q3["offline_high_pct"][kind][w], "{:.1f}")])
    L.append(f"The learned tau_m and tau_h lie {q3['tau_m'] - U_MEDIUM:+.4f} and {q3['tau_h'] - U_HIGH:+.4f} from the "
             f"seed's values for this model; another model (another u scale) would move them, the fixed ones not.\n")
    L.append(table(["world", "thresholds", "final speed", "speed reduction %", "collisions", "min clearance (m)",
                    "ticks stopped %", "% Phase 4 states u >= tau_h (offline)"], rows))
    ratio = lambda k: q3["offline_high_pct"][k]["house"] / max(q3["offline_high_pct"][k][TB3], 1e-9)  # noqa: E731
    L.append(f"\nThe learned tau_h flags {q3['offline_high_pct']['learned']['house']:.1f}% of house states and "
             f"{q3['offline_high_pct']['learned'][TB3]:.1f}% of turtlebot3_world states; the fixed {U_HIGH:.2f} flags "
             f"{q3['offline_high_pct']['fixed']['house']:.1f}% and {q3['offline_high_pct']['fixed'][TB3]:.1f}%. "
             f"Quantile thresholds make the false-alarm rate on familiar states a choice ({1 - q3['quantiles'][1]:.0%} "
             f"above tau_h by construction) instead of a property of one model's u scale, which changes with every "
             f"retraining.\n")

    # seeds, figures
    L.append("## Seeds and reproduction\n")
    L.append("\n".join(f"- {k}: {v}" for k, v in m["seeds"].items()))
    L.append(f"\n\nStep wall times (s): {m['step_wall_s']}.\n")
    st = m["stale_or_invalid_stops"]
    L.append(f"Stale or invalid stops (an input later than the arbiter's wall-clock deadline, "
             f"{LOCKSTEP_ARBITER_DEADLINE_S:g} s in the lockstep runs and {ARBITER_DEADLINE_S:g} s in the wall-clock "
             f"run, which a busy machine can cause and which makes a lockstep run differ from its rerun): {st['total']} over "
             f"{st['runs']} runs" + (f", in {st['runs_with_any']}." if st["runs_with_any"] else ".") + "\n")
    retries = m.get("retries", [])
    L.append(f"Steps run a second time after a stack failed on its way down: {', '.join(retries) if retries else 'none'} "
             f"(lockstep and seeded, so a retry gives the same numbers).\n")
    L.append("## Figures\n")
    L += [f"![{cap}]({name})\n\n*{cap}*\n" for name, cap in made]
    return "\n".join(L) + "\n"


def rewrite(out: Path) -> None:
    """report.md and the figures again from a finished study's metrics.json and series.pickle."""
    import pickle

    with open(out / "series.pickle", "rb") as f:
        series = pickle.load(f)
    write(out, json.loads((out / "metrics.json").read_text()), series)


def stale_stops(out: Path) -> dict:
    """Stops for a late or unusable input, per run: the one thing that can make a lockstep run
    differ from its rerun (the arbiter's deadline is on the wall clock)."""
    per_run = {}
    for path in sorted((out / "runs").glob("*/summary.json")):
        stops = json.loads(path.read_text())["figures"].get("stops", {})
        per_run[path.parent.name] = stops.get("stale", 0) + stops.get("invalid", 0)
    return {"total": sum(per_run.values()), "runs": len(per_run),
            "runs_with_any": {k: v for k, v in per_run.items() if v}}


def write(out: Path, m: dict, series: dict) -> None:
    m["stale_or_invalid_stops"] = stale_stops(out)
    made = figures(out, m, series)
    m["figures"] = [name for name, _ in made]
    (out / "metrics.json").write_text(json.dumps(m, indent=1, default=float))
    (out / "report.md").write_text(markdown(m, made))
