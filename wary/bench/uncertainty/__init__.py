"""Studies of the uncertainty estimators, each run as `python -m wary.bench.uncertainty.NAME`
(docs/uncertainty.md quotes their reports)."""
