"""Train the behaviour-cloning policy on recordings or datasets, in this process.

The same trainer as the trainer service (navpolicy/training.py): the seed's recipe by
default (MSE, Adam lr 1e-3, batch 32, 100 epochs, seeded 80/20 split), deterministic on the
CPU. Inputs: recordings (.mcap), ROS 2 bags (a rosbag2 folder, or one ROS 2 .mcap or .db3:
a robot's /scan and /cmd_vel, each scan labelled with the command received after it, see
docs/ros2.md), folders of them (e.g. a `wary collect` output) and datasets (.npz, e.g. a
DAgger round's labels). Writes the model and its card (navpolicy/modelfile.py).

examples:
  wary train data/phase1 --out models/phase1.pt
  wary train data/phase1 data/dagger/round-1/labels.npz --out models/mine.pt --epochs 50
  wary train teleop.mcap --join stamp --tolerance 0.1 --out models/teleop.pt
  wary train rosbag2_2026_12_20-10_00_00 --out models/tb3.pt                  a robot's bag
  wary train data/phase1 --out models/mine.pt --reference-from models/other.pt

The model carries a reference network for `--uncertainty reference` (navpolicy/reference.py):
the shipped model's (models/driver.pt) unless --reference-from names another file or
--no-reference asks for none. The reference is a judge trained on a broad expert corpus,
independent of the policy, so it is taken as it is; its scales are fitted for the new policy
on the training run's held-out split (docs/uncertainty.md, "Carried to every new model").
"""
from __future__ import annotations

import argparse
import shlex
import sys
from dataclasses import fields
from pathlib import Path

from wary.errors import Interrupted, UsageError, signal_of, warnings_as_lines
from wary.places import MODEL_BYTES, add_overwrite_arg, check_output_place, refuse_writing_over_inputs


def command_line() -> str:
    """The command as typed, for model cards and records."""
    return "wary " + shlex.join(sys.argv[1:])


def add_training_arguments(p: argparse.ArgumentParser) -> None:
    """One option per TrainConfig and ExtractOptions field (wary dagger shares them)."""
    from navpolicy.dataset import JOINS, ExtractOptions
    from navpolicy.training import HOLDOUTS, LOADERS, TrainConfig

    g = p.add_argument_group("training (defaults: the seed's recipe)")
    for f in fields(TrainConfig):
        kind = {"int": int, "float": float, "str": str}[f.type]
        extra = {"loader": {"choices": LOADERS}, "holdout": {"choices": HOLDOUTS}}.get(f.name, {})
        g.add_argument("--" + f.name.replace("_", "-"), type=kind, default=f.default,
                       help=f"(default {f.default})", **extra)
    g = p.add_argument_group("extraction of recordings")
    g.add_argument("--join", choices=JOINS, default=ExtractOptions.join,
                   help="pair scans with labels of the same seq, or nearest in stamp/receipt time (default seq)")
    g.add_argument("--tolerance", type=float, default=ExtractOptions.tolerance,
                   help="seconds a nearest-time label may lie from its scan (default 0.1)")
    g.add_argument("--cache", default=None, help="where extracted arrays are cached (default data/cache)")
    g = p.add_argument_group("ROS 2 bags (a rosbag2 folder, or one .mcap or .db3 of a robot)")
    g.add_argument("--scan-topic", help="the LaserScan topic (default: the only one, or /scan)")
    g.add_argument("--cmd-topic", help="the Twist or TwistStamped topic (default: the only one, or /cmd_vel)")
    g.add_argument("--lag", default=",".join(map(str, ExtractOptions.lag)), metavar="EARLIEST,LATEST",
                   help="seconds after a scan's receipt in which the command answering it is received; "
                        "the newest there is its label (default %(default)s, measured: docs/ros2.md)")
    g.add_argument("--idle-after", type=float, default=ExtractOptions.idle_after, metavar="S",
                   help="zero commands for longer than this are the operator not driving: their scans "
                        "are dropped (default %(default)s)")


def add_reference_arguments(p: argparse.ArgumentParser, default: str) -> None:
    """--reference-from and --no-reference (wary train, wary dagger)."""
    g = p.add_argument_group("the reference network (u `reference`, docs/uncertainty.md)")
    g = g.add_mutually_exclusive_group()
    g.add_argument("--reference-from", metavar="FILE",
                   help=f"take this model file's reference network (default: {default}); its scales are "
                        f"fitted for the new model on its held-out split")
    g.add_argument("--no-reference", action="store_true",
                   help="write the model without a reference network (the policy then refuses "
                        "--uncertainty reference for it)")


def reference_for(args: argparse.Namespace, prep, default, prog: str):
    """The ReferenceSource the new model will carry: --reference-from's (ValueError when it
    cannot be used), none with --no-reference, else `default`'s when it holds a usable one
    (a note on stderr when not)."""
    from navpolicy.carry import reference_source
    from navpolicy.network import NetConfig

    if getattr(args, "no_reference", False):
        return None
    explicit = getattr(args, "reference_from", None)
    source, why = reference_source(explicit or default, NetConfig(), prep, explicit=explicit is not None)
    if why:
        print(f"{prog}: note: {why}", file=sys.stderr)
    return source


def reference_line(card: dict) -> str:
    """What the written model's card says of its reference network, in a few words."""
    section = card.get("reference")
    if section is None:
        return "no reference network (--uncertainty reference refuses this model)"
    return (f"reference network from {section['taken_from']}, scales gap {section['scales']['gap_at_quantile']:.4f} "
            f"MC u {section['scales']['mc_at_quantile']:.4f} novelty {section['scales']['novelty_at_quantile']:.3f}")


def configs(args: argparse.Namespace):
    """(TrainConfig, ExtractOptions) from parsed options; ValueError names a bad one."""
    from common.scan_pairing import LagWindow
    from navpolicy.dataset import ExtractOptions
    from navpolicy.training import TrainConfig

    lag = LagWindow.parse(args.lag)
    return (TrainConfig.from_options(vars(args)),
            ExtractOptions(join=args.join, tolerance=args.tolerance, scan_topic=args.scan_topic,
                           cmd_topic=args.cmd_topic, lag=(lag.earliest, lag.latest), idle_after=args.idle_after))


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("inputs", nargs="+", metavar="RECORDING",
                   help=".mcap recordings, ROS 2 bags, folders of them, or .npz datasets")
    p.add_argument("--out", required=True, help="the model file to write, e.g. models/NAME.pt")
    add_overwrite_arg(p, "--out's model")
    p.add_argument("--name", help="the model's name, published as policy.model (default: the file's stem)")
    p.add_argument("--ensemble", type=int, default=1, metavar="N",
                   help="train N members with seeds SEED..SEED+N-1 into one file, for the policy's "
                        "--uncertainty ensemble (member 1 is the model N=1 gives; default 1)")
    add_reference_arguments(p, "models/driver.pt, the shipped model's")
    add_training_arguments(p)


def train_model(inputs: list, out: str | Path, config, options=None, name: str | None = None,
                cache: str | Path | None = None, progress: bool = True, ensemble: int = 1,
                reference=None) -> dict:
    """Train on recordings/datasets and write the model file (with `ensemble` > 1, that many
    members, seeds config.seed onwards); returns its card as written (navpolicy.modelfile).
    `reference`: options with reference_from and no_reference (None: the shipped model's
    reference). ValueError or DatasetError names unusable inputs."""
    from navpolicy import dataset
    from navpolicy.carry import carry
    from navpolicy.modelcard import DEFAULT_MODEL
    from navpolicy.modelfile import load_model, save_model
    from navpolicy.training import ConsoleProgress, model_card, summary_line, train, train_ensemble

    if ensemble < 1:
        raise ValueError(f"--ensemble must be at least 1, got {ensemble}")
    data = dataset.load(inputs, options or dataset.ExtractOptions(), cache=cache or dataset.DEFAULT_CACHE)
    print(f"wary train: {len(data)} samples from {len(data.sources)} file(s): {data.report.line()}")
    source = reference_for(reference or argparse.Namespace(), data.prep, DEFAULT_MODEL, "wary train")
    name = name or Path(out).stem
    on_epoch = ConsoleProgress(config.epochs) if progress else None
    if ensemble == 1:
        result = train(data, config, on_epoch=on_epoch)
        card, others = model_card(result, data, config, name, command_line()), []
    else:
        members = train_ensemble(data, config, ensemble, on_epoch=on_epoch)
        result, others = members.first, members.others
        card = {**model_card(result, data, config, name, command_line()), "ensemble": members.card}
    card, judge = carry(source, result, data, config, card)
    sha = save_model(out, result.net, card, result.novelty_reference, others, judge)
    print(f"wary train: {summary_line(result)}\nwary train: wrote {out} ({name}, sha256 {sha}); "
          f"{reference_line(card)}")
    return load_model(out).card


def reference_input(args: argparse.Namespace, default) -> list[Path]:
    """The model file a run reads the reference network from (an input like any other):
    --reference-from's, none with --no-reference, else `default`."""
    if getattr(args, "no_reference", False):
        return []
    explicit = getattr(args, "reference_from", None)
    if explicit is not None and not Path(explicit).is_file():
        raise UsageError(f"--reference-from {explicit}: no such file")
    return [Path(explicit or default)]


def check_training_places(args: argparse.Namespace) -> None:
    """UsageError before any work when the model file (of --ensemble members) cannot be
    written at --out, exists (without --overwrite), or would be written over one of the
    inputs (a recording, a dataset, a file in a folder given, the reference's model)."""
    from navpolicy import dataset
    from navpolicy.modelcard import DEFAULT_MODEL

    try:
        files = dataset.expand(args.inputs)
    except dataset.DatasetError as exc:
        raise UsageError(str(exc)) from None
    refuse_writing_over_inputs(files + reference_input(args, DEFAULT_MODEL), [args.out])
    check_output_place(args.out, folder=False, need_bytes=MODEL_BYTES * max(args.ensemble, 1),
                       overwrite=args.overwrite)
    note_partial_inputs(files, "wary train")


def note_partial_inputs(files: list, prog: str) -> None:
    """One line on stderr for each recording whose run was cut short (wary train, wary dagger)."""
    from common.recording import partial_note

    for note in filter(None, map(partial_note, files)):
        print(f"{prog}: note: {note}", file=sys.stderr)


@warnings_as_lines("wary train")
def run(args: argparse.Namespace) -> int:
    try:     # from the first import on: Ctrl-C at any moment leaves no model file behind
        from navpolicy import dataset

        check_training_places(args)
        config, options = configs(args)
        card = train_model(args.inputs, args.out, config, options, args.name, args.cache, ensemble=args.ensemble,
                           reference=args)
    except KeyboardInterrupt as exc:
        raise Interrupted(signal_of(exc), f"nothing written: {args.out} is written only once training "
                                          f"ends") from None
    except (ValueError, dataset.DatasetError) as exc:
        raise UsageError(str(exc)) from None
    if "conformal" not in card:   # the policy serves it without bands: say once how to add them
        print(f"wary train: no conformal bands (band_v, band_w) yet: `wary conformal --model {args.out} --out "
              f"CALIBRATED.pt` adds them, about a minute (docs/training.md, \"Conformal bands\")")
    return 0
