"""Arbiter: the decision-matrix command for every scan (see README.md)."""
