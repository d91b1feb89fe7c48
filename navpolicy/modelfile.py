"""A model is one file: the network's weights and its JSON card, together.

    torch.save({"format": FORMAT, "card": "<JSON text>", "state_dict": {...}}, path)

One file, so one sha256 (the one `nav/model` announces) covers weights and card alike. The
card is JSON text rather than a nested dict so it round-trips exactly and `torch.load(...,
weights_only=True)` needs no custom types. Card fields (save_model fills the first three
from the network itself, so they cannot disagree with the weights):

    architecture   NetConfig fields           parameters   int, the network's count
    preprocessing  Preprocessing fields       name         str, published as policy.model
    data           dict (sha256 of the training set, sample counts, source)
    metrics        dict (test MSE, R^2 ...)   command      str, what produced the file
    uncertainty    dict, optional: the estimator and its calibration (navpolicy.uncertainty);
                   the file then also holds "novelty_reference", the training scans' cells
    ensemble       dict, optional: {"members": N, "seeds": [...], "weights_sha256": [...]};
                   the file then also holds "members", the state dicts of members 2..N (the
                   network above is member 1), all of the card's architecture
    reference      dict, optional: {"scales": ReferenceScales, "corpus": ..., "training": ...}
                   (navpolicy/reference.py, `wary reference`); the file then also holds
                   "reference", the state dict of the reference network, of the card's
                   architecture
    conformal      dict, optional: {"coverage", "sources": {"mc": Bands, "ensemble": Bands},
                   "weights_sha256": {"policy", "reference"}, ...}
                   (navpolicy/conformal.py, `wary conformal`); read by navpolicy/inference.py, not
                   here: a bad section costs the bands, never the model
"""
from __future__ import annotations

import hashlib
import io
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import torch

from common.files import atomic_write, file_sha256
from navpolicy.modelcard import FORMAT, ModelError
from navpolicy.network import NetConfig, PolicyNet, parameter_count
from navpolicy.preprocess import Preprocessing
from navpolicy.reference import ReferenceScales, step_cells
from navpolicy.uncertainty import Calibration, NoveltyIndex

REQUIRED = ("name", "architecture", "parameters", "preprocessing", "data", "metrics", "command")


@dataclass
class Model:
    net: PolicyNet          # in eval mode
    card: dict
    path: str
    sha256: str
    novelty: NoveltyIndex | None = None         # with a card's uncertainty section only
    calibration: Calibration | None = None
    members: list[PolicyNet] = field(default_factory=list)   # net first; empty without an ensemble
    reference: PolicyNet | None = None           # with a card's reference section only (`wary reference`)
    reference_scales: ReferenceScales | None = None
    step_novelty: NoveltyIndex | None = None     # what the reference's novelty step reads (its config.novelty)

    @property
    def name(self) -> str:
        return self.card["name"]


def _weights(net: PolicyNet) -> dict:
    return {k: v.detach().cpu().contiguous() for k, v in net.state_dict().items()}


def save_model(path: str | os.PathLike, net: PolicyNet, card: dict,
               novelty_reference=None, members: list[PolicyNet] = (), reference: PolicyNet | None = None) -> str:
    """Write net and card (and the novelty reference cells its uncertainty section needs, an
    ensemble's other members, and the reference network of a card's reference section) to
    `path` atomically (a watcher never sees half a file); returns the file's sha256."""
    if ("reference" in card) != (reference is not None):
        raise ModelError("a card's reference section and the reference network go together")
    if reference is not None and (reference.config != net.config or reference.prep != net.prep):
        raise ModelError("the reference network must have the network's architecture and preprocessing")
    if ("uncertainty" in card) != (novelty_reference is not None):
        raise ModelError("a card's uncertainty section and the novelty reference go together")
    if ("ensemble" in card) != bool(members) or (members and card["ensemble"].get("members") != len(members) + 1):
        raise ModelError("a card's ensemble section must count the network and its other members")
    if any(m.config != net.config or m.prep != net.prep for m in members):
        raise ModelError("every ensemble member must have the network's architecture and preprocessing")
    card = {**card, "architecture": asdict(net.config), "parameters": parameter_count(net),
            "preprocessing": asdict(net.prep)}
    missing = [k for k in REQUIRED if k not in card]
    if missing:
        raise ModelError(f"card lacks {', '.join(missing)}")
    blob = {"format": FORMAT, "card": json.dumps(card, indent=1, sort_keys=True),
            "state_dict": _weights(net)}
    if members:
        blob["members"] = [_weights(m) for m in members]
    if reference is not None:
        blob["reference"] = _weights(reference)
    if novelty_reference is not None:
        blob["novelty_reference"] = torch.from_numpy(np.ascontiguousarray(novelty_reference, dtype=np.float32))
    with atomic_write(path) as f:
        torch.save(blob, f)
    return file_sha256(path)


def _gist(text: str, limit: int = 120) -> str:
    """An exception's first sentence on one line, cut at a word (with ...) when still long:
    torch's own messages run to paragraphs of advice about other situations."""
    flat = " ".join(text.split())
    first = flat.split(". ", 1)[0].rstrip(".")
    if len(first) <= limit:
        return first
    return first[:limit].rsplit(" ", 1)[0] + " ..."


def load_model(path: str | os.PathLike, sha256: str | None = None) -> Model:
    """The model in `path`, checked: format, card fields, architecture vs weights, parameter
    count, finite weights, and the file's sha256 when one is given. Raises ModelError."""
    where = f"model file {path}"
    try:
        data = Path(path).read_bytes()  # once: the bytes hashed are the bytes loaded
    except OSError as exc:
        raise ModelError(f"{where}: cannot read ({exc.strerror or exc})") from None
    digest = hashlib.sha256(data).hexdigest()
    if sha256 is not None and digest != sha256.lower():
        raise ModelError(f"{where}: sha256 {digest[:12]}... is not the announced {sha256[:12]}...")
    try:
        blob = torch.load(io.BytesIO(data), map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises several unrelated types for a bad file
        raise ModelError(f"{where}: not a torch file ({type(exc).__name__}: {_gist(str(exc))})") from None
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ModelError(f"{where}: not a {FORMAT} model (no 'format': '{FORMAT}' entry)")
    try:
        card = json.loads(blob["card"])
        missing = [k for k in REQUIRED if k not in card]
        if missing:
            raise ModelError(f"{where}: card lacks {', '.join(missing)}")
        if not isinstance(card["name"], str) or not card["name"]:
            raise ModelError(f"{where}: card name must be a non-empty string")
        net = PolicyNet(NetConfig(**card["architecture"]), Preprocessing(**card["preprocessing"]))
    except ModelError:
        raise
    except Exception as exc:
        raise ModelError(f"{where}: bad card ({type(exc).__name__}: {exc})") from None
    count = parameter_count(net)
    if card["parameters"] != count:
        raise ModelError(f"{where}: card says {card['parameters']} parameters, its architecture has {count}")
    try:
        net.load_state_dict(blob["state_dict"], strict=True)
    except Exception as exc:
        raise ModelError(f"{where}: weights do not match the card's architecture ({_gist(str(exc), 200)})") from None
    if not all(torch.isfinite(p).all() for p in net.parameters()):
        raise ModelError(f"{where}: weights contain NaN or inf")
    net.eval()
    novelty, calibration = _uncertainty(blob, card, net, where)
    reference, scales = _reference(blob, card, net, where)
    step = None if scales is None else novelty if scales.config.novelty == "cells" else \
        NoveltyIndex(step_cells(novelty.reference, scales.config), novelty.k)
    return Model(net, card, str(path), digest, novelty, calibration, _members(blob, card, net, where),
                 reference, scales, step)


def _members(blob: dict, card: dict, net: PolicyNet, where: str) -> list[PolicyNet]:
    """An ensemble's members, net first; [] without a card's ensemble section."""
    if "ensemble" not in card:
        return []
    states = blob.get("members")
    expected = card["ensemble"].get("members") if isinstance(card["ensemble"], dict) else None
    if not isinstance(states, list) or not isinstance(expected, int) or len(states) + 1 != expected:
        raise ModelError(f"{where}: the card's ensemble section counts {expected!r} members, the file holds "
                         f"{len(states) + 1 if isinstance(states, list) else 1}")
    members = [net]
    for i, state in enumerate(states, start=2):
        member = PolicyNet(net.config, net.prep)
        try:
            member.load_state_dict(state, strict=True)
        except Exception as exc:
            first = str(exc).replace("\n", " ").replace("\t", "")[:200]
            raise ModelError(f"{where}: ensemble member {i} does not match the card's architecture ({first})") from None
        if not all(torch.isfinite(p).all() for p in member.parameters()):
            raise ModelError(f"{where}: ensemble member {i} has NaN or inf weights")
        members.append(member.eval())
    if card.get("uncertainty", {}).get("ensemble_at_quantile") is None:
        raise ModelError(f"{where}: an ensemble's card needs uncertainty.ensemble_at_quantile (its u's scale)")
    return members


def _reference(blob: dict, card: dict, net: PolicyNet, where: str) -> tuple:
    """The reference network and its scales of a card's reference section; (None, None) without one."""
    if "reference" not in card:
        return None, None
    if "uncertainty" not in card:
        raise ModelError(f"{where}: a reference needs the card's uncertainty section (its novelty reference)")
    try:
        scales = ReferenceScales.from_card(card["reference"]["scales"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}: bad reference section in the card ({type(exc).__name__}: {exc})") from None
    if not isinstance(blob.get("reference"), dict):
        raise ModelError(f"{where}: the card has a reference section but the file holds no reference network")
    reference = PolicyNet(net.config, net.prep)
    try:
        reference.load_state_dict(blob["reference"], strict=True)
    except Exception as exc:
        first = str(exc).replace("\n", " ").replace("\t", "")[:200]
        raise ModelError(f"{where}: the reference network does not match the card's architecture ({first})") from None
    if not all(torch.isfinite(p).all() for p in reference.parameters()):
        raise ModelError(f"{where}: the reference network has NaN or inf weights")
    return reference.eval(), scales


def _uncertainty(blob: dict, card: dict, net: PolicyNet, where: str):
    """The novelty index and calibration of a card's uncertainty section; (None, None) without one."""
    if "uncertainty" not in card:
        return None, None
    try:
        calibration = Calibration.from_card(card["uncertainty"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}: bad uncertainty section in the card ({type(exc).__name__}: {exc})") from None
    reference = blob.get("novelty_reference")
    cells = net.config.beams // calibration.config.cell
    if not isinstance(reference, torch.Tensor) or reference.ndim != 2 or reference.shape[1] != cells \
            or len(reference) == 0:
        raise ModelError(f"{where}: the card has an uncertainty section but no novelty reference of "
                         f"(N, {cells}) scan cells")
    reference = reference.numpy()
    if not np.isfinite(reference).all():
        raise ModelError(f"{where}: the novelty reference contains NaN or inf")
    return NoveltyIndex(reference, calibration.config.k), calibration
