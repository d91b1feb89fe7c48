"""The policy service: one MC-dropout velocity command and its uncertainty per scan.

    python -m services.policy [--model PATH] [--samples T] [--deterministic] [--seed N] [--fleet]
                              [--threads N] [--uncertainty mc|novelty|combined|ensemble|reference]

u is the estimator's (navpolicy/uncertainty.py): by default `mc`, the contract's
u = hypot(sigma_v, sigma_w); the stack (compose.yaml) runs `--uncertainty reference` (the
estimator that ranks the policy's errors best, docs/uncertainty.md); `combined` needs a model
whose card has an uncertainty section; `ensemble` needs a file of several members (`wary train --ensemble N`), whose mean
is then the command; `reference` (the learned error estimate, navpolicy/reference.py) needs a
file with a reference network (`wary reference`) and adds `reference_gap`.
Every message also carries `uncertainty` (the estimator), `novelty`
(distance to the training scans) and `sensor` (the scan's sensor score) when the model has a
reference, and, except under `ensemble`, `u_mc` (the MC-dropout spread) and `collapsed` (all
hidden units off, or MC u below the card's floor: u is then raised to the matrix's high
threshold), and with a model whose card has a conformal calibration (`wary conformal`)
`band_v` and `band_w`, the half-widths of 90% intervals for v and w (navpolicy/conformal.py).

Every number is computed by navpolicy.inference.Predictor, the one inference path; this file
is its Zenoh shell: the scans' checks, the messages, the model swaps and the counters.

Subscribes nav/<r>/scan and nav/model, publishes nav/<r>/policy with the scan's seq and
stamp. With --fleet it serves every robot: it subscribes nav/*/scan, takes all the scans
waiting at once into one batched forward pass and answers each on its own robot's key; each
robot's dropout masks come from a stream of its own (--robot-seed NAME=SEED: those of a policy
of its own seeded SEED; else seeded by --seed and the robot's name), so a robot's answers are
the same bit for bit whichever robots share the policy. Models are swapped without a pause: a new one (announced on nav/model, or the
active model's file changing on disk) is loaded and checked on a background thread, and the
worker installs it between two scans.
"""
from __future__ import annotations

import argparse
import math
import os
import queue
import threading
import time

import numpy as np
import torch

from common import keys, options
from common.bus import add_bus_args, open_session
from common.messages import MODEL, POLICY, SCAN, scan_ranges
from common.process import keep_freed_memory
from common.runtime import Input, Node, Output, RobotPublishers, Sample, ServiceRuntime, setup_logging
from navpolicy.inference import Model, ModelError, Predictor, load
from services.policy.config import PolicyConfig

# A command computed from an old scan is worse than none: keep few scans. 8 still absorbs a
# burst (the contract checker sends 6 malformed payloads at once) at 1-2 ms each.
SCAN_CAPACITY = 8
# --fleet: one ring for all robots' scans. Only the newest scan of each robot is answered
# (an older one waiting beside it is superseded), so this bounds a burst, not staleness:
# 4,096 is 20 scans each for 200 robots.
FLEET_CAPACITY = 4096
POLL_S = 1.0          # how often the active model's file is checked for a change
# Beam geometry the network was trained on: beam 0 straight ahead, counter-clockwise, evenly
# over a full turn. A scan laid out otherwise would be silently misread, so it is rejected.
ANGLE_TOL = 1e-3      # relative, on the increment; absolute (rad) on angle_min

# --fleet reads fleet_scans in place of scan, and writes each robot's own policy key.
NODE = Node("policy",
            inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=SCAN_CAPACITY),
                    "fleet_scans": Input("nav/*/scan", SCAN, capacity=FLEET_CAPACITY),
                    "model": Input(keys.MODEL, MODEL, capacity=4)},
            outputs={"policy": Output("nav/{robot}/policy", POLICY)})


def parse_args(argv=None) -> tuple[PolicyConfig, argparse.Namespace]:
    """The service's config and the bus options."""
    parser = options.parser_for(PolicyConfig, prog="python -m services.policy", description=__doc__)
    add_bus_args(parser)
    return options.parse(PolicyConfig, parser, argv)


def _signature(path: str):
    """What changes when a file is rewritten; None when it cannot be read."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    return st.st_mtime_ns, st.st_size, st.st_ino


class ModelLoader:
    """Loads and checks models on its own thread, so a scan never waits for a disk read."""

    def __init__(self):
        self._requests: queue.Queue = queue.Queue()
        self.results: queue.Queue = queue.Queue()   # (reason, Model, signature) or (reason, ModelError, None)
        threading.Thread(target=self._run, name="model-loader", daemon=True).start()

    def request(self, path: str, sha256: str | None, reason: str) -> None:
        self._requests.put((path, sha256, reason))

    def _run(self) -> None:
        while True:
            path, sha256, reason = self._requests.get()
            sig = _signature(path)
            try:
                self.results.put((reason, load(path, sha256), sig))
            except ModelError as exc:
                self.results.put((reason, exc, None))


class Policy:
    """The service's state around its Predictor (navpolicy/inference.py, where every number
    is computed): the model swaps, the scans' checks, the messages and the counters."""

    def __init__(self, config: PolicyConfig, model: Model, log):
        self.config, self.log = config, log
        self.predictor = Predictor(model, config.uncertainty, config.samples, config.seed, config.deterministic,
                                   config.robot_seeds())
        self.collapsed = 0
        self.familiarity = None    # the last answered scan's (u reference), for `wary status`
        self.swaps = self.model_rejected = 0
        self.batches = self.largest_batch = self.superseded = 0
        self.outs: RobotPublishers | None = None   # each robot's nav/<robot>/policy publisher (main's)
        self.last_model_error: str | None = None
        self.loader = ModelLoader()
        self.watch_path, self.watch_sig = model.path, _signature(model.path)
        self.next_poll = time.monotonic() + POLL_S
        self.say_bands()

    @property
    def model(self) -> Model:
        return self.predictor.model

    @property
    def estimator(self) -> str:
        return self.predictor.estimator

    @property
    def samples(self) -> int:
        return self.predictor.samples

    def say_bands(self) -> None:
        """One line when the model gives no bands (u is served all the same)."""
        if self.predictor.band_problem is not None and self.log is not None:
            self.log.warning("%s", self.predictor.band_problem)

    def status_extra(self) -> dict:
        m = self.model
        return {"model": m.name, "sha256": m.sha256, "model_path": m.path, "samples": self.samples,
                "uncertainty": self.estimator, "collapsed": self.collapsed, "familiarity": self.familiarity,
                "deterministic": self.config.deterministic, "swaps": self.swaps,
                "model_rejected": self.model_rejected, "last_model_error": self.last_model_error,
                "fleet": self.config.fleet, "robots": len(self.outs.by_robot) if self.outs else 0, "batches": self.batches,
                "largest_batch": self.largest_batch, "superseded": self.superseded,
                "bands": self.predictor.bands is not None, "bands_problem": self.predictor.band_problem}

    # -- model swaps (worker thread, between scans) --------------------------------------
    def maintain(self) -> None:
        now = time.monotonic()
        if now >= self.next_poll:
            self.next_poll = now + POLL_S
            sig = _signature(self.watch_path)
            if sig is not None and sig != self.watch_sig:
                self.watch_sig = sig
                self.loader.request(self.watch_path, None, "file changed")
        while True:
            try:
                reason, result, sig = self.loader.results.get_nowait()
            except queue.Empty:
                return
            if isinstance(result, ModelError):
                self.model_rejected += 1
                self.last_model_error = str(result)
                self.log.warning("kept model %s, rejected new one (%s): %s", self.model.name, reason, result)
            elif result.sha256 != self.model.sha256:
                old = self.model
                try:
                    self.predictor.swap(result)
                except ModelError as exc:
                    self.model_rejected += 1
                    self.last_model_error = str(exc)
                    self.log.warning("kept model %s, rejected new one (%s): %s", self.model.name, reason, exc)
                    continue
                self.watch_path, self.watch_sig = result.path, sig
                self.swaps += 1
                self.log.info("model %s -> %s (%s, sha256 %s)", old.name, result.name, reason, result.sha256[:12])
                self.say_bands()

    def on_announcement(self, msg: dict) -> None:
        if msg["sha256"].lower() != self.model.sha256:
            self.loader.request(msg["path"], msg["sha256"], f"announced {msg['model']}")

    # -- scans -------------------------------------------------------------------------
    def _check(self, scan: dict, key: str, rt: ServiceRuntime):
        """(scan, ranges) for a scan the model can take, or None after rejecting it."""
        beams = self.model.net.config.beams
        ranges = scan_ranges(scan)
        if len(ranges) != beams:
            rt.reject(f"{key}: {len(ranges)} beams, model {self.model.name} takes {beams}")
            return None
        if (abs(scan["angle_increment"] * beams - 2 * math.pi) > ANGLE_TOL * 2 * math.pi
                or abs(math.remainder(scan["angle_min"], 2 * math.pi)) > ANGLE_TOL):
            rt.reject(f"{key}: beams from {scan['angle_min']} rad every {scan['angle_increment']} rad; "
                      f"model {self.model.name} takes beam 0 ahead, counter-clockwise over a full turn")
            return None
        return scan, ranges

    def usable(self, samples: list[Sample], rt: ServiceRuntime) -> list[tuple[str, tuple]]:
        """(scan key, (scan, ranges)) for each sample the model can take; the others rejected."""
        return [(s.key, c) for s in samples if (c := self._check(s.msg, s.key, rt)) is not None]

    def answer(self, checked: list[tuple[str, tuple]], rt: ServiceRuntime) -> list[tuple[str, dict]]:
        """(scan key, policy message) for each usable scan, all in one batched pass. Under
        --fleet each robot's masks come from its own stream (Predictor.masks): mask_rng(SEED)
        for a --robot-seed NAME=SEED, else robot_stream(--seed, name), so a robot's commands
        and u are the same whichever robots share its batches, bit for bit."""
        if not checked:
            return []
        t0 = time.perf_counter()
        robots = [keys.robot_of(key) for key, _ in checked] if self.config.fleet else None
        p = self.predictor.predict(np.stack([r for _, (_, r) in checked]),
                                   [scan["range_min"] for _, (scan, _) in checked], robots)
        infer_ms = (time.perf_counter() - t0) * 1e3
        self.batches += 1
        self.largest_batch = max(self.largest_batch, len(checked))
        answers = []
        for i, ((key, (scan, _)), (v, w, sv, sw, u)) in enumerate(zip(checked, p.rows())):
            if not all(math.isfinite(a) for a in (v, w, sv, sw, 0.0 if u is None else u)):
                rt.reject(f"{key}: model {self.model.name} gave a non-finite output for seq {scan['seq']}")
                continue
            more = {} if p.u is None else {"uncertainty": self.estimator, **p.fields(i)}
            self.collapsed += more.get("collapsed", False)
            self.familiarity = more.get("familiarity", self.familiarity)
            answers.append((key, {"seq": scan["seq"], "stamp": scan["stamp"], "v": v, "w": w, "sigma_v": sv,
                                  "sigma_w": sw, "u": u, "samples": self.samples, "model": self.model.name,
                                  "infer_ms": infer_ms, "batch": len(checked), **more}))
        return answers

    def newest_per_robot(self, checked: list[tuple[str, tuple]]) -> list[tuple[str, tuple]]:
        """--fleet: of the usable scans taken at once, each robot's newest; the older ones are
        counted as superseded, since a command from an old scan is worse than none. Usable
        first: a malformed payload must not supersede the good scan beside it."""
        newest: dict[str, tuple] = {}
        for key, scan in checked:
            if key in newest:
                self.superseded += 1
            newest[key] = scan
        return list(newest.items())

    def publish(self, key: str, msg: dict, rt: ServiceRuntime) -> None:
        """The answer to the scan that came on `key`, on that robot's policy key."""
        rt.last_seq = msg["seq"]   # before the put: a status query never lags the answer
        self.outs.for_key(key).put(msg)


def main(argv=None) -> None:
    config, args = parse_args(argv)
    log = setup_logging("policy")
    torch.set_num_threads(config.threads)
    keep_freed_memory()   # each pass reuses the last one's heap instead of faulting in new pages
    try:
        model = load(config.model)   # before Zenoh opens: a bad file is a plain error
        policy = Policy(config, model, log)
        policy.predictor.warm_up()
    except ModelError as exc:
        raise SystemExit(f"error: {exc}") from None
    log.info("model %s (%s, sha256 %s), %s", model.name, model.path, model.sha256[:12],
             "deterministic" if config.deterministic else f"MC dropout T={policy.samples}, u {policy.estimator}")
    with open_session(args) as session, \
            ServiceRuntime(NODE.only("fleet_scans" if config.fleet else "scan", "model"),
                           args.robot, session, policy.status_extra) as rt:
        policy.outs = RobotPublishers(rt, "policy")
        if not config.fleet:
            policy.outs.for_robot(args.robot)   # declared before the token, as every output
        rt.set_ready()
        for sample in rt.samples(timeout=POLL_S):
            policy.maintain()
            if sample is None:
                continue
            if sample.input == "model":
                policy.on_announcement(sample.msg)
                continue
            batch = [sample]
            while config.fleet and (more := rt.next_sample(0, after_stop=True)) is not None:
                if more.input == "model":
                    policy.on_announcement(more.msg)
                else:
                    batch.append(more)
            checked = policy.usable([s for s in batch if rt.admit(s.key) is not None], rt)
            if config.fleet:
                checked = policy.newest_per_robot(checked)
            for key, msg in policy.answer(checked, rt):
                policy.publish(key, msg, rt)
