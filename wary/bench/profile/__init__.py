"""Profiling scripts behind docs/performance.md's and docs/campaigns.md's in-process figures,
each run as `python -m wary.bench.profile.NAME` (its docstring says how)."""
