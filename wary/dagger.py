"""DAgger: the learner drives, the expert labels what it saw, the worthwhile labels are kept.

Each round: deploy the current model in the full stack (the stack launcher in lockstep, sim
driven by cmd_vel, policy with that --model and MC dropout seeded like the sim), the expert labelling every scan
(nav/<r>/expert, the stack's own), the recorder recording. From the recording every visited
scan is paired with its expert label and the policy's u (navpolicy.dataset). The gate keeps:

  uncertainty  scans with u > --u-threshold (the seed's Phase 2.5), the most uncertain first
  uniform      as many scans as `uncertainty` would keep, drawn at random (the control)
  all          every visited scan (classic DAgger)

at most --budget per round. The kept labels join all earlier data and the model is
retrained from scratch (the seed's recipe), as the seed did. Without --model, round 0
trains the first model on --data alone.

    OUT/round-0/model.pt            (only without --model)
    OUT/round-K/run-NN/             the run folders (run.mcap, logs, summary.json, config.json)
    OUT/round-K/labels.npz          the labels kept this round (a dataset `wary train` reads)
    OUT/round-K/model.pt            the model retrained on everything so far
    OUT/round-K/round.json          u of every visited state, which were uncertain, kept, the card
    OUT/dagger.json                 all rounds, the command line

Every model written carries a reference network (u `reference`, navpolicy/reference.py): by
default the one of --model (else the shipped model's), --reference-from FILE another's,
--no-reference none; its scales are fitted for each round's model on its held-out split.
--uncertainty picks the estimator the learner's policy runs, whose u the gate reads (default:
compose.yaml's).

Round K's runs start like `wary collect`'s with seed `--seed + 1000 K` (run 0 at --spawn or the
world's own spawn). Same arguments, same rounds, on the same machine: the stack runs in
lockstep and every random choice is seeded (a command the arbiter gives up on as stale
would break that; round.json counts them).

example (how the shipped model was made, models/README.md; no command writes over a shipped
model, so the result goes beside it):
  wary dagger --world turtlebot3_world --data data/phase1 --rounds 1 --duration 197 \\
      --gate uncertainty --u-threshold 0.20 --budget 1000 --out data/dagger --final models/dagger.pt
"""
from __future__ import annotations

import argparse
import json
import shlex
import shutil
from pathlib import Path

from common.bus import add_robot_arg
from common.contract import DEFAULT_WORLD, WORLDS
from common.files import atomic_write
from common.progress import Progress
from wary.collect import spawn_plan
from wary.errors import CommandError, Interrupted, UsageError, signal_of, warnings_as_lines
from wary.places import (
    MODEL_BYTES,
    RUN_BYTES_PER_SIM_S,
    add_overwrite_arg,
    check_output_place,
    make_output_place,
    refuse_writing_over_inputs,
)
from wary.stack import StackConfig, one_run
from wary.train import (
    add_reference_arguments,
    add_training_arguments,
    command_line,
    configs,
    note_partial_inputs,
    reference_for,
    reference_input,
    reference_line,
)

GATES = ("uncertainty", "uniform", "all")
ROUND_SEED_STRIDE = 1000   # round K's spawns and LiDAR noise use seed + 1000 K


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--world", default=DEFAULT_WORLD, help=f"{', '.join(WORLDS)} or an MJCF file (default {DEFAULT_WORLD})")
    p.add_argument("--data", nargs="+", required=True, metavar="PATH",
                   help="the initial data: recordings, folders of them, datasets (e.g. wary collect's output)")
    p.add_argument("--model", help="the model of round 1 (default: round 0 trains one on --data)")
    p.add_argument("--rounds", type=int, default=1, help="DAgger rounds (default 1)")
    p.add_argument("--duration", type=float, default=197.0, help="simulated seconds per run (default 197)")
    p.add_argument("--spawns", type=int, default=1, help="runs per round, from seeded spawns (default 1)")
    p.add_argument("--spawn", metavar="X,Y,YAW", help="first run's pose each round; write --spawn=X,Y,YAW")
    p.add_argument("--gate", choices=GATES, default="uncertainty", help="which labels to keep (default uncertainty)")
    p.add_argument("--u-threshold", type=float, default=0.20, help="uncertainty gate: keep u > this (default 0.20, the seed's)")
    p.add_argument("--budget", type=int, default=1000, help="most labels kept per round (default 1000)")
    p.add_argument("--out", required=True, help="folder of the rounds (created)")
    p.add_argument("--final", help="also write the last round's model here (e.g. models/dagger.pt; never a "
                                   "shipped model)")
    add_overwrite_arg(p, "--out's rounds and --final's model")
    p.add_argument("--name", default="dagger", help="model names: NAME-rK (default dagger)")
    p.add_argument("--uncertainty", metavar="ESTIMATOR",
                   help="the estimator the learner's policy runs and the gate reads: mc, novelty, combined, "
                        "ensemble or reference (default: compose.yaml's)")
    add_robot_arg(p)
    add_reference_arguments(p, "--model's, else models/driver.pt's")
    add_training_arguments(p)


def gate(u, kind: str, threshold: float, budget: int, rng) -> tuple:
    """Indices of the visited states to label, and those with u above the threshold."""
    import numpy as np

    uncertain = np.flatnonzero(u > threshold)          # NaN (no u) is never above
    by_u = uncertain[np.argsort(-u[uncertain], kind="stable")][:budget]
    if kind == "uncertainty":
        keep = by_u
    elif kind == "uniform":
        keep = rng.choice(len(u), size=len(by_u), replace=False)
    else:
        keep = rng.permutation(len(u))[:budget] if len(u) > budget else np.arange(len(u))
    return np.sort(keep), uncertain


def learner_run(world: str, duration: float, planned: dict, model: str, robot: str,
                options: dict[str, tuple[str, ...]] | None = None) -> StackConfig:
    """One DAgger rollout: `model` drives the full stack in lockstep, the expert labels every scan."""
    return StackConfig(world=world, duration=duration, seed=planned["sim_seed"], spawn=planned["spawn"],
                       lockstep=True, model=model, robot=robot,
                       only=("sim", "policy", "safety", "arbiter", "expert", "recorder"), options=options or {})


def train_round(folder: Path, data, config, name: str, command: str, source=None) -> dict:
    """Train round `name`'s model on `data` into folder/model.pt, carrying `source`'s reference
    network (a navpolicy.carry.ReferenceSource, or None)."""
    from navpolicy.carry import carry
    from navpolicy.modelfile import save_model
    from navpolicy.training import ConsoleProgress, model_card, summary_line, train

    print(f"\nwary dagger: training {name} on {len(data)} samples", flush=True)
    result = train(data, config, on_epoch=ConsoleProgress(config.epochs, label=name))
    card, judge = carry(source, result, data, config, model_card(result, data, config, name, command))
    sha = save_model(folder / "model.pt", result.net, card, result.novelty_reference, (), judge)
    print(f"wary dagger: {summary_line(result)}; {reference_line(card)}", flush=True)
    return {"path": str(folder / "model.pt"), "sha256": sha, "name": name, "metrics": card["metrics"],
            "wall_s": card["training"]["wall_s"], "weights_sha256": result.weights_sha256}


@warnings_as_lines("wary dagger")
def run(args: argparse.Namespace) -> int:
    from navpolicy import dataset
    from navpolicy.uncertainty import ESTIMATORS

    out = check_places(args)
    try:
        config, options = configs(args)
        if args.rounds < 1 or args.budget < 1 or args.spawns < 1 or not args.duration > 0:
            raise ValueError("--rounds, --budget and --spawns must be >= 1 and --duration > 0")
        if args.uncertainty is not None and args.uncertainty not in ESTIMATORS:
            raise ValueError(f"--uncertainty must be one of {', '.join(ESTIMATORS)}, not {args.uncertainty!r}")
        data = dataset.load(args.data, options, cache=args.cache or dataset.DEFAULT_CACHE)
        source = reference_of_rounds(args, data.prep)
    except (ValueError, dataset.DatasetError) as exc:
        raise UsageError(str(exc)) from None
    command = command_line()
    make_output_place(out)
    print(f"wary dagger: initial data {len(data)} samples ({data.report.line()})")
    record = {"command": command, "initial_samples": len(data), "rounds": [], "interrupted": False}
    try:
        model = dagger_rounds(args, out, data, config, options, record, source)
    except (Interrupted, KeyboardInterrupt) as exc:
        signum = exc.signum if isinstance(exc, Interrupted) else signal_of(exc)
        record["interrupted"] = True
        (out / "dagger.json").write_text(json.dumps(record, indent=1))
        raise Interrupted(signum, how_to_go_on(args, out, record)) from None
    (out / "dagger.json").write_text(json.dumps(record, indent=1))
    if args.final:
        with open(model["path"], "rb") as src, atomic_write(args.final) as dst:
            shutil.copyfileobj(src, dst)
        print(f"wary dagger: wrote {args.final} (sha256 {model['sha256']})")
    print(f"wary dagger: {args.rounds} round(s) in {out}; last model {model['path']}")
    return 0


def check_places(args: argparse.Namespace) -> Path:
    """--out and --final checked before any work: writable, with room for the runs, empty
    or new (else --overwrite), and never one of the inputs (--data's files and folders,
    --model, the model the reference network is read from) nor inside a --data folder.
    The folder --out, as a Path."""
    from navpolicy import dataset
    from navpolicy.modelcard import DEFAULT_MODEL

    try:
        files = dataset.expand(args.data)
    except dataset.DatasetError as exc:
        raise UsageError(str(exc)) from None
    inputs = files + [Path(d) for d in args.data if Path(d).is_dir()] + ([Path(args.model)] if args.model else []) \
        + reference_input(args, args.model or DEFAULT_MODEL)
    out = Path(args.out)
    refuse_writing_over_inputs(inputs, [out, *(out / f"round-{k}" for k in range(args.rounds + 1)), out / "dagger.json"])
    if args.final:
        refuse_writing_over_inputs(inputs, [args.final], "--final")
    runs = args.rounds * args.spawns
    check_output_place(out, need_bytes=int(runs * args.duration * RUN_BYTES_PER_SIM_S
                                           + (args.rounds + 1) * MODEL_BYTES), overwrite=args.overwrite)
    if args.final:
        check_output_place(args.final, "--final", folder=False, need_bytes=MODEL_BYTES, overwrite=args.overwrite)
    note_partial_inputs(files, "wary dagger")
    return out


def how_to_go_on(args: argparse.Namespace, out: Path, record: dict) -> str:
    """What an interrupted dagger kept, and the command that goes on from its last whole round."""
    done = record["rounds"]
    if not done:
        first = record.get("round_0")
        # Into a new --out: the old one is not empty, and holds round 0's model, an input then.
        again = (f"the same command with --model {first['path']} --out {out}-from-round-0" if first else
                 "the same command with --overwrite")
        return (f"no round was finished; kept what it wrote in {out} ({out / 'dagger.json'} says "
                f"\"interrupted\": true); to go on: {again}")
    last = done[-1]
    labels = [r["labels_file"] for r in done]
    rest = args.rounds - last["round"]
    again = ["wary", "dagger", "--data", *args.data, *labels, "--model", last["model"]["path"],
             "--rounds", str(rest), "--out", f"{out}-from-round-{last['round']}"]
    return (f"kept {len(done)} whole round(s) of {args.rounds} in {out} ({out / 'dagger.json'} says "
            f"\"interrupted\": true); to go on from round {last['round']}'s model and labels: "
            f"{shlex.join(again)} (with the same other options)")


def compose_estimator(compose: Path | None = None) -> str:
    """The --uncertainty compose.yaml's policy runs (the policy's own default, mc, when none)."""
    from wary.compose import COMPOSE_FILE, stack_services

    command = next(spec.command for spec in stack_services(compose or COMPOSE_FILE) if spec.name == "policy")
    for i, arg in enumerate(command):
        if arg.startswith("--uncertainty="):
            return arg.split("=", 1)[1]
        if arg == "--uncertainty" and i + 1 < len(command):
            return command[i + 1]
    return "mc"


def reference_of_rounds(args: argparse.Namespace, prep):
    """The reference network every round's model carries (navpolicy.carry.ReferenceSource,
    or None): --reference-from's, none with --no-reference, else --model's where it holds one,
    else the shipped model's. ValueError when the learner's estimator needs one and it has none."""
    from navpolicy.inference import ModelError, load
    from navpolicy.modelcard import DEFAULT_MODEL

    default = DEFAULT_MODEL
    if args.model and not args.reference_from and not args.no_reference:
        try:
            default = args.model if load(args.model).reference is not None else DEFAULT_MODEL
        except ModelError as exc:
            raise ValueError(str(exc)) from None
    source = reference_for(args, prep, default, "wary dagger")
    estimator = args.uncertainty or compose_estimator()
    if source is None and estimator == "reference":
        raise ValueError("the learner's policy runs --uncertainty reference, which needs a model with a reference "
                         "network: drop --no-reference, give --reference-from FILE, or choose another --uncertainty")
    return source


def dagger_rounds(args: argparse.Namespace, out: Path, data, config, options, record: dict, source=None) -> dict:
    """Round 0 (without --model) and every DAgger round, each written into its folder under
    `out` and appended to `record`; the last round's model. Every model carries `source`'s
    reference network (navpolicy.carry.ReferenceSource, or None)."""
    import numpy as np

    from navpolicy import dataset

    command = record["command"]
    if args.model:
        model = {"path": str(Path(args.model).resolve())}
    else:
        (out / "round-0").mkdir(exist_ok=True)
        model = train_round(out / "round-0", data, config, f"{args.name}-r0", command, source)
        record["round_0"] = model
    rng = np.random.default_rng(args.seed)
    for k in range(1, args.rounds + 1):
        folder = out / f"round-{k}"
        folder.mkdir(exist_ok=True)
        runs, seen = round_runs(args, k, folder, model["path"], options, data.prep)
        keep, uncertain = gate(seen.u, args.gate, args.u_threshold, args.budget, rng)
        labels = seen.subset(keep)
        labels_sha = labels.save(folder / "labels.npz")
        data = dataset.concat([data, labels])
        model = train_round(folder, data, config, f"{args.name}-r{k}", command, source)
        summary = {"round": k, "gate": args.gate, "u_threshold": args.u_threshold, "budget": args.budget,
                   "uncertainty": args.uncertainty or compose_estimator(), "runs": runs, "visited": len(seen),
                   "extraction": seen.report.as_dict(), "u": u_summary(seen.u, len(uncertain)),
                   "labels": len(labels), "labels_file": str(folder / "labels.npz"), "labels_sha256": labels_sha,
                   "aggregate_samples": len(data), "model": model,
                   "states": state_rows(seen, args.u_threshold, keep)}
        (folder / "round.json").write_text(json.dumps(summary, indent=1))
        record["rounds"].append({key: summary[key] for key in summary if key != "states"})
        print(f"wary dagger: round {k}: {len(seen)} states visited, {len(uncertain)} with u > "
              f"{args.u_threshold}, {len(labels)} labels kept ({args.gate}), {len(data)} samples in all; "
              f"collisions {[r['figures'].get('collisions') for r in runs]}; test mse "
              f"{model['metrics']['test_mse']:.5f}", flush=True)
    return model


def round_runs(args: argparse.Namespace, k: int, folder: Path, model: str, options, prep) -> tuple:
    """Round k's learner runs into folder/run-NN: (the runs' records, the visited states)."""
    from navpolicy import dataset

    policy = {"policy": ("--uncertainty", args.uncertainty)} if args.uncertainty else {}
    visited, runs = [], []
    for j, planned in enumerate(spawn_plan(args.world, args.spawns, args.seed + ROUND_SEED_STRIDE * k, args.spawn)):
        print(f"\nwary dagger: round {k}/{args.rounds}, run {j + 1}/{args.spawns}: {model} drives, "
              f"spawn {planned['spawn'] or 'the world default'}", flush=True)
        progress = Progress(f"wary dagger: round {k}, run {j + 1}", args.duration, "simulated s")
        try:
            result = one_run(learner_run(args.world, args.duration, planned, model, args.robot, policy),
                             folder / f"run-{j:02d}", status=lambda summary: progress.update(summary.sim_time_s))
            progress.update(args.duration)
            visited.append(dataset.extract(result.recording, options, prep, cache=None))
        except (RuntimeError, dataset.DatasetError) as exc:
            progress.close()
            raise CommandError(str(exc)) from None
        except BaseException:
            progress.close()
            raise
        runs.append({**planned, "recording": str(result.recording), "visited": len(visited[-1]),
                     "figures": result.figures})
    return runs, dataset.concat(visited)


def u_summary(u, above: int) -> dict | None:
    """Median, 90th percentile and largest u of the visited states that have one."""
    import numpy as np

    u = u[np.isfinite(u)]
    return {"median": float(np.median(u)), "p90": float(np.quantile(u, 0.9)), "max": float(u.max()),
            "above_threshold": above} if len(u) else None


def state_rows(seen, threshold: float, keep) -> dict:
    """round.json's table of every visited state: its run, seq, stamp, u, and whether it was
    uncertain and kept."""
    import numpy as np

    kept = set(keep.tolist())
    return {"columns": ["run", "seq", "stamp", "u", "uncertain", "kept"],
            "rows": [[int(seen.origin[i]), int(seen.seq[i]), float(seen.stamp[i]),
                      None if np.isnan(seen.u[i]) else float(seen.u[i]), bool(seen.u[i] > threshold), i in kept]
                     for i in range(len(seen))]}
