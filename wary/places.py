"""Where a command writes, checked before it does any work (docs/cli.md, "Output places"):
every output place can be made and written, nothing it writes is one of its inputs, a
shipped model, or (without --overwrite) something already there.

    check_output_place(path, "--out", folder=True, need_bytes=..., overwrite=...)   UsageError, exit 2
    refuse_writing_over_inputs(inputs, writes, "--out")                             UsageError, exit 2
    make_output_place(path, folder=True)       once the checks passed: the missing folders made

The rule every command follows: a place's missing parent folders (and a folder output
itself) are made, by make_output_place, only after every check passed, so a refused run
leaves no folder behind.
"""
from __future__ import annotations

import argparse
import os
import shutil
import sys
import tempfile
from pathlib import Path
from typing import Iterable

from wary.errors import UsageError

MIB = 1 << 20
# What a lockstep run's folder takes per simulated second, run.mcap with its logs and summaries:
# measured here, 7.5 kB/s for a collect run (sim, expert, recorder), 9 kB/s for the full stack's;
# five times that, for room to spare.
RUN_BYTES_PER_SIM_S = 50_000
# A model file, per member of an ensemble: the shipped one is 1.4 MB, its ensemble of 5 4.4 MB.
MODEL_BYTES = 2 * MIB


def _existing_ancestor(path: Path) -> Path:
    for place in (path, *path.parents):
        if place.exists():
            return place
    return Path(path.anchor or ".")


def _size(n: int) -> str:
    return f"{n / MIB:.0f} MiB" if n >= 10 * MIB else f"{n / MIB:.1f} MiB"


def _holds_something(path: Path, folder: bool) -> bool:
    """Whether writing `path` would replace something: a file there, or a folder with anything in it."""
    if not folder or not path.is_dir():
        return path.exists() or path.is_symlink()
    return any(path.iterdir())


def refuse_shipped_model(path: Path, option: str) -> None:
    """UsageError when `path` is one of the shipped models (models/SHA256SUMS): what `wary up`,
    the reference network and the docs' examples start from is never written over."""
    from navpolicy.modelcard import shipped_models

    real = Path(os.path.realpath(path))
    if real in shipped_models():
        raise UsageError(f"{option} {path} is a shipped model (models/SHA256SUMS): it is never written over; "
                         f"give {option} another file, e.g. models/mine.pt")


def _refuse_unwritable(base: Path, where: str) -> None:
    """UsageError when no file can be made in `base` (a read-only mount, /proc, no permission):
    a file made and removed at once says more than os.access, which root always passes."""
    if not os.access(base, os.W_OK | os.X_OK):
        raise UsageError(f"{where}: {base} is not writable")
    try:
        with tempfile.TemporaryFile(dir=base):
            pass
    except OSError as exc:
        raise UsageError(f"{where}: {base} takes no new file (making one there failed: {exc.strerror or exc}); "
                         f"give a place on a writable file system") from None


def check_output_place(path: str | os.PathLike, option: str = "--out", folder: bool = True,
                       need_bytes: int = 0, overwrite: bool | None = None) -> Path:
    """`path` as a Path, once it is known that the run can write there: a folder (`folder`)
    or a file whose parent folders can be made, under no regular file, writable, on a file
    system with about `need_bytes` free, and no shipped model. With `overwrite` False, a
    file there (or a folder with anything in it) is refused: it is replaced only with
    --overwrite; None leaves that to the command (a folder it adds new run folders to).
    UsageError naming `option` and the place otherwise."""
    path = Path(path)
    where = f"{option} {path}"
    if path.exists() and folder and not path.is_dir():
        raise UsageError(f"{where}: is a file, not a folder")
    if path.is_dir() and not folder:
        raise UsageError(f"{where}: is a folder, not a file")
    refuse_shipped_model(path, option)
    if overwrite is False and _holds_something(path, folder):
        raise UsageError(f"{where} exists{' and is not empty' if path.is_dir() else ''}: give --overwrite to "
                         f"replace it")
    # A file is written beside itself and renamed into place (common.files.atomic_write): its
    # folder is what must take it.
    base = _existing_ancestor(path.absolute() if folder else path.absolute().parent)
    if base != path.absolute() and not base.is_dir():
        raise UsageError(f"{where}: {base} is a file, so no folder can be made under it")
    _refuse_unwritable(base, where)
    free = shutil.disk_usage(base).free
    if need_bytes and free < need_bytes:
        raise UsageError(f"{where}: the run writes about {_size(need_bytes)}, {_size(free)} are free there")
    return path


def make_output_place(path: str | os.PathLike, folder: bool = True) -> Path:
    """The missing folders of a checked place (check_output_place), made when the command
    starts writing: a folder output itself, a file's parent folders."""
    path = Path(path)
    (path if folder else path.parent).mkdir(parents=True, exist_ok=True)
    return path


def add_overwrite_arg(p: argparse.ArgumentParser, what: str) -> None:
    """--overwrite, the one way a command replaces an output that exists."""
    p.add_argument("--overwrite", action="store_true", help=f"replace {what} if it exists (never a shipped "
                                                            f"model, never an input)")


def _is_within(inner: Path, outer: Path) -> bool:
    return inner == outer or outer in inner.parents


def refuse_writing_over_inputs(inputs: Iterable[str | os.PathLike], writes: Iterable[str | os.PathLike],
                               option: str = "--out") -> None:
    """UsageError naming both when a file or folder the run writes (or replaces whole) is one
    of its input files or holds one: the same path, the same file by its real path (a
    symbolic link), or the same inode (a hard link); or when it lies inside an input folder,
    where what it writes would join the data read from there."""
    writes = [Path(w) for w in writes]
    for given in map(Path, inputs):
        real = Path(os.path.realpath(given))
        for target in writes:
            real_target = Path(os.path.realpath(target))
            if given.is_dir() and real_target != real and _is_within(real_target, real):
                raise UsageError(f"{option} {target} is inside the input folder {given}: what the run writes "
                                 f"would join the data read from there; give {option} a place outside it")
            same_inode = given.exists() and target.exists() and os.path.samefile(given, target)
            if same_inode or _is_within(real, real_target):
                what = "is" if same_inode or real == real_target else "holds"
                raise UsageError(f"{option} {target} {what} the input {given}: the run would write over "
                                 f"it; give {option} another place")


class _DeprecatedAlias(argparse.Action):
    """An old name of an option that still works, with a warning naming the new one."""

    def __init__(self, option_strings, dest, new_name: str, **kwargs):
        super().__init__(option_strings, dest, **kwargs)
        self.new_name = new_name

    def __call__(self, parser, namespace, values, option_string=None):
        print(f"{parser.prog}: warning: {option_string} is deprecated, write {self.new_name}", file=sys.stderr)
        setattr(namespace, self.dest, values)


def add_runs_out_arg(p: argparse.ArgumentParser, default: str) -> None:
    """--out DIR, the folder that a command's <time>/ run folders go in (wary up, wary soak),
    and its old name --runs, which still works."""
    p.add_argument("--out", default=default, metavar="DIR", help="where the <time>/ run folder goes (default ./runs)")
    p.add_argument("--runs", dest="out", action=_DeprecatedAlias, new_name="--out", default=argparse.SUPPRESS,
                   help=argparse.SUPPRESS)


def write_model_copy(args: argparse.Namespace, attach, prog: str, use: str, inputs: Iterable = ()) -> int:
    """The commands that write a copy of --model with one more part (wary reference, wary
    conformal): --model must exist, --out is a place for a model file that is none of the
    inputs, and `attach(args)` (which returns the file's sha256) writes it whole only at the
    end, so Ctrl-C leaves nothing behind."""
    from wary.errors import Interrupted, signal_of

    if not Path(args.model).is_file():
        raise UsageError(f"--model {args.model}: no such file")
    refuse_writing_over_inputs([args.model, *inputs], [args.out], "--out")
    # An ensemble's file with its reference network: up to 5 members and one more network.
    check_output_place(args.out, folder=False, need_bytes=4 * MODEL_BYTES, overwrite=args.overwrite)
    try:
        sha = attach(args)
    except KeyboardInterrupt as exc:
        raise Interrupted(signal_of(exc), f"nothing written: {args.out} is written only at the end") from None
    print(f"{prog}: wrote {args.out} (sha256 {sha}); {use}")
    return 0
