"""The mutation score of the safety path, measured by cosmic-ray (pinned in the [test] extra).

    .venv/bin/pip install -e '.[test]'
    .venv/bin/python -m wary.bench.mutation [--only NAME,...] [--jobs N] [--out docs/results/bench/mutation.json] [--list]

Each target is one module (or one function of it) and the fast unit tests that hold it.
cosmic-ray mutates the module one change at a time and runs those tests with `pytest -x`; a
mutant is killed when they fail (or time out), survives when they pass. Each target runs in
a scratch copy of the repository of its own, so an interrupted run never leaves a mutated
file in the working tree, and `--jobs` targets can run at once without seeing each other's
mutants. A survivor that no test can tell from the original is listed in EQUIVALENT
(wary/bench/equivalent_mutants.py) with the reason; the score is killed / (mutants - equivalent).

Operators: cosmic-ray's core set, except that each arithmetic and comparison operator is
replaced by its one nearest counterpart (+ -, * /, < <=, == !=, ... as mutmut does) instead
of by every other operator: one pytest process per mutant on a 2-core machine makes the
full cross product (1,418 mutants for shield.py alone) hours long, and most of it raises
TypeError on floats or repeats a kept replacement. Numbers, boolean operators, `not`,
unary operators, loops, decorators and constants are all mutated.

The results file is written after each target; `--only NAME` reruns those targets and keeps
the other targets' results in it (each says when it was measured). `--list` only counts the
mutants of each target (no test runs): a check that the tool and the targets still fit.
"""
from __future__ import annotations

import argparse
import ast
import json
import os
import platform
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from wary.bench.command import RESULTS
from wary.bench.equivalent_mutants import EQUIVALENT
from wary.compose import ROOT

DEFAULT_OUT = RESULTS / "mutation.json"


@dataclass(frozen=True)
class Target:
    name: str
    module: str                     # path from the repository root
    function: str | None            # "Class.method" or "function"; None: the whole module
    tests: tuple[str, ...]          # pytest arguments: the fast unit tests of this module


TARGETS = (
    Target("decision", "services/arbiter/decision.py", None, ("tests/test_arbiter.py",)),
    Target("pairing", "services/arbiter/pairing.py", None, ("tests/test_arbiter.py",)),
    Target("shield", "services/arbiter/shield.py", None, ("tests/test_shield_geometry.py", "tests/test_shield.py")),
    Target("risk", "services/safety/risk.py", None, ("tests/test_safety.py",)),
    Target("summarize", "navpolicy/network.py", "summarize", ("tests/test_policy_summary.py",)),
    Target("preprocess", "navpolicy/preprocess.py", None, ("tests/test_policy_summary.py",)),
    Target("sim-step", "navsim/core.py", "Simulation.step", ("tests/test_sim_core.py",)),
    Target("recorder", "services/recorder/recorder.py", None, ("tests/test_recorder_file.py",)),
)

# The one replacement kept for each binary and comparison operator (see the docstring).
NEAREST = {"Add": "Sub", "Sub": "Add", "Mul": "Div", "Div": "Mul", "FloorDiv": "Div", "Mod": "Div",
           "Pow": "Mul", "LShift": "RShift", "RShift": "LShift", "BitOr": "BitAnd", "BitAnd": "BitOr",
           "BitXor": "BitAnd", "Lt": "LtE", "LtE": "Lt", "Gt": "GtE", "GtE": "Gt", "Eq": "NotEq",
           "NotEq": "Eq", "Is": "IsNot", "IsNot": "Is", "In": "NotIn", "NotIn": "In"}

ANNOTATION = "inside an annotation, which `from __future__ import annotations` never evaluates"


def _kept(operator: str) -> bool:
    for family in ("core/ReplaceBinaryOperator_", "core/ReplaceComparisonOperator_"):
        if operator.startswith(family):
            source, _, replacement = operator[len(family):].partition("_")
            return NEAREST.get(source) == replacement
    return True


def function_lines(path: Path, qualname: str) -> tuple[int, int]:
    """First and last line of `qualname` ("f" or "Class.f") in the module at `path`."""
    nodes = ast.parse(path.read_text()).body
    node = None
    for part in qualname.split("."):
        node = next((n for n in nodes if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and n.name == part), None)
        if node is None:
            raise SystemExit(f"error: {path} has no {qualname}: update TARGETS in wary/bench/mutation.py")
        nodes = node.body
    return node.lineno, node.end_lineno


def annotation_lines(path: Path) -> set[int]:
    """Lines of the module at `path` that hold (part of) a type annotation that is never
    evaluated (none unless the module postpones them)."""
    text = path.read_text()
    lines: set[int] = set()
    if "from __future__ import annotations" not in text:
        return lines
    for node in ast.walk(ast.parse(text)):
        notes = []
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            notes.append(node.returns)
        elif isinstance(node, ast.arg):
            notes.append(node.annotation)
        elif isinstance(node, ast.AnnAssign):
            notes.append(node.annotation)
        for note in filter(None, notes):
            lines.update(range(note.lineno, note.end_lineno + 1))
    return lines


def _in_annotation(mutation, path: Path, notes: set[int]) -> bool:
    """Whether the mutation's source span is an annotation (checked by column, not only line)."""
    if mutation.start_pos[0] not in notes:
        return False
    for node in ast.walk(ast.parse(path.read_text())):
        for note in ([node.returns] if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) else
                     [node.annotation] if isinstance(node, (ast.arg, ast.AnnAssign)) else []):
            if note is not None and (note.lineno, note.col_offset) <= tuple(mutation.start_pos) \
                    and tuple(mutation.end_pos) <= (note.end_lineno, note.end_col_offset):
                return True
    return False


def scratch_copy(dest: Path) -> None:
    """The working tree's tracked and untracked-but-not-ignored files, copied to dest."""
    files = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=ROOT,
                           capture_output=True, check=True).stdout.decode().split("\0")
    for rel in filter(None, files):
        src = ROOT / rel
        if src.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / rel)
    # Bytecode for every module up front: cosmic-ray runs the tests with
    # PYTHONDONTWRITEBYTECODE, so without it each mutant's run compiles the whole project
    # again. A mutated (or restored) file's mtime is newer than its .pyc's record, so Python
    # recompiles exactly that one.
    subprocess.run([sys.executable, "-m", "compileall", "-q", "common", "navpolicy", "navsim", "services", "tests"],
                   cwd=dest, check=True, capture_output=True)


def tool(*args: str, cwd: Path) -> str:
    """Run a cosmic-ray command from this interpreter's environment; its stdout."""
    done = subprocess.run([sys.executable, "-m", "cosmic_ray.cli", *args], cwd=cwd, capture_output=True, text=True)
    if done.returncode != 0:
        raise SystemExit(f"error: cosmic-ray {args[0]} failed:\n{done.stdout[-2000:]}{done.stderr[-2000:]}")
    return done.stdout


def pytest_command(target: Target) -> list[str]:
    # Unit tests need neither tests/conftest.py (Zenoh fixtures) nor hypothesis: not
    # loading them is a third of each run's start-up.
    return [sys.executable, "-m", "pytest", "-x", "-q", "--no-header", "--tb=no", "-p", "no:cacheprovider",
            "-p", "no:randomly", "-p", "no:hypothesispytest", "--noconftest", *target.tests]


def prepare(target: Target, repo: Path, timeout: float) -> tuple[Path, Path, int]:
    """Config and session of one target in `repo`, unwanted mutants marked skipped; (config,
    session, mutants to run)."""
    from cosmic_ray.work_db import use_db
    from cosmic_ray.work_item import WorkerOutcome, WorkResult
    config, session = repo / f"{target.name}.toml", repo / f"{target.name}.sqlite"
    config.write_text(
        "[cosmic-ray]\n"
        f"module-path = {json.dumps(target.module)}\n"
        f"timeout = {timeout}\n"
        "excluded-modules = []\n"
        f"test-command = {json.dumps(' '.join(pytest_command(target)))}\n"
        "[cosmic-ray.distributor]\nname = \"local\"\n")
    tool("init", str(config), str(session), cwd=repo)
    module = repo / target.module
    lines = function_lines(module, target.function) if target.function else None
    notes = annotation_lines(module)
    with use_db(str(session)) as db:
        skipped, annotations = [], []
        for item in db.pending_work_items:
            [m] = item.mutations
            if not _kept(m.operator_name) or (lines and not (m.start_pos[0] <= lines[1] and lines[0] <= m.end_pos[0])):
                skipped.append(item.job_id)
            elif _in_annotation(m, module, notes):
                annotations.append(item.job_id)
        if skipped:
            db.set_multiple_results(skipped, WorkResult(output="not in this target's operators or lines",
                                                        worker_outcome=WorkerOutcome.SKIPPED))
        if annotations:
            db.set_multiple_results(annotations, WorkResult(output=ANNOTATION, worker_outcome=WorkerOutcome.SKIPPED))
        pending = sum(1 for _ in db.pending_work_items)
    return config, session, pending


def _progress(session: Path, total: int, name: str, done: threading.Event) -> None:
    start = time.monotonic()
    while not done.wait(30):
        with sqlite3.connect(f"file:{session}?mode=ro", uri=True) as db:
            finished = db.execute("select count(*) from work_results where worker_outcome != 'SKIPPED'").fetchone()[0]
        print(f"  {name}: {finished}/{total} mutants, {time.monotonic() - start:.0f} s", flush=True)


def run_target(target: Target, repo: Path) -> dict:
    t0 = time.monotonic()
    baseline = subprocess.run(pytest_command(target), cwd=repo, capture_output=True, text=True)
    baseline_s = time.monotonic() - t0
    if baseline.returncode != 0:
        raise SystemExit(f"error: the tests of {target.name} fail without any mutation:\n{baseline.stdout[-3000:]}")
    # A mutant that makes the tests run far longer than the original is as good as killed.
    config, session, pending = prepare(target, repo, timeout=max(30.0, 5 * baseline_s))
    print(f"{target.name}: {pending} mutants of {target.module}"
          f"{' ' + target.function if target.function else ''} against {' '.join(target.tests)} "
          f"(baseline {baseline_s:.1f} s)", flush=True)
    done = threading.Event()
    watcher = threading.Thread(target=_progress, args=(session, pending, target.name, done), daemon=True)
    watcher.start()
    try:
        tool("exec", str(config), str(session), cwd=repo)
    finally:
        done.set()
    return summarize_session(target, session, repo, baseline_s, time.monotonic() - t0)


def _mutated_line(diff: str) -> str:
    added = [line[1:].strip() for line in diff.splitlines() if line.startswith("+") and not line.startswith("+++")]
    return added[0] if added else ""


def summarize_session(target: Target, session: Path, repo: Path, baseline_s: float, wall_s: float) -> dict:
    counts = {"killed": 0, "timeout": 0, "survived": 0, "equivalent": 0, "incompetent": 0}
    survivors, equivalents = [], []
    for line in tool("dump", str(session), cwd=repo).splitlines():
        item, result = json.loads(line)
        [mutation] = item["mutations"]
        where = {"operator": mutation["operator_name"], "line": mutation["start_pos"][0],
                 "mutated": _mutated_line(result.get("diff") or "") if result else ""}
        if result is None or result["worker_outcome"] == "skipped":
            if result is not None and result.get("output") == ANNOTATION:
                counts["equivalent"] += 1
                equivalents.append({**where, "why": ANNOTATION})
            continue
        outcome = result["test_outcome"]
        if result["worker_outcome"] != "normal" or outcome == "incompetent":
            counts["incompetent"] += 1      # the mutant could not even be built or run
        elif outcome == "killed":
            counts["timeout" if result.get("output") == "timeout" else "killed"] += 1
        elif (target.name, where["mutated"]) in EQUIVALENT:
            counts["equivalent"] += 1
            equivalents.append({**where, "why": EQUIVALENT[(target.name, where["mutated"])]})
        else:
            counts["survived"] += 1
            survivors.append({**where, "diff": result.get("diff", "")})
    judged = counts["killed"] + counts["timeout"] + counts["survived"]
    return {"module": target.module, "function": target.function, "tests": list(target.tests),
            "measured": time.strftime("%Y-%m-%dT%H:%M:%S"),
            **counts, "score": (counts["killed"] + counts["timeout"]) / judged if judged else None,
            "baseline_s": round(baseline_s, 2), "wall_s": round(wall_s, 1),
            "survivors": sorted(survivors, key=lambda s: s["line"]),
            "equivalents": sorted(equivalents, key=lambda s: s["line"])}


def report(results: dict) -> str:
    rows = ["| target | mutants | killed | survived | equivalent | score |", "|---|---|---|---|---|---|"]
    total = {"killed": 0, "survived": 0, "equivalent": 0}
    for name, r in results.items():
        killed = r["killed"] + r["timeout"]
        total["killed"] += killed
        total["survived"] += r["survived"]
        total["equivalent"] += r["equivalent"]
        rows.append(f"| {name} ({r['module']}{' ' + r['function'] if r['function'] else ''}) | "
                    f"{killed + r['survived'] + r['equivalent']} | {killed} | {r['survived']} | {r['equivalent']} | "
                    f"{100 * r['score']:.1f}% |" if r["score"] is not None else f"| {name} | 0 | | | | |")
    judged = total["killed"] + total["survived"]
    rows.append(f"| all | {judged + total['equivalent']} | {total['killed']} | {total['survived']} | "
                f"{total['equivalent']} | {100 * total['killed'] / judged:.1f}% |" if judged else "| all | 0 | | | | |")
    return "\n".join(rows)


def main(argv=None) -> int:
    args, targets = parse_args(argv)
    started = time.time()
    out = Path(args.out)
    done: dict[str, dict] = {}
    lock = threading.Lock()

    def record(target: Target) -> None:
        r = measure_target(target, args.list)
        if r is None:
            return
        with lock:      # the file after each target: a long run's finished part is never lost
            done[target.name] = r
            write(out, args, started, {t.name: done[t.name] for t in targets if t.name in done})

    with ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for _ in pool.map(record, targets):
            pass
    if args.list:
        return 0
    results = {t.name: done[t.name] for t in targets}
    print(report(results))
    for name, r in results.items():
        for s in r["survivors"]:
            print(f"survived {name} line {s['line']} {s['operator']}: {s['mutated']}")
    print(f"wrote {out}")
    return 0


def parse_args(argv) -> tuple[argparse.Namespace, tuple[Target, ...]]:
    """The options, and the targets they name; exit status 2 on a bad one or without cosmic-ray."""
    p = argparse.ArgumentParser(prog="python -m wary.bench.mutation", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--only", metavar="NAMES", help=f"comma-separated targets (of {', '.join(t.name for t in TARGETS)})")
    p.add_argument("--out", default=str(DEFAULT_OUT), help="results JSON (default docs/results/bench/mutation.json)")
    p.add_argument("--jobs", type=int, default=1, metavar="N",
                   help="targets to run at once, each in its own copy (default 1; one per idle core)")
    p.add_argument("--list", action="store_true", help="count each target's mutants and stop (no tests run)")
    args = p.parse_args(argv)
    if args.jobs < 1:
        p.exit(2, "error: --jobs must be at least 1\n")
    try:
        import cosmic_ray  # noqa: F401
    except ImportError:
        p.exit(2, "error: cosmic-ray is not installed: .venv/bin/pip install -e '.[test]'\n")
    if not args.only:
        return args, TARGETS
    names = [n.strip() for n in args.only.split(",") if n.strip()]
    unknown = sorted(set(names) - {t.name for t in TARGETS})
    if unknown:
        p.exit(2, f"error: unknown target(s) {', '.join(unknown)} (known: {', '.join(t.name for t in TARGETS)})\n")
    return args, tuple(t for t in TARGETS if t.name in names)


def measure_target(target: Target, list_only: bool) -> dict | None:
    """One target in a scratch copy of the repository of its own: its results, or with
    list_only only its count of mutants, printed."""
    with tempfile.TemporaryDirectory(prefix=f"wary-mutation-{target.name}-") as tmp:
        repo = Path(tmp)
        scratch_copy(repo)
        if list_only:
            _, _, pending = prepare(target, repo, timeout=30.0)
            print(f"{target.name}: {pending} mutants", flush=True)
            return None
        r = run_target(target, repo)
    print(f"{target.name}: {r['killed'] + r['timeout']} killed, {r['survived']} survived, "
          f"{r['equivalent']} equivalent in {r['wall_s']:.0f} s", flush=True)
    return r


def write(out: Path, args, started: float, results: dict) -> None:
    """The results file: these targets' results, and those of targets not run this time
    kept from the file as it was (each target says when it was measured)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    try:
        kept = json.loads(out.read_text())["targets"]
    except (OSError, ValueError, KeyError, TypeError):
        kept = {}
    merged = {**kept, **results}
    results = {t.name: merged[t.name] for t in TARGETS if t.name in merged}
    doc = {"tool": f"cosmic-ray {_version()}", "command": "python -m wary.bench.mutation" + (
               f" --only {args.only}" if args.only else "") + (f" --jobs {args.jobs}" if args.jobs > 1 else ""),
           "started": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
           "wall_s": round(time.time() - started, 1),
           "machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                       "load_at_end": list(os.getloadavg())},
           "operators": "cosmic-ray core, binary and comparison operators replaced by their nearest counterpart only",
           "report": report(results), "targets": results}
    out.write_text(json.dumps(doc, indent=1) + "\n")


def _version() -> str:
    from importlib.metadata import version
    return version("cosmic-ray")


if __name__ == "__main__":
    sys.exit(main())
