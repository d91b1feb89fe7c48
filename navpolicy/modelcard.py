"""A model file as a launcher sees it, without torch: the shipped file's path, the estimators,
and what a file's card promises.

    card = read_card(path)                    # ModelError: not a model file of this format
    estimator_problem("reference", card.name, card.path, **card.holds())   # None, or the fix

A launcher (`wary up`, a campaign's workers) checks the model before it starts anything, so
that a run never starts to stand still; importing torch to do it cost 2.5 CPU s and as many
wall seconds before the first service started, in every `wary up` and every campaign worker.
The card and the names of the file's entries are enough for that check. The weights, their
shapes against the card and their finiteness are the policy's own loader's to check
(navpolicy/modelfile.py), when the policy starts: a file whose card promises
what its tensors do not hold is refused there, in one line, before the robot moves.

A model file is torch.save's zip: its pickle is read here with every torch object left as a
placeholder, no class outside `collections.OrderedDict` and torch's names built, no tensor
read.
"""
from __future__ import annotations

import collections
import json
import os
import pickle
import zipfile
from dataclasses import dataclass
from pathlib import Path

# The model `wary up` and the policy service load when given none (models/README.md).
DEFAULT_MODEL = Path(__file__).resolve().parents[1] / "models" / "driver.pt"
# The shipped models' sha256, one `HASH  NAME` line each: what makes a file there "shipped".
SHIPPED_SUMS = DEFAULT_MODEL.parent / "SHA256SUMS"
FORMAT = "wary-policy/1"
ESTIMATORS = ("mc", "novelty", "combined", "ensemble", "reference")


def shipped_models() -> dict[Path, str]:
    """Each shipped model file (models/NAME) with the sha256 it ships with."""
    try:
        lines = SHIPPED_SUMS.read_text().splitlines()
    except OSError:
        return {}
    return {DEFAULT_MODEL.parent / name: sha for sha, name in (line.split() for line in lines if line.strip())}


def is_shipped(path: str | os.PathLike) -> bool:
    """Whether `path` holds a shipped model as it was shipped: its sha256 is SHA256SUMS's."""
    from common.files import file_sha256

    path = Path(os.path.realpath(path))
    want = shipped_models().get(path)
    return want is not None and path.is_file() and file_sha256(path) == want


class ModelError(ValueError):
    """A model file that cannot be used; the message is one line naming the file."""


@dataclass(frozen=True)
class ModelCard:
    path: str
    name: str
    card: dict
    entries: frozenset      # the file's top-level entries: state_dict, novelty_reference, ...
    members: int            # an ensemble's other members

    def holds(self) -> dict:
        """What estimator_problem asks of a model, as this card and file promise it."""
        return {"calibrated": "uncertainty" in self.card and "novelty_reference" in self.entries,
                "reference": "reference" in self.card and "reference" in self.entries,
                "ensemble": self.members > 0}


def estimator_problem(requested: str, name: str, path, calibrated: bool, reference: bool,
                      ensemble: bool) -> str | None:
    """Why model `name` (at `path`) cannot serve u `requested`, in one line naming the fix;
    None when it can."""
    if requested not in ESTIMATORS:
        return f"unknown estimator {requested!r} (known: {', '.join(ESTIMATORS)})"
    if requested != "mc" and not calibrated:
        return (f"model {name} ({path}) has no novelty reference, which --uncertainty {requested} needs: "
                "retrain it with this version (wary train), or use --uncertainty mc")
    if requested == "reference" and not reference:
        return (f"model {name} ({path}) holds no reference network, which --uncertainty reference needs: "
                "add one with `wary reference`, or use another --uncertainty")
    if requested == "ensemble" and not ensemble:
        return (f"model {name} ({path}) holds one network, --uncertainty ensemble needs several: "
                "train one with `wary train --ensemble 5`, or use another --uncertainty")
    return None


class _Placeholder:
    """Stands for any torch object (a tensor, its storage, a rebuild function's result)."""

    def __init__(self, *args, **kwargs):
        pass

    def __setstate__(self, state):
        pass


class _CardUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if (module, name) == ("collections", "OrderedDict"):
            return collections.OrderedDict
        if module == "torch" or module.startswith("torch."):
            return _Placeholder
        raise pickle.UnpicklingError(f"{module}.{name} has no place in a model file")

    def persistent_load(self, pid):
        return _Placeholder()


def read_card(path: str | os.PathLike) -> ModelCard:
    """The card of the model file at `path` and the names of its entries (the module's
    docstring); ModelError, one line naming the file, for anything else."""
    where = f"model file {path}"
    try:
        with zipfile.ZipFile(path) as archive:
            pickled = next((n for n in archive.namelist() if n.endswith("/data.pkl")), None)
            if pickled is None:
                raise ModelError(f"{where}: not a torch file (no data.pkl in it)")
            blob = _CardUnpickler(archive.open(pickled)).load()
    except OSError as exc:
        raise ModelError(f"{where}: cannot read ({exc.strerror or exc})") from None
    except (zipfile.BadZipFile, pickle.UnpicklingError, EOFError, ValueError, TypeError, AttributeError) as exc:
        raise ModelError(f"{where}: not a torch file ({type(exc).__name__}: {str(exc)[:120]})") from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ModelError(f"{where}: not a {FORMAT} model (no 'format': '{FORMAT}' entry)")
    try:
        card = json.loads(blob["card"])
        name = card["name"]
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}: bad card ({type(exc).__name__}: {exc})") from None
    members = blob.get("members", ())
    return ModelCard(str(path), str(name), card, frozenset(blob), len(members) if isinstance(members, list) else 0)
