"""What `wary bench` measures: its sections, their targets and how long each runs."""
from __future__ import annotations

from dataclasses import dataclass

# A section is a module wary/bench/sections/<name>.py with `measure(bench) -> dict`; adding
# one is that module and its name here (and in RUN_ORDER; in STACK_SECTIONS if it runs on
# the shared stack; a target in TARGETS if it has one). Reported in this order.
SECTIONS = ("floor", "inference", "safety", "transport", "latency", "lockstep", "training", "recorder", "fleet", "campaign")
# Run order: the in-process sections first, then the stack's (one set of services, up once),
# then those that start services of their own.
RUN_ORDER = ("floor", "inference", "safety", "transport", "training", "latency", "lockstep", "recorder", "fleet", "campaign",
             "secure")
# Run only when named in --only: the cost of --secure, four stacks of its own.
EXTRA_SECTIONS = ("secure",)
STACK_SECTIONS = {"latency", "lockstep", "recorder"}
BEAMS = 360
ROBOT = "bench"
# The targets: (section, figure, statistic, comparison, bound, the seed's figure).
TARGETS = [
    ("inference", "mc_t20_ms", "median", "<=", 1.0, "180-200 ms per prediction"),
    ("inference", "speedup", "value", ">=", 3.0, ""),
    ("safety", "shield_ms", "median", "<=", 0.3, ""),
    ("safety", "policy_u_combined_ms", "median", "<=", 1.5, ""),
    ("safety", "reference_over_combined_ms", "median", "<=", 1.5, ""),
    ("latency", "latency_5hz_ms", "p99", "<=", 10.0, "5 Hz"),
    ("latency", "highest_rate_hz", "value", ">=", 50.0, "5 Hz"),
    ("lockstep", "real_time_factor", "value", ">=", 50.0, ""),
    ("training", "train_s", "value", "<=", 30.0, "3 min"),
    ("recorder", "messages_per_s", "value", ">=", 20000.0, ""),
    ("fleet", "robots_held", "value", ">=", 50.0, "1 robot"),
    ("campaign", "real_time_factor", "value", ">=", 100.0, ""),
    ("campaign", "floor_ratio", "value", ">=", 0.75, ""),
]


@dataclass(frozen=True)
class Plan:
    """How long each section runs: the full run, or --quick."""
    inference_rounds: int
    transport_trips: int
    latency_s: float            # wall seconds at 5 Hz
    rates: tuple                # Hz tried after 5 Hz, in order, until one is not held
    rate_s: float               # wall seconds per rate
    lockstep_s: float           # simulated seconds
    epochs: int
    recorder_messages: int
    fleet_sizes: tuple
    fleet_s: float
    campaign_worlds: tuple      # the campaign section's matrix: worlds x seeds x simulated seconds
    campaign_seeds: int
    campaign_s: float


FULL = Plan(2000, 2000, 60.0, (10, 20, 50, 100, 200), 15.0, 300.0, 100, 200_000,
            (25, 50, 75, 100, 125, 150, 200), 15.0, ("turtlebot3_world", "house"), 4, 60.0)
QUICK = Plan(100, 100, 3.0, (50,), 2.0, 10.0, 2, 5_000, (3, 6), 2.0, ("turtlebot3_world",), 2, 3.0)
