"""Training arrays from recordings: each scan paired with the expert's (v, w) for it.

    from navpolicy.dataset import ExtractOptions, load

    data = load(["runs/phase1", "extra.npz"], ExtractOptions(join="seq"))
    data.x, data.y          # (N, 360) network inputs, (N, 2) labels, float32
    data.report             # scans seen, kept, dropped by reason

Pairing (`ExtractOptions.join`):
- `seq`: the expert message with the scan's own seq. The expert answers every scan with its
  seq, so in a recording of the stack this is exact.
- `stamp` / `log`: the expert message nearest in time (its `stamp`, or its receipt time)
  within `tolerance` seconds, as the seed paired keyboard teleop with scans. For command
  streams that are not seq-aligned (other rates, other publishers).

ROS 2 bags (a rosbag2 folder, or one ROS 2 .mcap or .db3: common.rosbag) are the other kind
of recording: a robot's own, where nothing pairs a scan with a command but time. Each scan
is labelled with the command received within `lag` after it (common.scan_pairing); `seq` is
then the scan's index in the bag and `stamp` its receipt time. `scan_topic` and `cmd_topic`
name the topics when finding them by type is not enough.

Pairs never cross robots or episodes: seq restarts with every sim run, so an `episode`
start message opens a new pairing scope. Each scan also carries the policy's `u` for its seq
when the recording has one (NaN otherwise): DAgger's gate reads it.

Inputs are `navpolicy.preprocess`, the policy's own, with the given `Preprocessing`, so
training sees what inference sees. One recording's arrays are cached in an npz named by the
sha256 of the file and of the options, so re-reading a recording costs a file hash. Datasets (`.npz`, as
`Dataset.save` writes) load as they are, after a check that their preprocessing matches.
"""
from __future__ import annotations

import hashlib
import json
import os
from collections import Counter
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path

import numpy as np

from common import keys
from common.files import atomic_write, file_sha256
from common.messages import MessageError, scan_ranges
from common.recording import RecordingError, read_messages
from common.rosbag import BagError, is_bag, read_robot_log
from common.scan_pairing import REASONS, LagWindow, clock_jumps, label_scans
from navpolicy.preprocess import Preprocessing, preprocess

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CACHE = ROOT / "data" / "cache"   # git ignores data/
FORMAT = "wary-dataset/1"
JOINS = ("seq", "stamp", "log")
# Why a scan did not become a sample; the report counts each.
DROP_REASONS = ("no expert label", "beyond tolerance", "bad beam count", "invalid scan",
                "duplicate seq", *REASONS.values(), "clock jump")
# The lag window's default, measured on bags made from a collected run whose true pairing is
# known (tests/robot_bag.py; docs/ros2.md "Pairing"): a scan's answer arrives after the
# operator's reaction, the teleop node's next repeat (up to 0.1 s at 10 Hz) and transport,
# and the next scan's answer no sooner than one scan period (0.2 s at 5 Hz) later. Every
# latest edge from 0.19 to 0.20 s labelled every scan right, with 3 ms and 40 ms of transport.
DEFAULT_LAG = (0.0, 0.19)
# s: zero commands for longer than this are the operator not driving (common.scan_pairing).
DEFAULT_IDLE_AFTER = 1.0


class DatasetError(ValueError):
    """Inputs that give no training data: the message names the path and what was wrong."""


@dataclass(frozen=True)
class ExtractOptions:
    join: str = "seq"          # seq | stamp | log, see the module docstring
    tolerance: float = 0.1     # s, the most a label may lie from its scan (stamp/log joins)
    beams: int = 360           # scans with another beam count are dropped
    # ROS 2 bags (see the module docstring): the topics (None: found by type) and the pairing.
    scan_topic: str | None = None
    cmd_topic: str | None = None
    lag: tuple = DEFAULT_LAG   # s, (earliest, latest) after the scan's receipt
    idle_after: float = DEFAULT_IDLE_AFTER

    def __post_init__(self):
        object.__setattr__(self, "lag", tuple(self.lag))     # a list when read back from JSON
        LagWindow(*self.lag)
        if not (isinstance(self.idle_after, (int, float)) and self.idle_after > 0):
            raise ValueError(f"idle_after must be a positive number of seconds, not {self.idle_after!r}")
        if self.join not in JOINS:
            raise ValueError(f"join must be one of {', '.join(JOINS)}, not {self.join!r}")
        if not (isinstance(self.tolerance, (int, float)) and 0 < self.tolerance < float("inf")):
            raise ValueError(f"tolerance must be a positive number of seconds, not {self.tolerance!r}")
        if not (isinstance(self.beams, int) and self.beams > 0):
            raise ValueError(f"beams must be a positive int, not {self.beams!r}")


@dataclass
class Report:
    scans: int = 0
    kept: int = 0
    dropped: Counter = field(default_factory=Counter)   # reason -> scans
    invalid_labels: int = 0
    unused_labels: int = 0
    notes: list = field(default_factory=list)   # one line each: what a bag held, what was cut

    def add(self, other: "Report") -> None:
        self.scans += other.scans
        self.kept += other.kept
        self.dropped.update(other.dropped)
        self.invalid_labels += other.invalid_labels
        self.unused_labels += other.unused_labels
        self.notes += other.notes

    def as_dict(self) -> dict:
        return {"scans": self.scans, "kept": self.kept, "dropped": dict(self.dropped),
                "invalid_labels": self.invalid_labels, "unused_labels": self.unused_labels,
                "notes": self.notes}

    def line(self) -> str:
        drops = ", ".join(f"{n} {why}" for why, n in sorted(self.dropped.items())) or "none"
        return "".join(f"{note}\n" for note in self.notes) + (
            f"{self.kept} of {self.scans} scans kept; dropped: {drops}; labels invalid "
            f"{self.invalid_labels}, unused {self.unused_labels}")


@dataclass
class Dataset:
    x: np.ndarray        # (N, beams) float32, preprocessed scans
    y: np.ndarray        # (N, 2) float32, the expert's (v, w)
    u: np.ndarray        # (N,) float32, the policy's u for that scan, NaN when none
    seq: np.ndarray      # (N,) int64
    stamp: np.ndarray    # (N,) float64, sim time of the scan
    origin: np.ndarray   # (N,) int32, index into sources
    sources: list[dict]  # one per input: path, sha256, bytes, samples
    prep: Preprocessing
    report: Report = field(default_factory=Report)

    def __len__(self) -> int:
        return len(self.y)

    def sha256(self) -> str:
        """Of the arrays trained on (inputs and labels): equal for equal data from any files."""
        return hashlib.sha256(np.ascontiguousarray(self.x).tobytes()
                              + np.ascontiguousarray(self.y).tobytes()).hexdigest()

    def subset(self, index) -> "Dataset":
        """The samples at `index`; each source's `samples` counts what is left of it."""
        index = np.asarray(index, dtype=np.int64)
        origin = self.origin[index]
        sources = [{**s, "samples": int((origin == i).sum())} for i, s in enumerate(self.sources)]
        return Dataset(self.x[index], self.y[index], self.u[index], self.seq[index], self.stamp[index],
                       origin, sources, self.prep, self.report)

    def save(self, path: str | os.PathLike) -> str:
        """Write an npz (atomically) that `load` reads back; returns its sha256."""
        meta = {"format": FORMAT, "sources": self.sources, "prep": asdict(self.prep),
                "report": self.report.as_dict()}
        with atomic_write(path) as f:
            np.savez(f, x=self.x, y=self.y, u=self.u, seq=self.seq, stamp=self.stamp,
                     origin=self.origin, meta=np.array(json.dumps(meta)))
        return file_sha256(path)


def _read_npz(path: Path) -> Dataset:
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            if meta.get("format") != FORMAT:
                raise DatasetError(f"{path}: not a {FORMAT} dataset")
            report = Report(**{**meta["report"], "dropped": Counter(meta["report"]["dropped"])})
            return Dataset(z["x"], z["y"], z["u"], z["seq"], z["stamp"], z["origin"], meta["sources"],
                           Preprocessing(**meta["prep"]), report)
    except DatasetError:
        raise
    except Exception as exc:   # numpy and zipfile raise many types for a bad file
        raise DatasetError(f"{path}: not a readable dataset ({type(exc).__name__}: {exc})") from None


def _options_digest(options: ExtractOptions, prep: Preprocessing) -> str:
    text = json.dumps({"format": FORMAT, "options": asdict(options), "prep": asdict(prep)}, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


class _Scope:
    """Scans, labels and u of one (robot, episode): pairs never leave it."""

    def __init__(self):
        self.scans: list[tuple] = []           # (seq, stamp, log_s, ranges, range_min)
        self.labels: dict[int, tuple] = {}     # seq -> (stamp, log_s, v, w)
        self.u: dict[int, float] = {}


def _scopes(path: Path, options: ExtractOptions, report: Report) -> list[_Scope]:
    wanted = [keys.topic("*", t) for t in ("scan", "expert", "policy", "episode")]
    scopes: dict[tuple, _Scope] = {}
    episode: Counter = Counter()
    order: list[_Scope] = []

    def scope(robot: str) -> _Scope:
        k = (robot, episode[robot])
        if k not in scopes:
            scopes[k] = _Scope()
            order.append(scopes[k])
        return scopes[k]

    for rec in read_messages(path, keys=wanted):
        robot, topic = keys.robot_of(rec.key), rec.key.rsplit("/", 1)[-1]
        try:
            msg = rec.decode()
        except MessageError:
            if topic == "scan":
                report.scans += 1
                report.dropped["invalid scan"] += 1
            elif topic == "expert":
                report.invalid_labels += 1
            continue
        if topic == "episode":
            if msg["event"] == "start":
                episode[robot] += 1
        elif topic == "scan":
            report.scans += 1
            ranges = scan_ranges(msg)
            if len(ranges) != options.beams:
                report.dropped["bad beam count"] += 1
                continue
            scope(robot).scans.append((msg["seq"], msg["stamp"], rec.log_time / 1e9, ranges, msg["range_min"]))
        elif topic == "expert":
            scope(robot).labels.setdefault(msg["seq"], (msg["stamp"], rec.log_time / 1e9, msg["v"], msg["w"]))
        elif msg["u"] is not None:
            scope(robot).u.setdefault(msg["seq"], msg["u"])
    return order


def _pair(scope: _Scope, options: ExtractOptions, report: Report) -> list[tuple]:
    """(scan, label) pairs of one scope, in scan order; counts the drops."""
    pairs, seen, used = [], set(), set()
    if options.join != "seq":
        by_time = sorted(scope.labels.items(), key=lambda kv: kv[1][0 if options.join == "stamp" else 1])
        times = np.array([lab[0 if options.join == "stamp" else 1] for _, lab in by_time])
    for scan in scope.scans:
        seq = scan[0]
        if seq in seen:
            report.dropped["duplicate seq"] += 1
            continue
        seen.add(seq)
        if options.join == "seq":
            label_seq = seq if seq in scope.labels else None
            if label_seq is None:
                report.dropped["no expert label"] += 1
                continue
        else:
            if not len(times):
                report.dropped["no expert label"] += 1
                continue
            t = scan[1] if options.join == "stamp" else scan[2]
            i = int(np.searchsorted(times, t))
            best = min((j for j in (i - 1, i) if 0 <= j < len(times)), key=lambda j: abs(times[j] - t))
            if abs(times[best] - t) > options.tolerance:
                report.dropped["beyond tolerance"] += 1
                continue
            label_seq = by_time[best][0]
        used.add(label_seq)
        pairs.append((scan, scope.labels[label_seq], scope.u.get(seq, np.nan)))
    report.unused_labels += len(scope.labels) - len(used)
    return pairs


def extract(path: str | os.PathLike, options: ExtractOptions = ExtractOptions(),
            prep: Preprocessing = Preprocessing(), cache: str | os.PathLike | None = DEFAULT_CACHE) -> Dataset:
    """One recording's samples; from the cache when this file was extracted with these options."""
    path = Path(path)
    try:
        size, digest = _size_and_sha256(path)
    except OSError as exc:
        raise DatasetError(f"{path}: cannot read ({exc.strerror})") from None
    cached = Path(cache) / f"{digest[:20]}-{_options_digest(options, prep)[:12]}.npz" if cache else None
    if cached is not None and cached.exists():
        data = _read_npz(cached)
        data.sources = [{**data.sources[0], "path": str(path)}]
        return data
    data = _extract_bag(path, options, prep) if is_bag(path) else _extract_recording(path, options, prep)
    data.sources = [{"path": str(path), "sha256": digest, "bytes": size, "samples": len(data)}]
    if cached is not None:
        data.save(cached)
    return data


def _size_and_sha256(path: Path) -> tuple[int, str]:
    """Of a file, or of a folder's files (a rosbag2 bag): their names and contents in order."""
    if not path.is_dir():
        return path.stat().st_size, file_sha256(path)
    files = sorted(p for p in path.rglob("*") if p.is_file())
    text = "".join(f"{p.relative_to(path)}\0{file_sha256(p)}\n" for p in files)
    return sum(p.stat().st_size for p in files), hashlib.sha256(text.encode()).hexdigest()


def _samples(ranges, range_min, y, u, seq, stamp, prep: Preprocessing, report: Report) -> Dataset:
    n = len(y)
    report.kept = n
    return Dataset(x=preprocess(ranges, range_min, prep), y=np.asarray(y, np.float32).reshape(n, 2),
                   u=np.asarray(u, np.float32), seq=np.asarray(seq, np.int64),
                   stamp=np.asarray(stamp, np.float64), origin=np.zeros(n, np.int32), sources=[],
                   prep=prep, report=report)


def _extract_recording(path: Path, options: ExtractOptions, prep: Preprocessing) -> Dataset:
    report = Report()
    try:
        pairs = [p for s in _scopes(path, options, report) for p in _pair(s, options, report)]
    except RecordingError as exc:
        raise DatasetError(str(exc)) from None
    ranges = np.stack([p[0][3] for p in pairs]) if pairs else np.zeros((0, options.beams), np.float32)
    return _samples(ranges, [p[0][4] for p in pairs], [(p[1][2], p[1][3]) for p in pairs],
                    [p[2] for p in pairs], [p[0][0] for p in pairs], [p[0][1] for p in pairs], prep, report)


def _extract_bag(path: Path, options: ExtractOptions, prep: Preprocessing) -> Dataset:
    """A robot's bag: each scan labelled by time (common.scan_pairing), the rest counted."""
    try:
        log = read_robot_log(path, options.scan_topic, options.cmd_topic)
    except BagError as exc:
        raise DatasetError(str(exc)) from None
    lag = LagWindow(*options.lag)
    labels = label_scans(log.scan_t, log.cmd_t, log.cmd_v, log.cmd_w, lag, options.idle_after)
    jumps = clock_jumps(log.scan_t, log.scan_stamp, lag)
    report = Report(scans=len(log.scan_t) + log.invalid_scans, invalid_labels=log.invalid_commands,
                    notes=list(log.notes))
    report.notes.append(f"{path}: {len(log.scan_t)} scans on {log.scan_topic}, {len(log.cmd_t)} commands on "
                        f"{log.cmd_topic} ({labels.repeats} repeats), {len(log.odom)} odometry; "
                        f"labels: the newest command {lag.earliest:g} to {lag.latest:g} s after each scan")
    for at, size in zip(jumps.at, jumps.size):
        report.notes.append(f"{path}: clock jump at {at:.3f} s (bag clock): the scans' stamps and the bag's "
                            f"clock part by {size:+.3f} s; the scans around it are dropped")
    # Each dropped scan counted once: a clock jump before any other reason.
    drops = {"invalid scan": log.invalid_scans, "clock jump": int(jumps.dropped.sum()),
             **{why: int(np.sum((labels.reason == code) & ~jumps.dropped)) for code, why in REASONS.items()}}
    report.dropped.update({why: n for why, n in drops.items() if n})
    keep = (labels.command >= 0) & ~jumps.dropped
    command = labels.command[keep]
    report.unused_labels = len(log.cmd_t) - len(np.unique(command))
    return _samples(log.ranges[keep], log.range_min[keep], np.stack([log.cmd_v[command], log.cmd_w[command]], 1),
                    np.full(len(command), np.nan), np.flatnonzero(keep), log.scan_t[keep], prep, report)


def concat(parts: list[Dataset]) -> Dataset:
    """One dataset from several; `origin` re-indexed into the joined list of sources."""
    if not parts:
        raise DatasetError("no inputs given")
    prep = parts[0].prep
    for p in parts[1:]:
        if p.prep != prep:
            raise DatasetError(f"{p.sources[0]['path']}: preprocessing {p.prep} differs from {prep}")
    sources, origins, report = [], [], Report()
    for p in parts:
        origins.append(p.origin + len(sources))
        sources += p.sources
        report.add(p.report)
    cat = lambda name: np.concatenate([getattr(p, name) for p in parts])  # noqa: E731
    return Dataset(cat("x"), cat("y"), cat("u"), cat("seq"), cat("stamp"), np.concatenate(origins),
                   sources, prep, report)


def expand(paths: list[str | os.PathLike]) -> list[Path]:
    """Recordings, bags and datasets named by `paths`; a folder that is no bag stands for the
    recordings (.mcap) and bags (folders with metadata.yaml) under it."""
    out = []
    for p in map(Path, paths):
        if p.is_dir() and is_bag(p):
            out.append(p)
        elif p.is_dir():
            bags = sorted({m.parent for m in p.rglob("metadata.yaml")})
            found = bags + sorted(f for f in p.rglob("*.mcap") if not any(b in f.parents for b in bags))
            if not found:
                raise DatasetError(f"{p}: folder holds no .mcap recording or ROS 2 bag")
            out += found
        elif p.exists():
            out.append(p)
        else:
            raise DatasetError(f"{p}: no such file or folder")
    return out


def load(paths: list[str | os.PathLike], options: ExtractOptions = ExtractOptions(),
         prep: Preprocessing = Preprocessing(), cache: str | os.PathLike | None = DEFAULT_CACHE) -> Dataset:
    """All samples of recordings (.mcap), ROS 2 bags, folders of them and datasets (.npz),
    joined in order."""
    parts = []
    for path in expand(paths):
        if path.suffix == ".npz":
            part = _read_npz(path)
            part.sources = [{**s, "via": str(path)} for s in part.sources]
        else:
            part = extract(path, options, prep, cache)
        parts.append(part)
    data = concat(parts)
    if data.prep != prep:
        raise DatasetError(f"datasets were preprocessed with {data.prep}, the network takes {prep}")
    if len(data) == 0:
        raise DatasetError(f"no samples in {', '.join(map(str, paths))}: {data.report.line()}")
    return data


def options_from(mapping: dict) -> ExtractOptions:
    """ExtractOptions from the fields of `mapping` it names (others ignored); ValueError if bad."""
    names = {f.name for f in fields(ExtractOptions)}
    return ExtractOptions(**{k: v for k, v in mapping.items() if k in names})
