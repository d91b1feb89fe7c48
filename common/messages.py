"""The contract's messages (shared/contract/CONTRACT.md), one definition each.

Every payload on the bus is a msgpack map. `decode` validates a payload against its
message and raises `MessageError` naming the key, the field and what was wrong; `encode`
validates too, so a service can never publish what another would reject. Receivers ignore
fields they do not know; `decode` keeps them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import msgpack
import numpy as np

from common.contract import LEVELS, NO_LEVEL, REASONS


class MessageError(ValueError):
    """A payload that breaks the contract: names the key, the field and the problem."""

    def __init__(self, key: str, field: str | None, problem: str):
        self.key, self.field, self.problem = key, field, problem
        where = f"field '{field}'" if field else "payload"
        super().__init__(f"{key}: {where}: {problem}")


# Field kinds. Floats accept msgpack ints too (a publisher may send 0 for 0.0).
INT, FLOAT, STR, BYTES, BOOL, MAP = "int", "float", "str", "bytes", "bool", "map"


@dataclass(frozen=True)
class Field:
    name: str
    kind: str
    nullable: bool = False       # nil allowed (policy.u under --deterministic)
    finite: bool = True          # floats: NaN and +-inf rejected
    choices: tuple = ()          # str: the allowed values
    min_value: float | None = None
    optional: bool = False       # may be absent (a version-1 sender); checked when present


@dataclass(frozen=True)
class Message:
    name: str
    fields: tuple[Field, ...]
    check: Callable[[dict, str], None] | None = None   # cross-field rules, raises MessageError

    def decode(self, payload: bytes, key: str | None = None) -> dict:
        key = key or self.name
        try:
            msg = msgpack.unpackb(payload, raw=False, strict_map_key=False)
        except Exception as exc:  # msgpack raises several unrelated types
            raise MessageError(key, None, f"not msgpack ({type(exc).__name__})") from None
        if not isinstance(msg, dict):
            raise MessageError(key, None, f"not a map but {type(msg).__name__}")
        self.validate(msg, key)
        return msg

    def validate(self, msg: dict, key: str | None = None) -> None:
        key = key or self.name
        for f in self.fields:
            if f.name not in msg:
                if f.optional:
                    continue
                raise MessageError(key, f.name, "missing")
            _check_field(f, msg[f.name], key)
        if self.check is not None:
            self.check(msg, key)

    def encode(self, msg: dict) -> bytes:
        """Validated msgpack bytes; numpy scalars become Python numbers first."""
        plain = {k: _plain(v) for k, v in msg.items()}
        self.validate(plain)
        return msgpack.packb(plain, use_bin_type=True)


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        raise TypeError("numpy arrays do not pack: send arr.astype('<f4').tobytes()")
    return value


def _check_field(f: Field, value: Any, key: str) -> None:
    if value is None:
        if f.nullable:
            return
        raise MessageError(key, f.name, "nil where a value is required")
    if f.kind == INT:
        if isinstance(value, bool) or not isinstance(value, int):
            raise MessageError(key, f.name, f"expected int, got {type(value).__name__}")
    elif f.kind == FLOAT:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise MessageError(key, f.name, f"expected float, got {type(value).__name__}")
        if f.finite and not math.isfinite(value):
            raise MessageError(key, f.name, f"non-finite value {value}")
    elif f.kind == STR:
        if not isinstance(value, str):
            raise MessageError(key, f.name, f"expected str, got {type(value).__name__}")
        if f.choices and value not in f.choices:
            raise MessageError(key, f.name, f"{value!r} is not one of {', '.join(f.choices)}")
    elif f.kind == BYTES:
        if not isinstance(value, (bytes, bytearray)):
            raise MessageError(key, f.name, f"expected bytes, got {type(value).__name__}")
    elif f.kind == BOOL:
        if not isinstance(value, bool):
            raise MessageError(key, f.name, f"expected bool, got {type(value).__name__}")
    elif f.kind == MAP:
        if not isinstance(value, dict):
            raise MessageError(key, f.name, f"expected map, got {type(value).__name__}")
    if f.min_value is not None and value < f.min_value:
        raise MessageError(key, f.name, f"{value} is below {f.min_value}")


SEQ = Field("seq", INT, min_value=0)
STAMP = Field("stamp", FLOAT, min_value=0.0)

# The most beams a scan may carry: a bound so a hostile payload cannot make us allocate a
# huge array. Real LiDARs top out well below this.
MAX_BEAMS = 100_000


def _check_scan(msg: dict, key: str) -> None:
    n, rest = divmod(len(msg["ranges"]), 4)
    if rest or n == 0:
        raise MessageError(key, "ranges", f"{len(msg['ranges'])} bytes is not a whole number of float32 beams")
    if n > MAX_BEAMS:
        raise MessageError(key, "ranges", f"{n} beams is more than {MAX_BEAMS}")
    if msg["angle_increment"] == 0:
        raise MessageError(key, "angle_increment", "is zero")
    # Each beam's angle must be finite too, or a receiver's bearing overflows to inf.
    if not math.isfinite(msg["angle_min"] + n * msg["angle_increment"]):
        raise MessageError(key, "angle_increment", f"beam angles overflow over {n} beams")
    if not 0 <= msg["range_min"] < msg["range_max"]:
        raise MessageError(key, "range_min", f"need 0 <= range_min < range_max, got "
                                             f"{msg['range_min']} and {msg['range_max']}")


SCAN = Message("scan", (SEQ, STAMP, Field("angle_min", FLOAT), Field("angle_increment", FLOAT),
                        Field("range_min", FLOAT), Field("range_max", FLOAT),
                        Field("ranges", BYTES)), _check_scan)
ODOM = Message("odom", (SEQ, STAMP, Field("x", FLOAT), Field("y", FLOAT), Field("yaw", FLOAT),
                        Field("v", FLOAT), Field("w", FLOAT), Field("clearance", FLOAT)))
POLICY = Message("policy", (SEQ, STAMP, Field("v", FLOAT), Field("w", FLOAT),
                            Field("sigma_v", FLOAT, min_value=0.0), Field("sigma_w", FLOAT, min_value=0.0),
                            Field("u", FLOAT, nullable=True, min_value=0.0),
                            Field("samples", INT, min_value=1), Field("model", STR),
                            Field("infer_ms", FLOAT, min_value=0.0),
                            # Contract version 2: the uncertainty's components; u stays what
                            # the arbiter's thresholds apply to.
                            Field("u_mc", FLOAT, min_value=0.0, optional=True),
                            Field("novelty", FLOAT, min_value=0.0, optional=True),
                            Field("sensor", FLOAT, min_value=0.0, optional=True),
                            Field("collapsed", BOOL, optional=True),
                            Field("uncertainty", STR, optional=True)))
RISK = Message("risk", (SEQ, STAMP, Field("risk", FLOAT, min_value=0.0), Field("level", STR, choices=LEVELS),
                        Field("min_range", FLOAT, finite=False), Field("bearing", FLOAT),
                        Field("profile", STR)))
# cmd_vel.recovery: the command is the matrix's (none), the recovery's backing up or turning,
# or a stop because the arbiter gave up on a stuck robot; cmd_vel.recovery_event marks the
# command a recovery starts on, the first one after it (end), and the first stop of giving up.
RECOVERY_PHASES = ("none", "backup", "turn", "gave_up")
RECOVERY_EVENTS = ("none", "start", "end", "give_up")
CMD_VEL = Message("cmd_vel", (SEQ, STAMP, Field("v", FLOAT), Field("w", FLOAT), Field("alpha", FLOAT),
                              Field("unc_level", STR, choices=LEVELS + (NO_LEVEL,)),
                              Field("risk_level", STR, choices=LEVELS),
                              Field("reason", STR, choices=REASONS),
                              Field("v_policy", FLOAT), Field("w_policy", FLOAT),
                              # Contract version 2: what the shield did, and the time to
                              # contact along the matrix's command (+inf when none).
                              Field("shield", STR, optional=True),
                              Field("ttc", FLOAT, finite=False, min_value=0.0, optional=True),
                              # The project's own (the contract lets a receiver ignore them): what
                              # the arbiter's recovery did (services/arbiter/recovery.py).
                              Field("recovery", STR, choices=RECOVERY_PHASES, optional=True),
                              Field("recovery_event", STR, choices=RECOVERY_EVENTS, optional=True)))
EXPERT = Message("expert", (SEQ, STAMP, Field("v", FLOAT), Field("w", FLOAT)))
COLLISION = Message("collision", (SEQ, STAMP, Field("x", FLOAT), Field("y", FLOAT), Field("other", STR)))
EPISODE = Message("episode", (Field("event", STR, choices=("start", "end")), STAMP, Field("world", STR),
                              Field("seed", INT), Field("reason", STR)))
MODEL = Message("model", (Field("model", STR), Field("path", STR), Field("sha256", STR),
                          Field("metrics", MAP)))


def scan_ranges(msg: dict) -> np.ndarray:
    """The beams of a decoded scan as float32 (a read-only view of the payload)."""
    return np.frombuffer(msg["ranges"], dtype="<f4")


def pack_ranges(ranges: np.ndarray) -> bytes:
    return np.asarray(ranges, dtype="<f4").tobytes()


def unpack_map(payload: bytes, key: str) -> dict:
    """A msgpack map with no schema (status replies, requests)."""
    try:
        msg = msgpack.unpackb(payload, raw=False, strict_map_key=False)
    except Exception as exc:
        raise MessageError(key, None, f"not msgpack ({type(exc).__name__})") from None
    if not isinstance(msg, dict):
        raise MessageError(key, None, f"not a map but {type(msg).__name__}")
    return msg


def pack_map(msg: dict) -> bytes:
    return msgpack.packb({k: _plain(v) for k, v in msg.items()}, use_bin_type=True)

# The message each per-robot topic carries (the key's last segment), and nav/model's.
BY_TOPIC = {"scan": SCAN, "odom": ODOM, "policy": POLICY, "risk": RISK, "cmd_vel": CMD_VEL,
            "expert": EXPERT, "collision": COLLISION, "episode": EPISODE, "model": MODEL}


def message_for_key(key: str) -> Message | None:
    """The contract's message for a key (`nav/<r>/scan`, `nav/model`, ...); None for others."""
    return BY_TOPIC.get(key.rsplit("/", 1)[-1])


def decode_contract(key: str, payload: bytes) -> dict | None:
    """A payload decoded as its key's contract message; None for keys the contract gives no
    message (status, liveliness). Raises MessageError when it breaks the contract."""
    message = message_for_key(key)
    return None if message is None else message.decode(payload, key)
