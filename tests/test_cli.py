"""The `wary` console script itself: its version, and the defaults every --help shows."""
from __future__ import annotations

import argparse
import re
import subprocess
import sys

import pytest

from tests.conftest import ROOT
from wary.cli import COMMANDS, build_parser


def test_version_is_the_package_s():
    done = subprocess.run([sys.executable, "-m", "wary.cli", "--version"], cwd=ROOT, capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == "wary 0.1.0", done.stdout + done.stderr   # pyproject.toml


def option_help(parser: argparse.ArgumentParser) -> dict[str, str]:
    """Each option's entry in the formatted --help, by its first option string."""
    entries, current = {}, None
    for line in parser.format_help().splitlines():
        m = re.match(r"  (-\S+)", line)
        if m:
            current = m[1].rstrip(",")
            entries[current] = line
        elif current and line.startswith("    "):
            entries[current] += " " + line.strip()
        else:
            current = None
    return entries


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_every_option_with_a_default_shows_it_in_help(command):
    parser = build_parser(command)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    entries = option_help(sub)
    for action in sub._actions:
        unset = action.default is None or action.default is False or action.default == [] \
            or action.default is argparse.SUPPRESS
        if not action.option_strings or unset:
            continue
        entry = " ".join(entries[action.option_strings[0]].split())
        assert "default" in entry, f"wary {command} {action.option_strings[0]}: {entry}"


@pytest.mark.parametrize("command, option, says", [
    ("up", "--seed", "(default: 0)"), ("up", "--world", "turtlebot3_world"), ("up", "--duration", "60"),
    ("soak", "--hours", "default"), ("replay", "--bind", "127.0.0.1"),
])
def test_the_defaults_a_new_user_missed(command, option, says):
    sub = next(a for a in build_parser(command)._actions if isinstance(a, argparse._SubParsersAction)).choices[command]
    assert says in " ".join(option_help(sub)[option].split())


def wary_help(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "wary.cli", *argv], cwd=ROOT, capture_output=True, text=True,
                          timeout=120)


def commands_in_help(text: str) -> list[str]:
    """The subcommands `wary --help` lists: the indented entries under its COMMAND heading."""
    listing = text.split("COMMAND\n", 2)[-1]
    return re.findall(r"^    (\w+)\s", listing, flags=re.M)


@pytest.mark.parametrize("flag", ["--help", "-h"])
def test_the_top_level_help_exits_0_and_lists_every_command(flag):
    done = wary_help(flag)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith("usage: wary") and done.stderr == ""
    # A summary with a % sign in it ("a 90% interval") reads as written.
    assert "90% interval" in " ".join(done.stdout.split())
    assert len(commands_in_help(done.stdout)) >= 10, done.stdout


def test_every_command_s_help_exits_0_and_prints_its_usage():
    commands = commands_in_help(wary_help("--help").stdout)
    assert commands, "wary --help listed no command"
    for command in commands:
        done = wary_help(command, "--help")
        assert done.returncode == 0 and done.stdout.startswith(f"usage: wary {command}"), \
            f"wary {command} --help: {done.returncode} {done.stderr[-400:]}"
