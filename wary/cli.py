"""`wary`: one console script for every user-facing command.

Each command lives in its own module under `wary/` that defines `add_arguments(parser)` and
`run(args) -> int`, and keeps heavy imports (torch, mujoco, rerun) inside `run` so that
`wary --help` stays fast. This file only names them.
"""
from __future__ import annotations

import argparse
import importlib
import sys

COMMANDS = {
    "up": ("wary.up", "run the stack from compose.yaml as local processes"),
    "replay": ("wary.replay", "a recording into rerun (--save/--spawn/--serve-web) or back onto the bus"),
    "collect": ("wary.collect", "record the scripted expert driving (demonstrations to train on)"),
    "train": ("wary.train", "train the policy on recordings or datasets (the seed's recipe)"),
    "dagger": ("wary.dagger", "DAgger rounds: deploy, let the expert label, gate, aggregate, retrain"),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="wary", description="wary: uncertainty-aware imitation learning for safe indoor "
                                 "navigation, as Zenoh services over MuJoCo.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module_name, help_text) in COMMANDS.items():
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=help_text, description=module.__doc__,
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args._run(args) or 0


if __name__ == "__main__":
    sys.exit(main())
