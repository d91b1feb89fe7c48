"""A service's options from its config dataclass: one definition of each option's name, type,
default and meaning, from which the command line, `--config FILE` and the docs' table come.

    @dataclass(frozen=True)
    class SafetyConfig:
        risk_profile: str = option("footprint", "risk profile", metavar="NAME")

        def __post_init__(self):           # checks: a ValueError is the one-line error
            ...

    parser = options.parser_for(SafetyConfig, prog="python -m services.safety", description="...")
    add_bus_args(parser)                   # the contract's common options stay common/bus.py's
    config, args = options.parse(SafetyConfig, parser, argv)

A field `risk_profile` is the option `--risk-profile`. Types: str, int, float, `X | None`
(None: not given, the field's doc says what then), bool (a flag, off by default) and
tuple[str, ...] (a repeatable option). `to_argv(config)` is the command line that gives a
config back (`argv_of(cls, values)` that of some fields' values); `from_argv(cls, argv)`
reads one out of a command (the launcher's, which plans each service as its config);
`checked_values(cls, values, where)` judges a map of field names to values (a --config
file's, `wary up --config`'s); `markdown_table(cls)` is the docs' table.
`--config FILE` reads a YAML map of field names to values; the command line overrides the
file; a key the config does not have is refused in one line naming it. A check in
`__post_init__` runs for a config from the command line, a file or code alike.

    python -m common.options services/NAME/README.md...   # rewrite each README's options table
"""
from __future__ import annotations

import argparse
import dataclasses
import importlib
import re
import sys
import types
import typing
from pathlib import Path
from typing import Any

import yaml

# The default of an option that must be given, on the command line or in the --config file.
REQUIRED = dataclasses.MISSING


def option(default: Any, doc: str, *, metavar: str | None = None) -> Any:
    """A config field: its default (or REQUIRED) and the one line of help that says what it is."""
    return dataclasses.field(default=default, metadata={"doc": doc, "metavar": metavar})


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _base_type(hint: Any) -> Any:
    """`float` for `float | None`; the type itself otherwise."""
    if isinstance(hint, types.UnionType):
        return next(t for t in typing.get_args(hint) if t is not type(None))
    return hint


def _fields(cls: type) -> list[tuple[dataclasses.Field, Any]]:
    hints = typing.get_type_hints(cls)
    return [(f, hints[f.name]) for f in dataclasses.fields(cls)]


class OneLineParser(argparse.ArgumentParser):
    """argparse's parser whose usage errors are one line naming what was wrong and where help
    is, exit 2, instead of the whole usage block above argparse's own line."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Refusing(argparse.ArgumentParser):
    """A parser whose error is a ValueError with argparse's message, not an exit: for reading
    a command (the launcher's), not for a program's own command line."""

    def error(self, message: str):
        raise ValueError(message)


def parser_for(cls: type, prog: str, description: str, epilog: str | None = None,
               refusing: bool = False) -> argparse.ArgumentParser:
    """An ArgumentParser with one option per field of `cls`, and --config FILE; `refusing`:
    a bad option is a ValueError instead of the end of the program, and only whole option
    names are read (a command's --robot is the bus's, not an abbreviated --robot-seed)."""
    parser = (_Refusing if refusing else OneLineParser)(
        prog=prog, description=description, epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=not refusing)
    for f, hint in _fields(cls):
        doc, metavar = f.metadata["doc"], f.metadata["metavar"]
        # None, off and () read as their docs say ("none: ..."); 0 is a default like any other.
        if not (f.default is None or f.default is False or f.default == () or f.default is REQUIRED):
            doc += f" (default {', '.join(f.default) if isinstance(f.default, tuple) else f.default})"
        base = _base_type(hint)
        if base is bool:
            parser.add_argument(flag(f.name), action="store_true", default=None, help=doc)
        elif typing.get_origin(base) is tuple:
            parser.add_argument(flag(f.name), action="append", default=None, metavar=metavar, help=doc)
        else:
            parser.add_argument(flag(f.name), type=base, default=None, metavar=metavar, help=doc)
    first = dataclasses.fields(cls)[0].name
    parser.add_argument("--config", metavar="FILE",
                        help=f"a YAML map of these options by field name (e.g. {first}: ... for {flag(first)}); "
                             "the command line overrides it")
    return parser


def _file_values(cls: type, path: str) -> dict[str, Any]:
    """The config file's values by field name; ValueError naming what is wrong in it."""
    try:
        values = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ValueError(f"--config {path}: cannot be read ({str(exc).splitlines()[0]})") from None
    if values is None:
        return {}
    if not isinstance(values, dict):
        raise ValueError(f"--config {path}: must be a map of option names to values")
    return checked_values(cls, values, f"--config {path}")


def checked_values(cls: type, values: dict, where: str) -> dict[str, Any]:
    """A map of field names to values (a --config file's) with each value of its field's
    type (a list for a repeatable option); ValueError, its text starting with `where`,
    naming an unknown key or a value of the wrong type."""
    hints = dict((f.name, hint) for f, hint in _fields(cls))
    values = dict(values)
    for key, value in values.items():
        if key not in hints:
            raise ValueError(f"{where}: unknown key {key!r} (known: {', '.join(hints)})")
        base = _base_type(hints[key])
        if typing.get_origin(base) is tuple:
            values[key] = value = tuple(value) if isinstance(value, list) else value
            base = tuple
        numeric = base is float and isinstance(value, int) and not isinstance(value, bool)
        if not (isinstance(value, base) or numeric or (value is None and base is not hints[key])):
            raise ValueError(f"{where}: {key} must be {getattr(base, '__name__', base)}, got {value!r}")
        if numeric:
            values[key] = float(value)
    return values


def _config(cls: type, args: argparse.Namespace, base: Any = None) -> Any:
    """The config of parsed options (over their --config file, over `base` or else the
    defaults), the options taken out of `args`; ValueError naming what is wrong."""
    values = _file_values(cls, args.config) if args.config else {}
    del args.config
    for f, _ in _fields(cls):
        given = getattr(args, f.name)
        delattr(args, f.name)
        if given is not None:
            values[f.name] = tuple(given) if isinstance(given, list) else given
    if base is not None:
        return dataclasses.replace(base, **values)
    missing = [flag(f.name) for f, _ in _fields(cls) if f.default is REQUIRED and f.name not in values]
    if missing:
        raise ValueError(f"the following arguments are required: {', '.join(missing)}")
    return cls(**values)


def parse(cls: type, parser: argparse.ArgumentParser, argv: list[str] | None) -> tuple[Any, argparse.Namespace]:
    """The config the command line (over its --config file, over the defaults) gives, and
    the namespace of the parser's other options. A bad option or file ends the program with
    one line and status 2."""
    args = parser.parse_args(argv)
    try:
        return _config(cls, args), args
    except ValueError as exc:
        parser.exit(2, f"error: {exc}\n")


def from_argv(cls: type, argv: list[str], base: Any = None) -> tuple[Any, list[str]]:
    """The config a service's command-line options give (over `base`, a config of `cls`, or
    else the defaults), and those options that are not the config's (the bus's), as they
    were; ValueError with argparse's or the config's message for a bad one."""
    args, rest = parser_for(cls, prog=cls.__name__, description="", refusing=True).parse_known_args(argv)
    return _config(cls, args, base), rest


def argv_of(cls: type, values: dict[str, Any]) -> list[str]:
    """The options that give these field values of `cls`: `--name=value` (`--name` for a
    flag that is on, nothing for one that is off; one `--name=v` per value of a repeatable
    one), in the order of its fields."""
    argv: list[str] = []
    for f, _ in _fields(cls):
        if f.name not in values:
            continue
        value = values[f.name]
        if isinstance(value, bool):
            argv += [flag(f.name)] if value else []
        elif isinstance(value, tuple):
            argv += [f"{flag(f.name)}={v}" for v in value]
        else:
            argv.append(f"{flag(f.name)}={value}")
    return argv


def to_argv(config: Any) -> list[str]:
    """The options that give `config` from its defaults: argv_of its fields not at their default."""
    return argv_of(type(config), {f.name: getattr(config, f.name) for f, _ in _fields(type(config))
                                  if getattr(config, f.name) != f.default})


def markdown_table(cls: type) -> str:
    """The docs' table of a config's options: option, type, default, meaning."""
    rows = ["| option | type | default | meaning |", "|---|---|---|---|"]
    for f, hint in _fields(cls):
        base = _base_type(hint)
        kind = "str, repeatable" if typing.get_origin(base) is tuple else base.__name__
        default = ("required" if f.default is REQUIRED else "off" if f.default is False
                   else "none" if f.default in (None, ()) else ", ".join(f"`{v}`" for v in f.default)
                   if isinstance(f.default, tuple) else f"`{f.default}`")
        name = flag(f.name) + (f" {f.metadata['metavar']}" if f.metadata["metavar"] else "")
        cells = [f"`{name}`", kind, default, f.metadata["doc"]]
        rows.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")   # a | inside a cell is text
    return "\n".join(rows)


# A README's generated table sits between these lines; the first names the config class.
TABLE = re.compile(r"(<!-- options: ([\w.]+) -->\n)(.*?)(<!-- /options -->)", re.S)


def readme_tables(text: str) -> str:
    """`text` with each marked options table regenerated from the class it names."""
    def generated(m: re.Match) -> str:
        module, name = m.group(2).rsplit(".", 1)
        return m.group(1) + markdown_table(getattr(importlib.import_module(module), name)) + "\n" + m.group(4)
    return TABLE.sub(generated, text)


if __name__ == "__main__":
    for readme in map(Path, sys.argv[1:]):
        readme.write_text(readme_tables(readme.read_text()))
