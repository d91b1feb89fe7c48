"""The safety service's options: `python -m services.safety --help` and the README's table
are generated from this class (common/options.py)."""
from __future__ import annotations

from dataclasses import dataclass

from common.options import option
from services.safety.risk import DEFAULT_PROFILE, PROFILES


@dataclass(frozen=True)
class SafetyConfig:
    risk_profile: str = option(DEFAULT_PROFILE, "risk profile: " + ", ".join(f"{name} ({p.summary})" for name, p in PROFILES.items()),
                               metavar="NAME")
    fleet: bool = option(False, "serve every robot: nav/*/scan in, each robot's nav/<robot>/risk out; "
                                "status and liveliness stay under --robot")

    def __post_init__(self):
        if self.risk_profile not in PROFILES:
            raise ValueError(f"unknown risk profile {self.risk_profile!r} (known: {', '.join(PROFILES)})")
