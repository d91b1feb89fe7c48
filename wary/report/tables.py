"""The report's markdown: one function per table, each with the seed's value beside ours.

Ours is the mean over the repetitions of a regime with its 95% interval, `mean [lo, hi]`
(a repetition's value is itself the mean over its runs' spawns)."""
from __future__ import annotations

from common.contract import ARBITER_DEADLINE_S, LOCKSTEP_ARBITER_DEADLINE_S, U_HIGH, U_MEDIUM
from common.contract import DEFAULT_WORLD as TB3
from navpolicy.uncertainty import DEFAULT_ESTIMATOR
from wary.report.format import NA, ci, clearance, fmt, over, seed_cell, table, tmean
from wary.study import seed
from wary.study.phases import ABLATIONS
from wary.study.questions import Q1_ARMS, THRESHOLD_QUANTILES, asked_estimators
from wary.study.seed import MC_SAMPLES, U_GATE

WORLD_ORDER = ("empty", "house", TB3)


def regimes(m: dict) -> list[str]:
    return m["regimes"]


def per_regime(m: dict, getter, spec: str = "{:.3f}") -> list[str]:
    return [over(m["reps"][g], getter, spec) for g in regimes(m)]


def header(m: dict) -> str:
    plan, mach = m["plan"], m["machine"]
    quick = plan["name"] == "quick"
    load, end = mach.get("load_at_start"), mach.get("load_at_end")
    L = [f"# wary reproduces the seed study{' (QUICK: shortened, numbers exercise the pipeline only)' if quick else ''}\n",
         f"Command: `{m['command']}`, started {m['started']}, **{m['wall_s'] / 60:.1f} minutes** on {mach['cpu']} "
         f"({mach['cores']} cores, " + (f"load average {load[0]:.1f} at the start" if load else "load not recorded")
         + (f", {end[0]:.1f} at the end" if end else "")
         + f"; the study itself keeps {plan['workers']} workers busy), Python {mach['python']}, torch {mach['torch']}. "
         f"**{m['repeats']} independent repetitions per regime** (each: new demonstrations, training seed and "
         f"spawns), {plan['workers']} at a time, in the regimes {', '.join(f'`{g}`' for g in regimes(m))}. "
         "Every run is lockstep MuJoCo with recorded seeds except one wall-clock run for latency; every number is "
         "in `metrics.json` (the seed's too, under `seed_paper`).\n",
         "Ours: **mean [95% interval] over the repetitions** (Student t); a repetition's value is the mean over its "
         f"{plan['deploy_spawns']} seeded spawns of {plan['deploy_s']:.0f} s. Seed: the paper's value "
         f"({seed.SOURCE}); — where it gives none.\n"]
    if quick:
        L.append("**This is a --quick report**: seconds of driving and a handful of epochs. Do not read its numbers.\n")
    L.append("Regimes: `scripted` is the project's smooth, memoryless expert (services/expert/controller.py); "
             "`teleop-like` is that expert's judgement through a simulated person at the TurtleBot3 teleop keyboard "
             "(services/expert/person.py: 0.01 m/s and 0.1 rad/s per press, commands held between presses, 0.4 s "
             "reaction delay, over-corrections, a 0.06 m/s cruise), the kind of demonstrator the seed had. "
             "Differences from the seed throughout: MuJoCo, not Gazebo; a shield after the matrix (issue #14; "
             "the seed's arbiter is `--shield off`, run in one ablation row); MC dropout u (the seed's) in every "
             "study run, with the policy's collapse alarm (issue #14), which raises u to 0.15 where every hidden unit "
             "is off or MC u is below the model card's floor.\n")
    return "\n".join(L)


def verdicts(m: dict) -> str:
    """Every claim, its verdict in each regime and the test."""
    rows = []
    for k, c in enumerate(m["claims"][regimes(m)[0]]):
        row = [c["claim"], c["seed"]]
        for g in regimes(m):
            cg = m["claims"][g][k]
            row += [claim_value(cg), f"**{cg['verdict']}**"]
        rows.append(row + [c["test"]])
    head = ["claim", "seed"] + [x for g in regimes(m) for x in (f"{g}: ours", f"{g}: verdict")] + ["test"]
    L = ["## The seed's claims: verdicts\n",
         f"Each claim over the {m['repeats']} repetitions of each regime. A change is after − before within each "
         "repetition; an ordering is tested on each adjacent difference (shown as d = higher − lower); `reproduced` "
         "when the 95% interval lies wholly on the seed's side, `not reproduced` when wholly on the other, "
         "`undecided` when it straddles.\n", table(head, rows)]
    for g in regimes(m):
        found = [c for c in m["claims"][g] if c["verdict"] == "reproduced"]
        L.append(f"\n`{g}`: {len(found)} of {len(m['claims'][g])} claims reproduced.")
    return "\n".join(L) + "\n"


PHENOMENA = (("Phase 2 is uncertain almost always", "Phase 2 is uncertain almost always"),
             ("DAgger lowers u", "Table 3 mean u:"), ("DAgger raises the final speed", "Table 3 final speed"))


def phenomena(m: dict) -> str:
    """In which regime the seed's story (over-caution in Phase 2, DAgger's relief) appears."""
    rows = []
    for what, prefix in PHENOMENA:
        row = [what]
        for g in regimes(m):
            c = next(c for c in m["claims"][g] if c["claim"].startswith(prefix))
            row.append(f"{c['verdict']} ({claim_value(c)})")
        rows.append(row)
    seen = [g for g in regimes(m) if all(next(c for c in m["claims"][g] if c["claim"].startswith(p))["verdict"]
                                         == "reproduced" for _, p in PHENOMENA)]
    return ("## Where the seed's phenomena appear\n\n"
            "The seed's story: the Phase 1 model is uncertain almost all the time when deployed (99.8% of ticks "
            "u > 0.15), so the matrix crawls, and the targeted DAgger lowers u and gives the speed back.\n\n"
            + table(["phenomenon"] + regimes(m), rows)
            + f"\n\nAll three appear in: {', '.join(f'`{g}`' for g in seen) if seen else 'no regime run'}.\n")


def claim_value(c: dict) -> str:
    o = c["ours"]
    if c["parts"]:
        return "; ".join(f"d({p['higher']} − {p['lower']}) {ci(p['difference'], '{:+.3f}')}" for p in c["parts"])
    if "collisions" in o:
        bound = f", rate < {o['rate_upper_95']:.3f}/run (95%)" if o.get("rate_upper_95") else ""
        return f"{o['collisions']} in {o['runs']} runs{bound}"
    if "min_clearance_m" in o:
        return clearance(o["min_clearance_m"]) + " m"
    spec = "{:.1f}" if "%" in c["claim"] and "paired" not in c["test"] else "{:+.4f}" if "paired" in c["test"] else "{:.4f}"
    return ci(o, spec)


def table1(m: dict) -> str:
    r = lambda getter, spec="{:.0f}": per_regime(m, getter, spec)   # noqa: E731
    rows = [["demonstration (s)", seed_cell(seed.TABLE7["Phase 1 collection (s)"]),
             *r(lambda x: x["phase1"]["demonstration_s"])],
            ["training samples", seed_cell(seed.TABLE1["training samples"]), *r(lambda x: x["phase1"]["card"]["samples"])],
            ["input dimensions", seed_cell(seed.TABLE1["input dimensions"]), *r(lambda x: x["phase1"]["card"]["input"])],
            ["output dimensions", seed_cell(seed.TABLE1["output dimensions"]), *r(lambda x: x["phase1"]["card"]["output"])],
            ["network parameters", seed_cell(seed.TABLE1["network parameters"], "{:,}"),
             *r(lambda x: x["phase1"]["card"]["parameters"])],
            ["test MSE (random 20%)", seed_cell(seed.TABLE1["test MSE"]),
             *r(lambda x: x["phase1"]["card"]["metrics"]["test_mse"], "{:.4f}")],
            ["R^2 of w", NA, *r(lambda x: x["phase1"]["card"]["metrics"]["r2_w"], "{:.3f}")],
            ["R^2 of v", NA, *r(lambda x: x["phase1"]["card"]["metrics"]["r2_v"], "{:.3f}")],
            ["training time (s)", seed_cell(seed.TABLE1["training time (s)"]),
             *r(lambda x: x["phase1"]["card"]["wall_s"], "{:.1f}")],
            ["uncertainty estimate", "None", *["none (Phase 1)"] * len(regimes(m))],
            ["mean expert command speed (m/s)", NA, *r(lambda x: x["phase1"]["collect"]["runs"] and
                                                    sum(k["distance_m"] or 0 for k in x["phase1"]["collect"]["runs"])
                                                    / x["phase1"]["demonstration_s"], "{:.3f}")],
            ["collisions while demonstrating", NA, *r(lambda x: x["phase1"]["collisions"], "{:.1f}")]]
    return ("## Phase 1: demonstrations and the baseline (the seed's Table 1)\n\n"
            + table(["quantity", "seed"] + regimes(m), rows)
            + "\n\nThe demonstrations' speed is distance over time. Parameters differ from the seed's by 1,024: "
              "circular padding (the seed's own layer list gives 181,058 unpadded). Training: 1 CPU thread per "
              "training (two repetitions train at once).\n")


PHASE_ROWS = (("mean u", "u_mean", "{:.4f}"), ("% high u (u > 0.15)", "u_high_pct", "{:.1f}"),
              ("speed reduction (%)", "speed_reduction_pct", "{:.1f}"), ("policy speed (m/s)", "mean_policy_speed", "{:.3f}"),
              ("final speed (m/s)", "mean_final_speed", "{:.3f}"), ("min u", "u_min", "{:.4f}"))


def table3(m: dict) -> str:
    rows = []
    for row, key, spec in PHASE_ROWS + (("test MSE", "test_mse", "{:.4f}"),):
        # Phase 2 deploys the Phase 1 model: its test MSE is Phase 1's.
        get = (lambda ph: (lambda x: x["phase1" if ph == "phase2" else ph]["card"]["metrics"]["test_mse"])) \
            if key == "test_mse" else (lambda ph: (lambda x: tmean(x[ph]["table"], key)))
        cells = [row, seed_cell(seed.seed("3", row, 0)), seed_cell(seed.seed("3", row, 1))]
        for g in regimes(m):
            reps = m["reps"][g]
            change = next(c for c in m["claims"][g] if c["claim"].startswith(f"Table 3 {row}:"))
            cells += [over(reps, get("phase2"), spec), over(reps, get("phase2.5"), spec),
                      ci(change["ours"], spec.replace("{:", "{:+")), change["verdict"]]
        rows.append(cells)
    head = ["quantity", "seed P2", "seed P2.5"] + [x for g in regimes(m) for x in
                                                   (f"{g} P2", f"{g} P2.5", f"{g} change", "verdict")]
    labels = per_regime(m, lambda x: x["phase2.5"]["labels"], "{:.0f}")
    starts = per_regime(m, lambda x: 100 * sum(s["above_gate"] for s in x["phase2.5"]["starts"])
                        / len(x["phase2.5"]["starts"]), "{:.0f}")
    p = m["plan"]
    return (f"## Phase 2 -> 2.5: the seed's DAgger (the seed's Table 3)\n\n"
            f"Phase 2: the Phase 1 model in the full stack. Phase 2.5 (the seed's DAgger): the regime's expert drove "
            f"{p['dagger_s']:.0f} s from the {p['dagger_starts']} poses where the Phase 1 model's u was highest in "
            f"Phase 2 (u > {U_GATE} first; at least 0.5 m apart and 0.2 m from obstacles; share of starts with "
            f"u > {U_GATE}: {', '.join(f'{g} {s} %' for g, s in zip(regimes(m), starts))}); every state of those "
            f"drives was labelled: **{', '.join(f'{g} {n}' for g, n in zip(regimes(m), labels))} samples added** "
            f"(the seed: {seed.DAGGER_SAMPLES}); retrained from scratch on Phase 1's data and these. Same spawns "
            f"and seeds before and after.\n\n" + table(head, rows) + "\n")


TABLE4_SPECS = {"training samples": "{:.0f}", "collisions": "{:.0f}", "test MSE": "{:.4f}", "mean u": "{:.4f}",
                "min u": "{:.4f}", "% high u": "{:.1f}", "speed reduction (%)": "{:.1f}"}


def table4(m: dict) -> str:
    rows = []
    getters = {"training samples": ("samples", None), "test MSE": ("test_mse", None), "mean u": (None, "u_mean"),
               "% high u": (None, "u_high_pct"), "min u": (None, "u_min"),
               "policy speed (m/s)": (None, "mean_policy_speed"), "final speed (m/s)": (None, "mean_final_speed"),
               "speed reduction (%)": (None, "speed_reduction_pct"), "collisions": (None, "collisions")}
    for row, (card_key, run_key) in getters.items():
        seeds = " / ".join(seed_cell(v) for v in seed.TABLE4[row])
        cells = [row, seeds]
        for g in regimes(m):
            parts = []
            for ph in ("phase2", "phase2.5"):
                if card_key:
                    card = "phase1" if ph == "phase2" else "phase2.5"
                    getter = (lambda c: lambda x: x[c]["card"]["samples"] if card_key == "samples"
                              else x[c]["card"]["metrics"]["test_mse"])(card)
                else:
                    getter = (lambda p_: lambda x: x[p_]["table"][run_key] if run_key == "collisions"
                              else tmean(x[p_]["table"], run_key))(ph)
                parts.append(over(m["reps"][g], getter, TABLE4_SPECS.get(row, "{:.3f}")))
            cells.append(" / ".join(parts))
        rows.append(cells)
    return ("## Phase progression (the seed's Table 4)\n\nSeed: Phase 1 / 2 / 2.5. Ours: Phase 2 / 2.5 (Phase 1's "
            "model is Phase 2's; its samples and test MSE are Phase 2's column). Collisions: per repetition, "
            "summed over its spawns.\n\n" + table(["quantity", "seed P1 / P2 / P2.5"] + [f"{g} P2 / P2.5" for g in regimes(m)],
                                                  rows) + "\n")


def table5(m: dict) -> str:
    rows = []
    for world in WORLD_ORDER:
        for row, key, spec in (("mean u", "u_mean", "{:.4f}"), ("% high u", "u_high_pct", "{:.1f}"),
                               ("final speed (m/s)", "mean_final_speed", "{:.3f}"),
                               ("speed reduction (%)", "speed_reduction_pct", "{:.1f}"), ("risk", "mean_risk", "{:.3f}")):
            rows.append([world, row, seed_cell(seed.seed("5", world, row)),
                         *per_regime(m, lambda x: tmean(x["multi_env"][world]["table"], key), spec)])
        for row, key, spec in ((f"mean u, {DEFAULT_ESTIMATOR} (offline)", "u_mean", "{:.4f}"),
                               (f"% high u, {DEFAULT_ESTIMATOR} (offline)", "high_pct", "{:.1f}")):
            rows.append([world, row, "—", *per_regime(m, lambda x: x["q2"]["sources"][DEFAULT_ESTIMATOR][key][world],
                                                      spec)])
        rows.append([world, "collisions (all repetitions)", "0",
                     *[str(sum(x["multi_env"][world]["table"]["collisions"] for x in m["reps"][g])) for g in regimes(m)]])
    verdict = [c for c in m["claims"][regimes(m)[0]] if c["claim"].startswith(("Table 5", "u ("))]
    return (f"## Phase 4: three worlds (the seed's Table 5)\n\nThe Phase 2.5 model, {m['plan']['env_spawns']} "
            f"seeded spawns x {m['plan']['deploy_s']:.0f} s per world per repetition, driven with MC dropout's u "
            f"(the seed's). The `{DEFAULT_ESTIMATOR}` rows are the policy service's default estimator (`--uncertainty "
            f"{DEFAULT_ESTIMATOR}`: MC dropout with novelty), computed offline on the same states (open question 2); "
            f"the stack as compose.yaml runs it uses `{m['system']['shipped_estimator']}` (the shield section). "
            f"Orderings: see the verdicts ({', '.join(c['claim'] for c in verdict)}).\n\n"
            + table(["world", "quantity", "seed"] + regimes(m), rows) + "\n")


def table6(m: dict) -> str:
    rows = []
    for name, model, mode, deterministic, shield in ABLATIONS:
        row = [name, f"{model}, {mode}{', no dropout' if deterministic else ''}{'' if shield else ', shield off'}"]
        for col, key, spec in (("final speed (m/s)", "mean_final_speed", "{:.3f}"), ("mean u", "u_mean", "{:.4f}"),
                               ("speed reduction (%)", "speed_reduction_pct", "{:.1f}")):
            row.append(seed_cell(seed.seed("6", name, col)) if name in seed.TABLE6 else "—")
            row += per_regime(m, lambda x: tmean(x["ablation"][name]["table"], key), spec)
        row += [str(sum(x["ablation"][name]["table"]["collisions"] for x in m["reps"][g])) for g in regimes(m)]
        rows.append(row)
    head = ["configuration", "what"]
    for col in ("speed", "u", "reduction %"):
        head += [f"seed {col}"] + [f"{g}" for g in regimes(m)]
    head += [f"collisions {g}" for g in regimes(m)]
    return ("## Phase 5: ablation (the seed's Table 6)\n\nturtlebot3_world, the Phase 2 spawns. BC and BC + safety "
            "run the policy without dropout (one deterministic pass); the others MC dropout T = 20. The last row "
            "is the seed's arbiter exactly (`--shield off`). Mean u of a no-dropout policy is 0 by construction.\n\n"
            + table(head, rows) + "\n")


def shield(m: dict) -> str:
    rows = []
    for name, *_ in ABLATIONS:
        rows.append([f"study: {name}", *[
            f"{over(m['reps'][g], lambda x: tmean(x['ablation'][name]['table'], 'shield_speed_given_up_pct'), '{:.1f}')} / "
            f"{over(m['reps'][g], lambda x: tmean(x['ablation'][name]['table'], 'shield_pct'), '{:.1f}')}"
            for g in regimes(m)]])
    ship = m["system"]["shipped"]
    ship_rows = [[w, t["table"]["runs"], t["table"]["collisions"], clearance(t["table"]["min_clearance_min_m"]),
                  fmt(tmean(t["table"], "shield_speed_given_up_pct"), "{:.1f}"), fmt(tmean(t["table"], "shield_pct"), "{:.1f}"),
                  fmt(tmean(t["table"], "mean_final_speed"))] for w, t in ship.items()]
    return ("## The shield (issue #14): the shipped model, and the speed each configuration gives up to it\n\n"
            f"The shipped model (models/seed-phase2.5.pt) with the stack as compose.yaml runs it (shield on, "
            f"`--uncertainty {m['system']['shipped_estimator']}`, as the runs recorded it), "
            f"{m['plan']['shipped_spawns']} seeded spawns x {m['plan']['deploy_s']:.0f} s "
            "per world:\n\n" + table(["world", "runs", "collisions", "min clearance (m)", "speed given up to the shield %",
                                       "ticks the shield changed %", "final speed (m/s)"], ship_rows)
            + "\n\nIn the study's runs (speed given up % / ticks changed %, mean [95%] over repetitions; 0 by construction with the "
              "shield off):\n\n" + table(["configuration"] + regimes(m), rows) + "\n")


def table7(m: dict) -> str:
    s = m["system"]
    tot = m["totals"]
    rows = [["update rate (Hz)", seed_cell(seed.TABLE7["update rate (Hz)"]), fmt(s["update_rate_hz"], "{:.2f}") + " (wall-clock run)"],
            ["MC samples", seed_cell(seed.TABLE7["MC samples"]), str(MC_SAMPLES)],
            ["latency (ms)", seed.TABLE7["latency (ms)"], f"scan to command p50 {fmt(s['latency_p50_ms'], '{:.1f}')} / "
             f"p99 {fmt(s['latency_p99_ms'], '{:.1f}')}; policy inference p50 {fmt(s['policy_infer_p50_ms'], '{:.2f}')}"],
            ["Phase 1 / 2.5 training time (s)", f"{seed.TABLE7['Phase 1 training time (s)']} / "
             f"{seed.TABLE7['Phase 2.5 training time (s)']}",
             "; ".join(f"{g} {over([{'v': v} for v in tot[g]['training_s']['phase1']], lambda x: x['v'], '{:.0f}')} / "
                       f"{over([{'v': v} for v in tot[g]['training_s']['phase2.5']], lambda x: x['v'], '{:.0f}')}"
                       for g in regimes(m))],
            ["total test duration (s)", f"{seed.TABLE7['total test duration (s)']}+",
             "; ".join(f"{g} {tot[g]['test_sim_s']:.0f} s in {tot[g]['deploy_runs']} runs, {tot[g]['test_distance_m']:.0f} m"
                       for g in regimes(m))],
            ["collisions (shield on)", seed_cell(seed.TABLE7["collisions"]),
             "; ".join(f"{g} {claim_value(next(c for c in m['claims'][g] if c['claim'].startswith('zero collisions')))}"
                       for g in regimes(m))],
            ["min obstacle distance (m)", "> 0.05",
             "; ".join(f"{g} {claim_value(next(c for c in m['claims'][g] if c['claim'].startswith('min obstacle')))}"
                       for g in regimes(m))],
            ["Phase 1 / DAgger collection (s)", f"{seed.TABLE7['Phase 1 collection (s)']} / {seed.TABLE7['DAgger collection (s)']}",
             f"{m['plan']['p1_seconds']:.0f} / {m['plan']['dagger_s']:.0f} (simulated, per repetition)"],
            ["total manual effort (s)", f"< {seed.TABLE7['total manual effort (s)']}", "0 (a simulated demonstrator)"]]
    return ("## System figures (the seed's Table 7)\n\n" + table(["quantity", "seed", "ours"], rows)
            + "\n\nLatency is from the scan's arrival to the command's at the launcher's watcher on the wall clock, "
              "one machine, Zenoh over a unix socket, on a shared machine; the seed's 180-200 ms was its own hardware.\n")


def not_reported(m: dict) -> str:
    groups = [("Phase 2", lambda x: x["phase2"]["table"]), ("Phase 2.5", lambda x: x["phase2.5"]["table"])] + \
        [(f"Phase 4 {w}", (lambda w_: lambda x: x["multi_env"][w_]["table"])(w)) for w in WORLD_ORDER]
    rows = []
    for name, get in groups:
        for g in regimes(m):
            reps = m["reps"][g]
            rows.append([name, g, over(reps, lambda x: get(x)["distance_total_m"], "{:.0f}"),
                         str(sum(get(x)["collisions"] for x in reps)),
                         clearance(min((get(x)["min_clearance_min_m"] for x in reps
                                        if get(x)["min_clearance_min_m"] is not None), default=None)),
                         over(reps, lambda x: tmean(get(x), "stop_pct"), "{:.1f}"),
                         over(reps, lambda x: tmean(get(x), "policy_vs_expert_mse"), "{:.4f}")])
    return ("## What the seed did not report\n\n"
            + table(["runs", "regime", "distance per repetition (m)", "collisions (all)", "min clearance (m)",
                     "ticks stopped %", "policy vs expert MSE"], rows)
            + "\n\nA stopped tick has alpha = 0: the matrix's (u high, risk high) cell, or a stale or invalid input. "
              "Clearance is the sim's ground truth from the hull.\n")


def section(title: str, prose: str, header: list[str], rows: list[list]) -> str:
    """A report section: its heading, what it shows, its table."""
    return f"## {title}\n\n{prose}\n\n" + table(header, rows) + "\n"


def question_verdicts(m: dict, prefix: str) -> str:
    """The open question's comparisons (wary.study.claims.QUESTION_COMPARISONS), a verdict each."""
    rows = []
    for k, c in enumerate(m["questions"][regimes(m)[0]]):
        if c["claim"].startswith(prefix):
            rows.append([c["claim"].removeprefix(prefix + ": "),
                         *[x for g in regimes(m) for x in (claim_value(m["questions"][g][k]),
                                                            f"**{m['questions'][g][k]['verdict']}**")]])
    head = ["comparison"] + [x for g in regimes(m) for x in (f"{g}: ours", f"{g}: verdict")]
    return "\n" + table(head, rows) + "\n"


def q1(m: dict) -> str:
    rows = []
    for arm in Q1_ARMS:
        rows.append([arm, *[f"{over(m['reps'][g], lambda x: x['q1']['arms'][arm]['labels'], '{:.0f}')} labels, MSE "
                            f"{over(m['reps'][g], lambda x: x['q1']['arms'][arm]['held_out_mse'], '{:.4f}')}"
                            for g in regimes(m)]])
    return section("Open question 1: which labels should DAgger add?",
                   "`none` is the Phase 1 model; `u > 0.20` adds the Phase 2 rollout's visited states with u > 0.20, "
                   "labelled by the expert (the former Phase 2.5: the seed's gate applied to the learner's own states), "
                   "retrained by the study's recipe; `highest u` and `uniform` add a quarter of the same rollout's states, "
                   "the ones of highest u or as many drawn uniformly at random (the seed's question at equal labels); "
                   "`targeted` is the seed's DAgger (the Phase 2.5 model, its own drives). "
                   "Score: MSE against the expert on the Phase 4 states of house and turtlebot3_world, which no model "
                   "trained on (the Phase 2.5 model drove them, which may favour it). The verdicts: d = uniform − the "
                   "other, so `reproduced` says the labels chosen by u gave the lower error.",
                   ["labels added"] + regimes(m), rows) + question_verdicts(m, "Q1")


def q2(m: dict) -> str:
    rows, asked = [], asked_estimators(m)
    service = "|".join(e for e in asked if e != "ensemble")
    shipped = " (compose.yaml's `reference` is not among them: the study ran before Q2 asked it)" \
        if "reference" not in asked else ", `reference` compose.yaml's"
    for e in asked:
        rows.append([e, *[" / ".join(over(m["reps"][g], (lambda k: lambda x: x["q2"]["sources"][e][k])(k), "{:.2f}")
                                     for k in ("auroc_house_vs_tb3", "auroc_empty_vs_tb3", "spearman_u_error_tb3"))
                          for g in regimes(m)]])
    return section("Open question 2: which uncertainty source?",
                   f"The policy service's estimators as they are (`--uncertainty {service}`, navpolicy/inference.py; "
                   f"`mc` is the seed's{shipped}), offline on the Phase 2.5 model and the Phase 4 states; "
                   "`ensemble` is a 5-member deep ensemble trained alike on the Phase 2.5 model's data (member 1 is that "
                   "model; u is the members' spread on the policy's scale, its error that of their mean command). "
                   "Cells: AUROC house vs turtlebot3_world / AUROC empty vs turtlebot3_world / Spearman of u against the "
                   "error within turtlebot3_world (0.5 and 0: no better than chance).", ["estimator"] + regimes(m),
                   rows) + question_verdicts(m, "Q2")


def q3(m: dict) -> str:
    rows = [["tau_m", f"{U_MEDIUM:g}", *per_regime(m, lambda x: x["q3"]["tau_m"], "{:.4f}")],
            ["tau_h", f"{U_HIGH:g}", *per_regime(m, lambda x: x["q3"]["tau_h"], "{:.4f}")]]
    for kind in ("fixed", "learned"):
        for w in (TB3, "house"):
            rows.append([f"% {w} states above tau_h ({kind})", "—",
                         *per_regime(m, (lambda k, w_: lambda x: x["q3"]["high_pct"][k][w_])(kind, w), "{:.1f}")])
    lo, hi = THRESHOLD_QUANTILES
    return section("Open question 3: thresholds learned from data",
                   f"tau_m, tau_h as the {lo:.0%} / {hi:.0%} quantiles of the Phase 2.5 model's u on its own held-out split, "
                   "against the seed's fixed values; offline on the Phase 4 states (the live deployments with the learned "
                   "matrix are cut for time).", ["quantity", "seed's fixed"] + regimes(m), rows)


def reproduction(m: dict) -> str:
    st = m["stale_or_invalid_stops"]
    retries = [r for g in regimes(m) for x in m["reps"][g] for r in x["retries"]] + m["system"]["retries"]
    walls = ", ".join(f"{g} {over(m['reps'][g], lambda x: sum(x['step_wall_s'].values()), '{:.0f}')} s"
                      for g in regimes(m))
    return ("## Seeds, time and reproduction\n\n"
            "Repetition K: demonstrations `spawn_plan(turtlebot3_world, n, 100 K)`, training seed K, deployments "
            "`spawn_plan(world, n, 500 + 100 K)`, targeted drives LiDAR seed 2000 + 100 K + j; the teleop-like "
            "person draws its slips from its run's sim seed. Both regimes of one K share these seeds.\n\n"
            f"Wall time of one repetition: {walls}; the whole study {m['wall_s'] / 60:.1f} min with "
            f"{m['plan']['workers']} repetitions at a time.\n\n"
            f"Stale or invalid stops (an input later than the arbiter's wall-clock deadline, "
            f"{LOCKSTEP_ARBITER_DEADLINE_S:g} s in lockstep, {ARBITER_DEADLINE_S:g} s on the wall clock): {st['total']} "
            f"over {st['runs']} runs.\n\n"
            f"Steps run a second time after a stack failed on its way down: {', '.join(retries) if retries else 'none'}.\n")


def markdown(m: dict, made: list[tuple[str, str]]) -> str:
    parts = [header(m), verdicts(m), phenomena(m), table1(m), table3(m), table4(m), table5(m), table6(m), shield(m), table7(m),
             not_reported(m), q1(m), q2(m), q3(m), reproduction(m), "## Figures\n"]
    parts += [f"![{cap}]({name})\n\n*{cap}*\n" for name, cap in made]
    return "\n".join(parts) + "\n"
