"""The trainer service: training jobs on request, each model announced on nav/model.

    python -m services.trainer --out DIR [--data DIR]... [bus options]

Queryable nav/<r>/trainer/train takes a msgpack map (README.md beside this file):

    {"recordings": [...], "datasets": [...], "name": "...", "options": {"epochs": 100, ...}}

and answers at once: {"id": "..."} once the inputs are read and the options checked, or an
error reply {"error": "..."} naming what was wrong (missing file, no samples, bad option,
a path outside the data roots). The service reads only under its --data roots (each path
and each file a folder stands for, after symlinks) and writes only under --out (its
models, and its extraction cache, which must lie there too): whoever may ask it to train
cannot make it read or overwrite anything else. Every model carries a reference network for
u `reference` (--reference-from, the operator's choice, never a request's; by default the
shipped model's; --no-reference: none), its scales fitted on the job's held-out split.
Jobs run one at a time on the main thread, in arrival order; nav/<r>/trainer/status shows
their state, epoch and losses. A finished job's model is written to DIR/<name>.pt and
announced on nav/model (model, path, sha256, metrics), which the policy swaps to.

Threads: Zenoh's thread only queues the query; the runtime's request thread hands it to
`Trainer.submit`, which checks it and extracts the data, and replies; the main thread trains. A request never waits
for a training in progress, and SIGTERM stops a training between two batches.
"""
from __future__ import annotations

import argparse
import itertools
import json
import queue
import re
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from common import keys, options
from common.bus import add_bus_args, open_session
from common.messages import MODEL, MessageError, unpack_map
from common.process import keep_freed_memory
from common.runtime import Node, Output, ServiceRuntime
from navpolicy import dataset
from navpolicy.carry import carry, reference_source
from navpolicy.modelcard import DEFAULT_MODEL
from navpolicy.modelfile import save_model
from navpolicy.network import NetConfig
from navpolicy.training import Cancelled, Epoch, TrainConfig, model_card, train
from services.trainer.config import TrainerConfig

REQUEST_FIELDS = ("recordings", "datasets", "name", "options")
OPTION_FIELDS = tuple(TrainConfig.__dataclass_fields__) + tuple(dataset.ExtractOptions.__dataclass_fields__)
NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]{0,99}")
KEEP_JOBS = 20        # finished jobs listed in status

NODE = Node("trainer", outputs={"model": Output(keys.MODEL, MODEL)},
            queryables={"train": keys.train("{robot}")})


class RequestError(ValueError):
    pass


@dataclass
class Job:
    id: str
    name: str
    data: dataset.Dataset | None     # released once the job has run
    samples: int
    config: TrainConfig
    request: dict
    state: str = "queued"            # queued, running, done, failed, cancelled
    epoch: int = 0
    train_mse: float | None = None
    test_mse: float | None = None
    error: str | None = None
    model_path: str | None = None
    sha256: str | None = None
    metrics: dict = field(default_factory=dict)
    submitted: float = field(default_factory=time.time)

    def status(self) -> dict:
        return {"id": self.id, "name": self.name, "state": self.state, "epoch": self.epoch,
                "epochs": self.config.epochs, "train_mse": self.train_mse, "test_mse": self.test_mse,
                "samples": self.samples, "error": self.error, "path": self.model_path, "sha256": self.sha256}


def check_readable(paths: list[str], roots: tuple[Path, ...]) -> list[Path]:
    """The files `paths` stand for, each resolved and under one of `roots` (resolved);
    RequestError naming the first that is not, or that does not exist."""
    def inside(p: Path) -> bool:
        return any(p.is_relative_to(root) for root in roots)

    where = ", ".join(map(str, roots))
    for given in paths:
        if not inside(Path(given).resolve()):
            raise RequestError(f"{given}: outside the trainer's data roots ({where}); put it under one "
                               f"or start the trainer with --data naming its folder")
    try:
        files = [p.resolve() for p in dataset.expand(paths)]
    except dataset.DatasetError as exc:
        raise RequestError(str(exc)) from None
    for f in files:
        if not inside(f):
            raise RequestError(f"{f}: a link out of the trainer's data roots ({where}); refused")
    return files


def parse_request(payload: bytes, key: str, cache, roots: tuple[Path, ...]) -> tuple[dict, dataset.Dataset, TrainConfig]:
    """(request, data, config) from a request's bytes; RequestError says what was wrong."""
    try:
        req = unpack_map(payload, key)
    except MessageError as exc:
        raise RequestError(str(exc)) from None
    unknown = sorted(set(map(str, req)) - set(REQUEST_FIELDS))
    if unknown:
        raise RequestError(f"unknown field(s) {', '.join(unknown)}; a request has {', '.join(REQUEST_FIELDS)}")
    paths = []
    for f in ("recordings", "datasets"):
        value = req.get(f, [])
        if not isinstance(value, list) or not all(isinstance(p, str) and p for p in value):
            raise RequestError(f"'{f}' must be a list of paths")
        paths += value
    if not paths:
        raise RequestError("nothing to train on: give 'recordings' and/or 'datasets'")
    name = req.get("name")
    if name is not None and (not isinstance(name, str) or not NAME.fullmatch(name)):
        raise RequestError(f"'name' must be letters, digits, '.', '_' or '-' (a file name), not {name!r}")
    options = req.get("options", {})
    if not isinstance(options, dict):
        raise RequestError("'options' must be a map")
    unknown = sorted(set(map(str, options)) - set(OPTION_FIELDS))
    if unknown:
        raise RequestError(f"unknown option(s) {', '.join(unknown)}; options are {', '.join(OPTION_FIELDS)}")
    try:
        config = TrainConfig.from_options(options)
        extraction = dataset.options_from(options)
    except (TypeError, ValueError) as exc:
        raise RequestError(f"bad option: {exc}") from None
    files = check_readable(paths, roots)
    try:
        data = dataset.load(files, extraction, cache=cache)
    except dataset.DatasetError as exc:
        raise RequestError(str(exc)) from None
    return req, data, config


class Trainer:
    def __init__(self, config: TrainerConfig, robot: str):
        self.key = keys.train(robot)
        self.out = Path(config.out).resolve()
        self.roots = tuple(Path(r).resolve() for r in config.data)
        self.cache = Path(config.cache).resolve() if config.cache else self.out / "cache"
        self.jobs: dict[str, Job] = {}
        self.pending: queue.Queue[Job] = queue.Queue()
        self.current: Job | None = None
        self._ids = itertools.count(1)
        self._start = time.strftime("%Y%m%d-%H%M%S")
        self._lock = threading.Lock()
        self.reference_from = None if config.no_reference else (config.reference_from or str(DEFAULT_MODEL))
        self.explicit_reference = config.reference_from is not None

    def status_extra(self) -> dict:
        with self._lock:
            jobs = list(self.jobs.values())[-KEEP_JOBS:]
            return {"out": str(self.out), "data": [str(r) for r in self.roots], "current": self.current.id if self.current else None,
                    "queued": self.pending.qsize(), "jobs": [j.status() for j in jobs]}

    def submit(self, payload: bytes) -> dict:
        """The reply to a training request once its job is queued; RequestError (a
        ValueError) when it cannot be."""
        request, data, config = parse_request(payload, self.key, self.cache, self.roots)
        n = next(self._ids)
        job = Job(f"{self._start}-{n}", request.get("name") or f"bc-{self._start}-{n}", data, len(data),
                  config, request)
        with self._lock:
            self.jobs[job.id] = job
        self.pending.put(job)
        return {"id": job.id, "name": job.name, "samples": job.samples}

    def run(self, job: Job, rt: ServiceRuntime, announce) -> None:
        """One job on the main thread: train, write, announce."""
        def progress(e: Epoch) -> None:
            job.epoch, job.train_mse, job.test_mse = e.epoch, e.train_mse, e.test_mse

        with self._lock:
            self.current, job.state = job, "running"
        rt.log.info("job %s: %s on %d samples, %d epochs", job.id, job.name, job.samples, job.config.epochs)
        try:
            source = self.reference(job, rt)
            result = train(job.data, job.config, on_epoch=progress, should_stop=lambda: not rt.running)
            path = self.out / f"{job.name}.pt"
            command = f"{self.key} request {json.dumps(job.request, sort_keys=True)}"
            card, judge = carry(source, result, job.data, job.config,
                                model_card(result, job.data, job.config, job.name, command))
            job.sha256 = save_model(path, result.net, card, result.novelty_reference, (), judge)
            job.model_path, job.metrics = str(path), {**result.metrics, "wall_s": result.wall_s,
                                                       "samples": job.samples, "epochs": job.config.epochs}
            announce.put({"model": job.name, "path": job.model_path, "sha256": job.sha256,
                          "metrics": job.metrics})
            job.state = "done"
            rt.log.info("job %s: wrote %s (test mse %.5f), announced on %s", job.id, path,
                        result.metrics["test_mse"], keys.MODEL)
        except Cancelled as exc:
            job.state, job.error = "cancelled", str(exc)
        except Exception as exc:   # one job's failure (disk full, ...) is reported, not fatal
            job.state, job.error = "failed", f"{type(exc).__name__}: {exc}"
            rt.log.warning("job %s failed: %s", job.id, job.error)
        finally:
            with self._lock:
                self.current = None
            job.data = None


    def reference(self, job: Job, rt: ServiceRuntime):
        """The reference network the job's model carries (read for each job: a file replaced
        between jobs is the one used), or None (--no-reference, or the shipped model's cannot
        be used: logged). A --reference-from that cannot be used fails the job (ValueError)."""
        if self.reference_from is None:
            return None
        source, why = reference_source(self.reference_from, NetConfig(), job.data.prep, self.explicit_reference)
        if why:
            rt.log.warning("job %s: %s", job.id, why)
        return source


def parse_args(argv=None) -> tuple[TrainerConfig, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(TrainerConfig, prog="python -m services.trainer", description=__doc__)
    add_bus_args(parser)
    return options.parse(TrainerConfig, parser, argv)


def main(argv=None) -> None:
    config, args = parse_args(argv)
    keep_freed_memory()   # each batch reuses the last one's heap (common/process.py)
    if config.reference_from is not None and not Path(config.reference_from).is_file():
        raise SystemExit(f"error: --reference-from {config.reference_from}: no such file")
    trainer = Trainer(config, args.robot)
    if not trainer.cache.is_relative_to(trainer.out):
        raise SystemExit(f"error: --cache {config.cache}: the trainer writes only under --out {config.out}; "
                         f"put the cache inside it (default {config.out}/cache)")
    try:
        trainer.out.mkdir(parents=True, exist_ok=True)   # before Zenoh: a bad --out is a plain error
    except OSError as exc:
        raise SystemExit(f"error: --out {config.out}: {exc.strerror}") from None
    with open_session(args) as session, \
            ServiceRuntime(NODE, args.robot, session, trainer.status_extra) as rt:
        announce = rt.publisher("model")
        rt.serve("train", trainer.submit)
        rt.set_ready()
        while rt.running:
            try:
                job = trainer.pending.get(timeout=0.1)
            except queue.Empty:
                continue
            trainer.run(job, rt, announce)
