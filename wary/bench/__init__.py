"""Benchmarks of the stack on this machine, each against its naive baseline or its floor.

  0 floor       one robot-tick's CPU with no bus (physics, sensing, policy, safety, arbiter,
                msgpack) and the real-time factors it allows here: the ceilings of 4 and 8
  1 inference   MC dropout T=20 on one core: the service's batched pass vs 20 plain passes
    safety      the shield's sweep per scan; the policy's per-scan cost with each estimator
  2 transport   Zenoh round trip of a scan-sized msgpack payload, two processes, unix and TCP
  3 latency     scan -> policy + safety -> arbiter -> command, wall clock at 5 Hz and faster
  4 lockstep    the whole stack in lockstep: simulated seconds per wall second, ticks/s
  5 training    the seed's recipe on 2,100 samples vs the textbook DataLoader loop
  6 recorder    sustained messages/s written without loss; bytes per simulated second
  7 fleet       robots nav/tb3_0 ... served by one --fleet policy at 5 Hz
  8 campaign    wary campaign's fleet stacks in parallel: simulated seconds per wall second,
                CPU per robot-tick by service; with floor in the run, both side by side
                (floor_ratio, each service over the floor's cost of its code)
  + secure      only with --only secure: latency and lockstep speed, --secure beside plain

Sections 3, 4, 6 and 7 start the real services with the stack launcher (wary/stack/,
compose.yaml's commands); section 8 runs a campaign's pool of stacks (wary/campaign).
Each figure is a median, p99, min and max; the JSON also holds the CPU, the
versions and the load average (other work on the machine skews every figure: rerun on a
quiet machine before quoting one). --quick runs every section briefly, to prove the
harness, not to measure.

examples:
  wary bench                                 the full run (under 10 minutes)
  wary bench --quick --out /tmp/q.json
  wary bench --only floor,campaign           the campaign against its floor, in one run
  wary bench --only inference,training
  wary bench --only secure --quick           what wary up --secure costs
"""
from __future__ import annotations

# The package (docs/performance.md): plan.py (sections, targets, how long each runs),
# stats.py (figures, progress), harness.py (the shared stack), sections/<name>.py (one
# module per section, each `measure(bench) -> figures`), results.py (versions, targets,
# the table), command.py (the options and the run). Beside the command, the scripts whose
# figures the docs quote, each run as `python -m wary.bench.NAME`: mutation.py (the safety
# path's mutation score; equivalent_mutants.py, its reviewed survivors), profile/ (in-process
# profiles) and uncertainty/ (the estimators' studies). Every result: docs/results/bench/.
from wary.bench.command import add_arguments, run
from wary.bench.plan import SECTIONS, TARGETS

__all__ = ["SECTIONS", "TARGETS", "add_arguments", "run"]
