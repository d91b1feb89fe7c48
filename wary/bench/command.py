"""`wary bench`'s options and its run: each section in RUN_ORDER, one JSON, one table."""
from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import tempfile
import time
from pathlib import Path

from common.host import machine
from wary.bench.harness import Bench, Stack
from wary.bench.plan import EXTRA_SECTIONS, FULL, QUICK, ROBOT, RUN_ORDER, SECTIONS, STACK_SECTIONS
from wary.bench.results import evaluate_targets, side_by_side, table, versions
from wary.bench.stats import SectionProgress, expected_seconds
from wary.compose import ROOT
from wary.places import check_output_place

# Where the bench's results are kept, those of its scripts (mutation.py, profile/) too.
RESULTS = ROOT / "docs" / "results" / "bench"
# A section no earlier result of the plan has: its guessed wall seconds (quick, full).
FALLBACK_SECTION_S = {True: 10.0, False: 60.0}


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--quick", action="store_true", help="every section briefly: proves the harness, measures little")
    p.add_argument("--out", help="JSON file to write (default docs/results/bench/<time>[-quick].json)")
    p.add_argument("--only", metavar="NAMES", help=f"comma-separated sections (default all: {','.join(SECTIONS)}; "
                                                   f"also {','.join(EXTRA_SECTIONS)}, run only when named)")


def run(args: argparse.Namespace) -> int:
    only = [s.strip() for s in (args.only or ",".join(SECTIONS)).split(",") if s.strip()]
    known = SECTIONS + EXTRA_SECTIONS
    unknown = [s for s in only if s not in known]
    if unknown:
        print(f"wary bench: error: unknown section {', '.join(unknown)}; sections: {', '.join(known)}",
              file=sys.stderr)
        return 2
    if "recorder" in only and "lockstep" not in only:
        only.append("lockstep")   # the recorder is flooded with the lockstep run's messages
    sections = [s for s in known if s in only]
    plan = QUICK if args.quick else FULL
    stamp = time.strftime("%Y-%m-%dT%H-%M-%S")
    out = check_output_place(args.out or RESULTS / f"{stamp}{'-quick' if args.quick else ''}.json",
                             folder=False)
    result = {"started": stamp, "quick": args.quick, "plan": vars(plan), "machine": machine(), "versions": versions(),
              "sections": {}}
    # The bench itself keeps about one core busy; more than that at start is someone else.
    result["shared"] = result["machine"]["load_at_start"][0] > 0.5
    order = sorted(sections, key=RUN_ORDER.index)
    # The ETA: each section as long as in the last bench of this plan here (else a guess).
    expected = expected_seconds(order, RESULTS, args.quick, FALLBACK_SECTION_S[args.quick])
    progress = SectionProgress(order, expected)
    run_dir = Path(tempfile.mkdtemp(prefix="wary-bench-"))
    stack = None
    with progress.bar.ticking(progress.done_now):
        try:
            for i, name in enumerate(order):
                progress.section(name)
                load, t0 = os.getloadavg(), time.monotonic()
                try:
                    if name in STACK_SECTIONS and stack is None:
                        progress.step("starting the stack")
                        stack = Stack(run_dir / "stack", ROBOT, ["policy", "safety", "arbiter", "expert", "recorder", "sim"])
                        stack.__enter__()
                    module = importlib.import_module(f"wary.bench.sections.{name}")
                    figures = module.measure(Bench(plan, progress, run_dir, stack if name in STACK_SECTIONS else None))
                    result["sections"][name] = {"figures": figures}
                except Exception as exc:   # one failed section must not cost the others' figures
                    result["sections"][name] = {"error": f"{type(exc).__name__}: {exc}"}
                result["sections"][name].update(wall_s=round(time.monotonic() - t0, 1), load_before=list(load),
                                                load_after=list(os.getloadavg()))
                if stack is not None and not STACK_SECTIONS & set(order[i + 1:]):
                    stack.close()   # before the fleet: a whole idle stack would share its cores
                    stack = None
        finally:
            if stack is not None:
                stack.close()
            progress.done()
    result["sections"] = {name: result["sections"][name] for name in known if name in result["sections"]}
    side_by_side(result)
    result["targets"] = evaluate_targets(result)
    result["wall_s"] = round(time.monotonic() - progress.t0, 1)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(table(result))
    print(f"\nwary bench: {out} ({result['wall_s']:.0f} s); service logs in {run_dir}")
    return 1 if any("error" in s for s in result["sections"].values()) else 0
