"""The policy service: one MC-dropout velocity command and its uncertainty per scan.

    python -m services.policy [--model PATH] [--samples T] [--deterministic] [--seed N] [--fleet]
                              [--threads N] [--uncertainty mc|novelty|combined|ensemble|reference]

u is the estimator's (navpolicy/uncertainty.py): by default `mc`, the contract's
u = hypot(sigma_v, sigma_w); the stack (compose.yaml) runs `--uncertainty combined`, the
estimator `wary calibrate` chose, which needs a model whose card has an uncertainty
section; `ensemble` needs a file of several members (`wary train --ensemble N`), whose mean
is then the command; `reference` (the learned error estimate, navpolicy/reference.py) needs a
file with a reference network (`wary reference`) and adds `reference_gap`.
Every message also carries `uncertainty` (the estimator), `novelty`
(distance to the training scans) and `sensor` (the scan's sensor score) when the model has a
reference, and, except under `ensemble`, `u_mc` (the MC-dropout spread) and `collapsed` (all
hidden units off, or MC u below the card's floor: u is then raised to the matrix's high
threshold).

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
import secrets
import threading
import time

import numpy as np
import torch

from common import keys, options
from common.bus import add_bus_args, open_session
from common.messages import MODEL, POLICY, SCAN, scan_ranges
from common.runtime import Input, Node, Output, RobotPublishers, Sample, ServiceRuntime, setup_logging
from navpolicy.ensemble import ensemble_forward_batch
from navpolicy.mc_dropout import mask_rng, mc_forward_batch, robot_stream
from navpolicy.modelfile import DEFAULT_MODEL, Model, ModelError, load_model
from navpolicy.network import deterministic_forward, summarize
from navpolicy.preprocess import preprocess
from navpolicy.reference import reference_gap
from navpolicy.uncertainty import collapsed_states, publish_u, raise_collapsed, scan_cells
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
                self.results.put((reason, load_model(path, sha256), sig))
            except ModelError as exc:
                self.results.put((reason, exc, None))


def estimator_for(requested: str, model: Model) -> str:
    """`requested`, checked against `model`: ModelError when the model lacks what the
    estimator needs."""
    if requested != "mc" and model.calibration is None:
        raise ModelError(f"model {model.name} ({model.path}) has no novelty reference, which --uncertainty "
                         f"{requested} needs: retrain it with this version (wary train), or use --uncertainty mc")
    if requested == "reference" and model.reference is None:
        raise ModelError(f"model {model.name} ({model.path}) holds no reference network, which --uncertainty "
                         f"reference needs: add one with `wary reference`, or use another --uncertainty")
    if requested == "ensemble" and not model.members:
        raise ModelError(f"model {model.name} ({model.path}) holds one network, --uncertainty ensemble needs "
                         f"several: train one with `wary train --ensemble 5`, or use another --uncertainty")
    return requested


class Policy:
    def __init__(self, config: PolicyConfig, model: Model, log):
        self.config, self.model, self.log = config, model, log
        self.estimator = estimator_for(config.uncertainty, model)
        self.robot_seeds = config.robot_seeds()
        self.collapsed = 0
        self.samples = 1 if config.deterministic else config.samples
        self.seed = config.seed if config.seed is not None else secrets.randbits(63)
        self.rng = mask_rng(self.seed)
        self.streams: dict[str, np.random.Generator] = {}   # --fleet: robot -> its own masks
        self.swaps = self.model_rejected = 0
        self.batches = self.largest_batch = self.superseded = 0
        self.outs: RobotPublishers | None = None   # each robot's nav/<robot>/policy publisher (main's)
        self.last_model_error: str | None = None
        self.loader = ModelLoader()
        self.watch_path, self.watch_sig = model.path, _signature(model.path)
        self.next_poll = time.monotonic() + POLL_S

    def status_extra(self) -> dict:
        m = self.model
        return {"model": m.name, "sha256": m.sha256, "model_path": m.path, "samples": self.samples,
                "uncertainty": self.estimator, "collapsed": self.collapsed,
                "deterministic": self.config.deterministic, "swaps": self.swaps,
                "model_rejected": self.model_rejected, "last_model_error": self.last_model_error,
                "fleet": self.config.fleet, "robots": len(self.outs.by_robot) if self.outs else 0, "batches": self.batches,
                "largest_batch": self.largest_batch, "superseded": self.superseded}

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
                try:
                    estimator = estimator_for(self.config.uncertainty, result)
                except ModelError as exc:
                    self.model_rejected += 1
                    self.last_model_error = str(exc)
                    self.log.warning("kept model %s, rejected new one (%s): %s", self.model.name, reason, exc)
                    continue
                old, self.model, self.estimator = self.model, result, estimator
                self.watch_path, self.watch_sig = result.path, sig
                self.swaps += 1
                self.log.info("model %s -> %s (%s, sha256 %s)", old.name, result.name, reason, result.sha256[:12])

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
        """(scan key, policy message) for each usable scan, all in one batched forward pass."""
        if not checked:
            return []
        net = self.model.net
        t0 = time.perf_counter()
        x = torch.from_numpy(preprocess(np.stack([r for _, (_, r) in checked]),
                                        [scan["range_min"] for _, (scan, _) in checked], net.prep))
        extra = [{}] * len(checked)
        if self.config.deterministic:
            results = [(float(v), float(w), 0.0, 0.0, None) for v, w in deterministic_forward(net, x).tolist()]
        elif self.estimator == "ensemble":
            results = summarize(ensemble_forward_batch(self.model.members, x))
            nan_share = [float(np.isnan(r).mean()) for _, (_, r) in checked]
            results, extra = self.uncertainty(x, nan_share, results)
        else:
            results = summarize(mc_forward_batch(net, x, self.samples, self.masks_for(checked)))
            nan_share = [float(np.isnan(r).mean()) for _, (_, r) in checked]
            results, extra = self.uncertainty(x, nan_share, results)
        infer_ms = (time.perf_counter() - t0) * 1e3
        self.batches += 1
        self.largest_batch = max(self.largest_batch, len(checked))
        answers = []
        for (key, (scan, _)), (v, w, sv, sw, u), more in zip(checked, results, extra):
            if not all(math.isfinite(a) for a in (v, w, sv, sw, 0.0 if u is None else u)):
                rt.reject(f"{key}: model {self.model.name} gave a non-finite output for seq {scan['seq']}")
                continue
            self.collapsed += more.get("collapsed", False)
            answers.append((key, {"seq": scan["seq"], "stamp": scan["stamp"], "v": v, "w": w, "sigma_v": sv,
                                  "sigma_w": sw, "u": u, "samples": self.samples, "model": self.model.name,
                                  "infer_ms": infer_ms, "batch": len(checked), **more}))
        return answers

    def masks_for(self, checked: list[tuple[str, tuple]]):
        """The mask generator(s) of a pass: the service's one stream, or under --fleet one per
        robot, so that a robot's commands and u are the same whichever robots share its
        batches, bit for bit: mask_rng(SEED) for a --robot-seed NAME=SEED (the stream a
        policy of its own with --seed SEED draws), else robot_stream(--seed, name)."""
        if not self.config.fleet:
            return self.rng
        robots = [keys.robot_of(key) for key, _ in checked]
        for robot in robots:
            if robot not in self.streams:
                seed = self.robot_seeds.get(robot)
                self.streams[robot] = robot_stream(self.seed, robot) if seed is None else mask_rng(seed)
        return [self.streams[robot] for robot in robots]

    def uncertainty(self, x: torch.Tensor, nan_share: list[float],
                    results: list[tuple]) -> tuple[list[tuple], list[dict]]:
        """results with u replaced by the estimator's (collapse raised), and each scan's
        extra fields: u_mc, novelty and sensor (with a calibrated model), collapsed, uncertainty."""
        model, cal = self.model, self.model.calibration
        spread = np.array([r[4] for r in results])
        # A collapse is MC dropout's failure (every pass shares one dead representation);
        # independently trained members share none, so an ensemble's spread is not checked.
        ensemble = self.estimator == "ensemble"
        collapsed = np.zeros(len(spread), bool) if ensemble else collapsed_states(model.net, x, spread, cal)
        novelty = sensor = None
        if cal is not None:
            novelty = model.novelty.distance(scan_cells(x.numpy(), cal.config.cell))
            sensor = cal.sensor_score(x.numpy(), nan_share)
        gap = None
        if self.estimator == "reference":
            gap = reference_gap(model.reference, x, np.array([r[:2] for r in results]))
        u = raise_collapsed(publish_u(self.estimator, spread, novelty, sensor, cal, gap, model.reference_scales),
                            collapsed)
        out = [(v, w, sv, sw, float(ui)) for (v, w, sv, sw, _), ui in zip(results, u)]
        extra = [{"uncertainty": self.estimator,
                  **({} if ensemble else {"u_mc": float(spread[i]), "collapsed": bool(collapsed[i])}),
                  **({"novelty": float(novelty[i]), "sensor": float(sensor[i])} if cal is not None else {}),
                  **({} if gap is None else {"reference_gap": float(gap[i])})}
                 for i in range(len(spread))]
        return out, extra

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
    try:
        model = load_model(config.model or str(DEFAULT_MODEL))   # before Zenoh opens: a bad file is a plain error
        policy = Policy(config, model, log)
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
