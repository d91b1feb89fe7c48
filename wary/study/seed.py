"""The seed paper's numbers, as data: every value of its Tables 1 and 3-7, with table and row.

Source: the seed paper, "Uncertainty-Aware Imitation Learning for Safe Indoor Robot
Navigation" (sections 3.1, 3.3 and 5); its numbers are kept here, so that a clone, which has
no copy of the paper, reports them all the same. Each entry is
`(table, row, column) -> value`, the value as the paper prints it converted to a number where
it is one (percentages stay percentages, speeds m/s); `None` where the paper prints N/A.
The report looks values up with `seed(table, row, column)` and shows them beside ours.
"""
from __future__ import annotations

TITLE = "Uncertainty-Aware Imitation Learning for Safe Indoor Robot Navigation"
# How the report cites it: by its title, and where its numbers are in this repository.
SOURCE = f'the seed paper, "{TITLE}", Tables 1 and 3-7, as data in wary/study/seed.py'

MC_SAMPLES = 20          # the seed's T
U_GATE = 0.20            # the seed's DAgger regions: u > 0.20

# Table 1: Phase 1 Baseline Performance Metrics
TABLE1 = {
    "training samples": 1113,
    "input dimensions": 360,
    "output dimensions": 2,
    "network parameters": 186_178,
    "test MSE": 0.010,
    "training time (s)": 180,          # "3 min"
    "uncertainty estimate": None,      # "None"
}

# Table 3: Phase 2 vs Phase 2.5 (before, after). The paper also gives mean u's spread.
TABLE3 = {
    "mean u": (0.239, 0.135),
    "mean u std": (0.029, 0.027),
    "% high u (u > 0.15)": (99.8, 28.6),
    "speed reduction (%)": (70.0, 43.4),
    "policy speed (m/s)": (0.042, 0.089),
    "final speed (m/s)": (0.009, 0.045),
    "min u": (0.143, 0.037),
    "test MSE": (0.010, 0.006),
}

# Table 4: Complete Phase Progression (Phase 1, Phase 2, Phase 2.5)
TABLE4 = {
    "training samples": (1113, 1113, 2100),
    "test MSE": (0.010, 0.010, 0.006),
    "mean u": (None, 0.239, 0.135),
    "% high u": (None, 99.8, 28.6),
    "min u": (None, 0.143, 0.037),
    "policy speed (m/s)": (0.042, 0.042, 0.089),
    "final speed (m/s)": (0.042, 0.009, 0.045),
    "speed reduction (%)": (0.0, 70.0, 43.4),
    "collisions": (0, 0, 0),
}

# Table 5: Multi-Environment Performance, Phase 2.5 system (empty, house, original)
TABLE5 = {
    "empty": {"mean u": 0.073, "% high u": 0.0, "final speed (m/s)": 0.160, "speed reduction (%)": 0.0,
              "risk": 0.018},
    "house": {"mean u": 0.112, "% high u": 6.0, "final speed (m/s)": 0.058, "speed reduction (%)": 30.8,
              "risk": 0.192},
    "turtlebot3_world": {"mean u": 0.135, "% high u": 28.6, "final speed (m/s)": 0.045,
                         "speed reduction (%)": 43.4, "risk": 0.151},
}

# Table 6: Ablation Study (speed m/s, mean u, speed reduction %)
TABLE6 = {
    "BC": {"final speed (m/s)": 0.042, "mean u": None, "speed reduction (%)": 0.0},
    "BC + uncertainty": {"final speed (m/s)": 0.045, "mean u": 0.135, "speed reduction (%)": 15.0},
    "BC + safety": {"final speed (m/s)": 0.080, "mean u": None, "speed reduction (%)": 10.0},
    "full without DAgger": {"final speed (m/s)": 0.009, "mean u": 0.239, "speed reduction (%)": 70.0},
    "full with DAgger": {"final speed (m/s)": 0.045, "mean u": 0.135, "speed reduction (%)": 43.4},
}

# Table 7: System Performance and Computational Requirements
TABLE7 = {
    "update rate (Hz)": 5,
    "MC samples": 20,
    "latency (ms)": "180-200",
    "Phase 1 training time (s)": 180,
    "Phase 2.5 training time (s)": 180,
    "total test duration (s)": 900,    # "15+ minutes"
    "collisions": 0,
    "min obstacle distance (m)": 0.05,  # "> 0.05 m"
    "Phase 1 collection (s)": 197,      # "3:17 min"
    "DAgger collection (s)": 197,
    "total manual effort (s)": 420,     # "< 7 min"
}

# Section 3.3.2: the targeted collection added 987 samples (1,113 -> 2,100).
DAGGER_SAMPLES = 2100 - 1113

TABLES = {"1": TABLE1, "3": TABLE3, "4": TABLE4, "5": TABLE5, "6": TABLE6, "7": TABLE7}


def seed(table: str, row: str, column: str | int | None = None):
    """The seed's value of `row` in `table` (and `column`: an index or a key), None if it has none."""
    value = TABLES[table].get(row)
    if column is None or value is None:
        return value
    if isinstance(value, dict):
        return value.get(column)
    return value[column]


def all_values() -> list[dict]:
    """Every value as a flat list of {table, row, column, value}, for metrics.json."""
    out = []
    for table, rows in TABLES.items():
        for row, value in rows.items():
            if isinstance(value, dict):
                out += [{"table": table, "row": row, "column": c, "value": v} for c, v in value.items()]
            elif isinstance(value, tuple):
                out += [{"table": table, "row": row, "column": i, "value": v} for i, v in enumerate(value)]
            else:
                out.append({"table": table, "row": row, "column": None, "value": value})
    return out
