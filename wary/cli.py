"""`wary`: one console script for every user-facing command.

Each command lives in its own module under `wary/` that defines `add_arguments(parser)` and
`run(args) -> int`; only the command being run is imported. This file names them and ends
every one the same way (wary/errors.py, docs/cli.md): one line `wary <command>: error: ...`,
exit status 2 for a usage error, 1 for a failure, 130 for Ctrl-C and 143 for SIGTERM, and a
traceback only with --debug.
"""
from __future__ import annotations

import argparse
import importlib
import signal
import sys
import threading
import traceback
from importlib.metadata import PackageNotFoundError, version

from common.options import OneLineParser
from common.process import exit_without_teardown, keep_freed_memory
from wary.errors import CommandError, Interrupted, Terminated, UsageError, signal_exit_status, signal_of

COMMANDS = {
    "up": ("wary.up", "run the stack from compose.yaml as local processes"),
    "replay": ("wary.replay", "a recording into rerun (--save/--spawn/--serve-web) or back onto the bus"),
    "export": ("wary.export", "a recording into an MCAP file Foxglove's panels read (--foxglove OUT.mcap)"),
    "collect": ("wary.collect", "record the scripted expert driving (demonstrations to train on)"),
    "train": ("wary.train", "train the policy on recordings or datasets (the seed's recipe)"),
    "dagger": ("wary.dagger", "DAgger rounds: deploy, let the expert label, gate, aggregate, retrain"),
    "bench": ("wary.bench", "benchmarks against naive baselines and the transport floor (JSON + table)"),
    "reproduce": ("wary.reproduce", "the seed's whole study and its open questions, into a report"),
    "soak": ("wary.soak", "the full stack in lockstep for hours of simulated time: errors, collisions, memory"),
    "calibrate": ("wary.calibrate", "every uncertainty estimator on seeded state sets: AUROC, Spearman, AURC, cost"),
    "pretrain": ("wary.pretrain", "the driver for any building: one network taught on many generated buildings"),
    "reference": ("wary.reference", "give a model the learned error estimate: a reference model of the expert (u reference)"),
    "conformal": ("wary.conformal", "give a model its conformal bands: per command, a 90% interval for v and for w"),
    "campaign": ("wary.campaign.command", "a matrix of seeded lockstep runs on a pool of stacks: results.csv, resumable"),
    "stress": ("wary.stress", "the safety layer against wrong, confident policies in many worlds: contacts, clearance"),
    "topics": ("wary.topics", "join a running stack (NAV_CONNECT): the keys on its bus, their rates and publishers"),
    "echo": ("wary.echo", "join a running stack (NAV_CONNECT): one key's messages, decoded, one per line"),
    "status": ("wary.status", "join a running stack (NAV_CONNECT): every live service's status and counters"),
}


class HelpFormatter(argparse.RawDescriptionHelpFormatter, argparse.ArgumentDefaultsHelpFormatter):
    """The description as written, and each option's default after its help, where the
    option has one and its help does not already say it."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        # `is`, not `in`: a default of 0 is a default to show, though 0 == False.
        unset = action.default is None or action.default is False or action.default == [] \
            or action.default is argparse.SUPPRESS
        if unset or "default" in text or not action.option_strings:
            return text
        return super()._get_help_string(action)


class Parser(OneLineParser):
    """argparse's parser, whose errors are the CLI's usage errors: one line, not the usage block."""

    def error(self, message: str):
        raise UsageError(f"{message} (see {self.prog} --help)")


def package_version() -> str:
    try:
        return version("wary")
    except PackageNotFoundError:   # run from a checkout that was never installed
        return "unknown (not installed: pip install -e .)"


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; only `command`'s module is imported and given its options, so that
    `wary --help` and each command's start-up never pay for the others' imports."""
    parser = Parser(
        prog="wary", description="wary: uncertainty-aware imitation learning for safe indoor "
                                 "navigation, as Zenoh services over MuJoCo.")
    parser.add_argument("--version", action="version", version=f"wary {package_version()}")
    parser.add_argument("--debug", action="store_true",
                        help="show the traceback of an error (also accepted after the command)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", required=True)
    for name, (module_name, summary) in COMMANDS.items():
        # argparse %-formats a help text (for %(default)s and the like); a summary is plain
        # text ("a 90% interval"), so its % signs are escaped.
        help_text = summary.replace("%", "%%")
        if name != command:
            sub.add_parser(name, help=help_text)
            continue
        module = importlib.import_module(module_name)
        p = sub.add_parser(name, help=help_text, description=module.__doc__,
                           formatter_class=HelpFormatter)
        module.add_arguments(p)
        p.set_defaults(_run=module.run)
    return parser


def _terminated(signum, frame):
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    # --debug anywhere: it is the whole CLI's, and a user adds it to the command that failed.
    debug = "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    command = next((a for a in argv if not a.startswith("-")), None)
    command = command if command in COMMANDS else None
    prog = f"wary {command}" if command else "wary"
    keep_freed_memory()   # the in-process passes (calibrate, stress, the study) reuse their heap
    in_main_thread = threading.current_thread() is threading.main_thread()
    if in_main_thread:
        # SIGINT too: a command started in a script's background job inherits it ignored.
        previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _terminated),
                    signal.SIGINT: signal.signal(signal.SIGINT, signal.default_int_handler)}
    try:
        args = build_parser(command).parse_args(argv)
        return args._run(args) or 0
    except Interrupted as exc:
        print(f"\n{prog}: interrupted ({exc.signal_name}): {exc.kept}", file=sys.stderr)
        return exc.exit_status
    except KeyboardInterrupt as exc:
        signum = signal_of(exc)
        if debug:
            traceback.print_exc()
        print(f"\n{prog}: interrupted ({signal.Signals(signum).name}) before it finished", file=sys.stderr)
        return signal_exit_status(signum)
    except CommandError as exc:
        if debug:
            traceback.print_exc()
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except SystemExit as exc:
        if not isinstance(exc.code, str):
            raise
        # A library's own one-line exit (common/bus.py's endpoints, a Zenoh config file).
        print(f"{prog}: error: {exc.code.removeprefix('error: ')}", file=sys.stderr)
        return getattr(exc, "exit_status", 1)
    except Exception as exc:
        if debug:
            traceback.print_exc()
        reason = (str(exc).strip().splitlines() or [""])[0]
        print(f"{prog}: error: {type(exc).__name__}{': ' + reason if reason else ''} "
              f"(--debug shows where)", file=sys.stderr)
        return 1
    finally:
        if in_main_thread:
            for signum, handler in previous.items():
                signal.signal(signum, handler)


def run() -> None:
    """The `wary` command: main(), then an exit that skips torch's second of teardown
    (common.runtime.exit_without_teardown)."""
    try:
        status = main()
    except SystemExit as exc:   # --help, and what main lets through: the status it carries
        status = exc.code
    exit_without_teardown(status)


if __name__ == "__main__":
    run()
