"""The trainer's options: `python -m services.trainer --help` and the README's table are
generated from this class (common/options.py)."""
from __future__ import annotations

from dataclasses import dataclass

from common.options import REQUIRED, option

# Where requests may read from unless --data says otherwise, under the working folder.
DEFAULT_DATA_ROOTS = ("data", "runs")


@dataclass(frozen=True)
class TrainerConfig:
    out: str = option(REQUIRED, "folder the models are written into (created)", metavar="OUT")
    data: tuple[str, ...] = option(DEFAULT_DATA_ROOTS, "a folder requests may read recordings and datasets from, "
                                                       "under the working folder; repeatable. Anything else is refused",
                                   metavar="DIR")
    cache: str | None = option(None, "extraction cache, inside --out (none: OUT/cache)", metavar="CACHE")
    reference_from: str | None = option(None, "the model file whose reference network (u `reference`) every model "
                                              "carries, its scales fitted on the job's held-out split (none: the "
                                              "shipped models/driver.pt)", metavar="FILE")
    no_reference: bool = option(False, "write models without a reference network (the policy then refuses "
                                       "--uncertainty reference for them)")
