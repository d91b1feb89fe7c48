"""The questions the seed left open, asked in every repetition (cheap: offline or few trainings).

  Q1  which labels should DAgger add? none (the Phase 1 model), the Phase 2 rollout's visited
      states with u > 0.20 (our former Phase 2.5: the seed's gate on the learner's own states,
      retrained by the same recipe), the same rollout's K states of highest u or K states drawn
      uniformly (the seed's open question 1 at equal labels: K a quarter of the rollout's
      states), or the seed's targeted drives (the Phase 2.5 model); scored against the expert
      on the Phase 4 states of house and turtlebot3_world, which no model trained on (the Phase
      2.5 model drove them)
  Q2  which uncertainty source? the policy service's estimators as they are (`--uncertainty
      mc|novelty|combined|reference`, navpolicy/inference.py) on the Phase 2.5 model, and a 5-member
      deep ensemble trained on the Phase 2.5 model's data (its member 1 is that model), offline
      on the Phase 4 states
  Q3  thresholds learned from data (u quantiles on the Phase 2.5 model's held-out split)
      against the seed's fixed 0.10 / 0.15, offline on the same states
"""
from __future__ import annotations

import numpy as np

from common.contract import DEFAULT_WORLD as TB3
from common.contract import U_HIGH, U_MEDIUM
from wary.study.seed import MC_SAMPLES, U_GATE
from wary.study.statistics import auroc, risk_coverage, spearman

Q1_ARMS = ("none", "u > 0.20", "highest u", "uniform", "targeted")
# `reference` (compose.yaml's) where the model file carries a reference network, as `wary train`
# gives it; `ensemble` from the 5-member model trained for Q2.
ESTIMATORS = ("mc", "novelty", "combined", "reference", "ensemble")
Q1_SHARE = 0.25         # the labels of Q1's equal-budget arms, as a share of the Phase 2 rollout
ENSEMBLE_MEMBERS = 5     # Lakshminarayanan et al. 2017's usual size, as models/ensemble.pt
THRESHOLD_QUANTILES = (0.90, 0.99)   # learned tau_m, tau_h: u quantiles on familiar states


def predictor(path):
    """The Predictor (navpolicy/inference.py) of a model file, T = the seed's MC passes."""
    from navpolicy.inference import Predictor
    return Predictor.load(path, samples=MC_SAMPLES, seed=0)


def mc_predict(predictor, x: np.ndarray, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """MC-dropout mean command (N, 2) and u (N,) for preprocessed scans, as the policy computes them
    (the passes of the predictor, masks seeded `seed` afresh; float32 statistics)."""
    import torch

    from navpolicy.inference import mask_rng

    outs = predictor.passes(torch.from_numpy(x), rng=mask_rng(seed)).numpy()
    sigma = outs.std(1)
    return outs.mean(1), np.hypot(sigma[:, 0], sigma[:, 1])


def held_out(rep, worlds=(TB3, "house")):
    """The Phase 4 states of `worlds`, expert-labelled, and which world each came from."""
    from navpolicy import dataset

    parts, names = [], []
    for world in worlds:
        paths = [rep.out / r["recording"] for r in rep.m["multi_env"][world]["runs"]]
        parts.append(dataset.load(paths, cache=rep.folder / "cache"))
        names += [world] * len(parts[-1])
    return dataset.concat(parts), np.array(names)


def q1_labels(rep) -> None:
    from navpolicy import dataset
    from wary.dagger import gate

    folder = rep.folder / "q1"
    folder.mkdir(parents=True, exist_ok=True)
    visited = dataset.load([rep.out / r["recording"] for r in rep.m["phase2"]["runs"]], cache=rep.folder / "cache")
    rng = np.random.default_rng(rep.seeds["training"])
    # A share of the rollout, not all of it: the targeted drives label ~990 states and the
    # rollout has ~226, so "as many" would take every state and make both arms one.
    budget = max(1, int(Q1_SHARE * len(visited)))
    chosen = {"u > 0.20": gate(visited.u, "uncertainty", U_GATE, len(visited), rng)[0],
              "highest u": np.sort(np.argsort(-np.nan_to_num(visited.u, nan=-np.inf), kind="stable")[:budget]),
              "uniform": np.sort(rng.choice(len(visited), size=budget, replace=False))}
    models = {"none": ("phase1", 0), "targeted": ("phase2.5", rep.m["phase2.5"]["labels"])}
    for arm, keep in chosen.items():
        name = "q1-" + arm.replace(" ", "-").replace(">", "gt")
        inputs = [rep.folder / "phase1" / "data"]
        if len(keep):
            visited.subset(keep).save(folder / f"{name}.npz")
            inputs.append(folder / f"{name}.npz")
        rep.train(name, inputs, rep.plan.epochs)
        models[arm] = (name, len(keep))
    test, _ = held_out(rep)
    arms = {}
    for arm in Q1_ARMS:
        name, labels = models[arm]
        pred, u = mc_predict(predictor(rep.model(name)), test.x)
        arms[arm] = {"labels": int(labels), "held_out_mse": float(np.mean((pred - test.y) ** 2)),
                     "held_out_u": float(u.mean())}
    rep.m["q1"] = {"visited": len(visited), "held_out_states": len(test), "budget": budget, "arms": arms}


def estimator_u(predictor, x: np.ndarray) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """(command (N, 2), u (N,)) of each estimator for preprocessed scans, as the policy service
    publishes them (Predictor.judge of mc_predict's passes; the sim's scans have no NaN beams);
    `ensemble` only for a model file of several members: their mean command and spread."""
    import torch

    pred, u_mc = mc_predict(predictor, x)
    xt, no_nan = torch.from_numpy(x), np.zeros(len(x))
    from navpolicy.inference import available

    out = {e: (pred, predictor.like(e).judge(xt, no_nan, pred, None, u_mc).u) for e in ESTIMATORS
           if e != "ensemble" and e in available(predictor.model)}
    if predictor.model.members:
        ensemble = predictor.like("ensemble")
        rows = ensemble.summary(xt)
        out["ensemble"] = (rows[:, :2], ensemble.judge(xt, no_nan, rows[:, :2], rows[:, 2:4], rows[:, 4]).u)
    return out


def asked_estimators(m: dict) -> list[str]:
    """The ESTIMATORS every repetition of a study's metrics answered Q2 for (a study run before
    one was asked has none of it)."""
    reps = [r for g in m["regimes"] for r in m["reps"][g]]
    return [e for e in ESTIMATORS if all(e in r["q2"]["sources"] for r in reps)]


def q2_sources(rep) -> None:
    inputs = [rep.folder / "phase1" / "data", rep.folder / "phase2.5" / "data"]
    rep.train("q2-ensemble", inputs, rep.plan.epochs, ensemble=ENSEMBLE_MEMBERS)
    test, world = held_out(rep, (TB3, "house", "empty"))
    estimates = estimator_u(predictor(rep.model("phase2.5")), test.x)
    estimates["ensemble"] = estimator_u(predictor(rep.model("q2-ensemble")), test.x)["ensemble"]
    is_tb3 = world == TB3
    out = {"states": {w: int(np.sum(world == w)) for w in (TB3, "house", "empty")}, "sources": {}}
    for name, (command, u) in estimates.items():
        sq = np.sum((command - test.y) ** 2, axis=1)      # the error of the command this estimator rides with
        familiar_or = lambda w: (world == w) | is_tb3   # noqa: E731
        out["sources"][name] = {
            "auroc_house_vs_tb3": auroc(u[familiar_or("house")], world[familiar_or("house")] == "house"),
            "auroc_empty_vs_tb3": auroc(u[familiar_or("empty")], world[familiar_or("empty")] == "empty"),
            "spearman_u_error_tb3": spearman(u[is_tb3], np.sqrt(sq[is_tb3])),
            "spearman_u_error_all": spearman(u, np.sqrt(sq)),
            "aurc_tb3": risk_coverage(u[is_tb3], sq[is_tb3] / 2)["aurc"],
            "u_mean": {w: float(u[world == w].mean()) for w in (TB3, "house", "empty")},
            "high_pct": {w: float(100 * np.mean(u[world == w] > U_HIGH)) for w in (TB3, "house", "empty")}}
    rep.m["q2"] = out


def q3_thresholds(rep) -> None:
    import torch

    from navpolicy import dataset
    from navpolicy.training import TrainConfig
    from navpolicy.training import held_out as split

    model = predictor(rep.model("phase2.5"))
    data = dataset.load([rep.folder / "phase1" / "data", rep.folder / "phase2.5" / "data"], cache=rep.folder / "cache")
    config = TrainConfig.from_options(model.model.card["training"])
    _, test_idx = split(data, config, torch.Generator().manual_seed(config.seed))
    u = mc_predict(model, data.x[test_idx.numpy()])[1]
    tau_m, tau_h = (float(np.quantile(u, q)) for q in THRESHOLD_QUANTILES)
    test, world = held_out(rep)
    u_visited = mc_predict(model, test.x)[1]
    flag = {kind: {w: float(100 * np.mean(u_visited[world == w] > t)) for w in (TB3, "house")}
            for kind, t in (("fixed", U_HIGH), ("learned", tau_h))}
    rep.m["q3"] = {"tau_m": tau_m, "tau_h": tau_h, "fixed": [U_MEDIUM, U_HIGH], "held_out_states": int(len(u)),
                   "high_pct": flag}
