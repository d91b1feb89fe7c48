"""The seed's claims (and its premise that u tracks unfamiliarity), each judged over the
repetitions of one regime.

A claim is a direction (a change, an ordering, a bound); its verdict comes from the 95%
interval of the quantity that carries it: `reproduced` when the whole interval is on the
seed's side, `not reproduced` when it is all on the other side, `undecided` when it straddles.
Changes and orderings are paired within each repetition (same data, seeds and spawns on both
sides). A claim of several parts (an ordering of three worlds) is reproduced when every part
is, not reproduced when any part is not, else undecided. Zero collisions is a count: reproduced
when there are none in any run, with the rule-of-three bound on the rate that allows.
"""
from __future__ import annotations

from common.contract import DEFAULT_WORLD as TB3
from navpolicy.uncertainty import DEFAULT_ESTIMATOR
from wary.study import seed
from wary.study.phases import SEED_ABLATIONS
from wary.study.statistics import NOT_REPRODUCED, REPRODUCED, UNDECIDED, direction_verdict, mean_ci, paired, shifted, zero_events_upper

# Table 3's rows: (row in seed.TABLE3, key in a run table or "test_mse", direction the seed shows)
TABLE3_ROWS = (("mean u", "u_mean", -1), ("% high u (u > 0.15)", "u_high_pct", -1),
               ("speed reduction (%)", "speed_reduction_pct", -1), ("policy speed (m/s)", "mean_policy_speed", +1),
               ("final speed (m/s)", "mean_final_speed", +1), ("min u", "u_min", -1), ("test MSE", "test_mse", -1))
PHASE2_HIGH_U_PCT = 90.0    # "uncertain almost all the time": the seed's 99.8%, with room
MIN_CLEARANCE_M = seed.TABLE7["min obstacle distance (m)"]


def table_mean(t: dict, key: str):
    return t[key]["mean"] if t[key] else None


def phase_value(rep: dict, phase: str, key: str):
    if key == "test_mse":   # Phase 2 deploys the Phase 1 model
        return rep["phase1" if phase == "phase2" else phase]["card"]["metrics"]["test_mse"]
    return table_mean(rep[phase]["table"], key)


def combine(verdicts: list[str]) -> str:
    if verdicts and all(v == REPRODUCED for v in verdicts):
        return REPRODUCED
    return NOT_REPRODUCED if NOT_REPRODUCED in verdicts else UNDECIDED


def claim(name: str, seed_text: str, ours: dict, verdict: str, test: str, parts: list | None = None) -> dict:
    return {"claim": name, "seed": seed_text, "ours": ours, "verdict": verdict, "test": test, "parts": parts or []}


def table3_claims(reps: list[dict]) -> list[dict]:
    out = []
    for row, key, sign in TABLE3_ROWS:
        before, after = seed.seed("3", row, 0), seed.seed("3", row, 1)
        change = paired([phase_value(r, "phase2", key) for r in reps], [phase_value(r, "phase2.5", key) for r in reps])
        out.append(claim(f"Table 3 {row}: {'falls' if sign < 0 else 'rises'} from Phase 2 to 2.5",
                         f"{before:g} -> {after:g}", change, direction_verdict(change, sign),
                         "paired t on the change per repetition"))
    high = mean_ci([phase_value(r, "phase2", "u_high_pct") for r in reps])
    out.append(claim(f"Phase 2 is uncertain almost always (>= {PHASE2_HIGH_U_PCT:g}% of ticks u > 0.15)",
                     "99.8%", high, direction_verdict(shifted(high, PHASE2_HIGH_U_PCT), +1),
                     f"t interval of the mean against {PHASE2_HIGH_U_PCT:g}%"))
    return out


def ordering(reps: list[dict], pairs: list[tuple], value) -> list[dict]:
    """Each (higher, lower) pair: the paired difference value(higher) - value(lower) and its verdict."""
    parts = []
    for hi, lo in pairs:
        d = paired([value(r, lo) for r in reps], [value(r, hi) for r in reps])
        parts.append({"higher": hi, "lower": lo, "difference": d, "verdict": direction_verdict(d, +1)})
    return parts


def table5_claims(reps: list[dict]) -> list[dict]:
    def env(key):
        return lambda r, w: table_mean(r["multi_env"][w]["table"], key)
    out = []
    for what, key, row, pairs, sep in (
            ("u rises empty < house < turtlebot3_world", "u_mean", "mean u", [("house", "empty"), (TB3, "house")], " < "),
            ("final speed falls empty > house > turtlebot3_world", "mean_final_speed", "final speed (m/s)",
             [("empty", "house"), ("house", TB3)], " > ")):
        parts = ordering(reps, pairs, env(key))
        seeds = sep.join(f"{seed.seed('5', w, row):g}" for w in ("empty", "house", TB3))
        out.append(claim(f"Table 5: {what}", seeds, {"pairs": len(parts)}, combine([p["verdict"] for p in parts]),
                         "paired t on each adjacent difference; all must hold", parts))
    return out


def unfamiliarity_claims(reps: list[dict]) -> list[dict]:
    """Not a table of the seed's but its premise, as issue #15 measures it: u, from the policy
    service's default estimator, is higher in the worlds the model never saw (Phase 4's
    states, offline)."""
    parts = ordering(reps, [("house", TB3), ("empty", TB3)],
                     lambda r, w: r["q2"]["sources"][DEFAULT_ESTIMATOR]["u_mean"][w])
    return [claim(f"u ({DEFAULT_ESTIMATOR}) is higher in house and empty, never trained on, than in {TB3}",
                  "its premise (its Table 5 shows empty lowest)", {"pairs": len(parts)},
                  combine([p["verdict"] for p in parts]),
                  "paired t on each difference of the Phase 4 states' mean u; both must hold", parts)]


def table6_claims(reps: list[dict]) -> list[dict]:
    speed = {n: seed.seed("6", n, "final speed (m/s)") for n, *_ in SEED_ABLATIONS}
    tiers = sorted(set(speed.values()), reverse=True)
    pairs = [(a, b) for upper, lower in zip(tiers, tiers[1:])
             for a in speed if speed[a] == upper for b in speed if speed[b] == lower]
    parts = ordering(reps, pairs, lambda r, n: table_mean(r["ablation"][n]["table"], "mean_final_speed"))
    order = " > ".join("/".join(n for n in speed if speed[n] == t) + f" {t:g}" for t in tiers)
    return [claim("Table 6: the five configurations' final speeds in the seed's order", order,
                  {"pairs": len(parts)}, combine([p["verdict"] for p in parts]),
                  "paired t on each pair of adjacent tiers; all must hold", parts)]


def safety_claims(reps: list[dict]) -> list[dict]:
    """Zero collisions and the clearance bound over every deployment with the shield on."""
    runs = [r for rep in reps for r in rep["runs"] if r["shield"]]
    n = len(runs)
    hits = sum(r["figures"]["collisions"] for r in runs)
    least = min((r["figures"]["min_clearance_m"] for r in runs if r["figures"]["min_clearance_m"] is not None),
                default=None)
    return [claim("zero collisions in every deployment, shield on (Tables 4, 5, 7)", "0",
                  {"runs": n, "collisions": hits, "rate_upper_95": zero_events_upper(n) if not hits else None},
                  REPRODUCED if n and not hits else NOT_REPRODUCED if hits else UNDECIDED, "count over all runs"),
            claim("min obstacle distance > 0.05 m, shield on (Table 7)", "> 0.05 m", {"min_clearance_m": least},
                  UNDECIDED if least is None else REPRODUCED if least > MIN_CLEARANCE_M else NOT_REPRODUCED,
                  "least ground-truth clearance over all runs")]


def table1_claims(reps: list[dict]) -> list[dict]:
    mse = mean_ci([r["phase1"]["card"]["metrics"]["test_mse"] for r in reps])
    bound = seed.TABLE1["test MSE"]
    return [claim(f"Table 1: baseline test MSE at most the seed's {bound:g}", f"{bound:g}", mse,
                  direction_verdict(shifted(mse, bound), -1), f"t interval of the mean against {bound:g}")]


def judge(reps: list[dict]) -> list[dict]:
    """Every claim for one regime's repetitions."""
    return (table1_claims(reps) + table3_claims(reps) + table5_claims(reps) + unfamiliarity_claims(reps)
            + table6_claims(reps) + safety_claims(reps))


# The open questions' comparisons: (what, (higher, lower) of the quantity, its getter). Each is
# paired within a repetition (same demonstrations, seeds and held-out states on both sides).
QUESTION_COMPARISONS = (
    ("Q1: labels chosen by u beat as many uniform ones (held-out MSE higher with uniform)",
     ("uniform", "highest u"),
     lambda r, arm: r["q1"]["arms"][arm]["held_out_mse"]),
    ("Q1: the seed's targeted drives (its own drives, more labels) beat uniform labels (held-out MSE higher with uniform)",
     ("uniform", "targeted"), lambda r, arm: r["q1"]["arms"][arm]["held_out_mse"]),
    ("Q2: a 5-member ensemble ranks the error better than MC dropout (Spearman within turtlebot3_world)",
     ("ensemble", "mc"), lambda r, e: r["q2"]["sources"][e]["spearman_u_error_tb3"]),
    ("Q2: a 5-member ensemble tells house from turtlebot3_world better than MC dropout (AUROC)",
     ("ensemble", "mc"), lambda r, e: r["q2"]["sources"][e]["auroc_house_vs_tb3"]),
    ("Q2: the shipped `reference` estimator ranks the error better than MC dropout (Spearman within turtlebot3_world)",
     ("reference", "mc"), lambda r, e: r["q2"]["sources"][e]["spearman_u_error_tb3"]),
    ("Q2: the shipped `reference` estimator ranks the error better than MC dropout (Spearman over the three worlds)",
     ("reference", "mc"), lambda r, e: r["q2"]["sources"][e]["spearman_u_error_all"]))


def question_verdicts(reps: list[dict]) -> list[dict]:
    """The open questions 1 and 2 as comparisons with a verdict each (the seed asks them, it
    claims no answer: `reproduced` here means the direction its method assumes holds)."""
    out = []
    for what, pair, value in QUESTION_COMPARISONS:
        try:
            [value(r, side) for r in reps for side in pair]
        except KeyError:   # a study run before the estimator or arm was asked about
            continue
        parts = ordering(reps, [pair], value)
        out.append(claim(what, "open question", {"pairs": 1}, parts[0]["verdict"],
                         "paired t on the difference per repetition", parts))
    return out


def totals(reps: list[dict]) -> dict:
    runs = [r for rep in reps for r in rep["runs"]]
    return {"deploy_runs": len(runs), "test_sim_s": float(sum(r["figures"].get("sim_time_s", 0) for r in runs)),
            "test_distance_m": float(sum(r["figures"].get("distance_m", 0) for r in runs)),
            "training_s": {k: [rep[k]["card"]["wall_s"] for rep in reps] for k in ("phase1", "phase2.5")}}


def conclude(m: dict) -> None:
    """The verdicts and totals of a study's metrics, from its repetitions (pure: `--report-only`
    recomputes them after a change here)."""
    m["claims"] = {g: judge(m["reps"][g]) for g in m["regimes"]}
    m["questions"] = {g: question_verdicts(m["reps"][g]) for g in m["regimes"]}
    m["totals"] = {g: totals(m["reps"][g]) for g in m["regimes"]}
