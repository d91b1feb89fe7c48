"""A collected run as a ROS 2 bag a robot would have recorded, and the lag window measured on it.

    robot_bag(RUN.mcap, OUT_DIR, storage="mcap" | "sqlite3", transport=0.003 | 0.04, seed=0) -> BagTruth

What a TurtleBot3 and its operator give `ros2 bag record /scan /cmd_vel /odom`, made from a
lockstep run whose true pairing is known (the expert answered scan N with the command of
seq N):
- every stamp is wall-clock time (the run's sim time after EPOCH), as a robot stamps;
- the LDS driver's scan at 5 Hz, with 0.0 where it got no return (+inf in the contract);
- the operator answers scan N after the scan's transport and the expert's own reaction as
  the recording measured it (its receipt minus the scan's);
- a teleop node republishes the newest command at 10 Hz from a random phase, as a bare
  Twist, so nothing but time pairs a command with its scan;
- every message reaches the recorder `transport` seconds (+-50 %) after it was sent.

`python tests/robot_bag.py RUN.mcap` measures the pairing's error (the share of labelled
scans whose label is not the true command) over a sweep of the lag window, on bags with 3 ms
and 40 ms of transport and several teleop phases: how navpolicy.dataset's default was chosen.
"""
from __future__ import annotations

import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

from common.messages import scan_ranges
from common.recording import decode, read_messages
from common.rosbag import LASER_SCAN, ODOMETRY, TWIST, TYPESTORE, read_robot_log
from common.scan_pairing import LagWindow, label_scans
from wary.export_rosbag2 import laser_scan, odometry, twist_of

EPOCH = 1_766_224_800.0      # 2025-12-20 10:00 UTC
TELEOP_HZ = 10.0
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}


def _run(recording: Path) -> tuple[dict, dict, list]:
    """scans and expert commands by seq, with receipt times; odometry in order."""
    scans, expert, odom = {}, {}, []
    for rec in read_messages(recording, keys=["nav/*/scan", "nav/*/expert", "nav/*/odom"]):
        msg, topic = decode(rec.key, rec.data), rec.key.rsplit("/", 1)[-1]
        if topic == "scan":
            scans[msg["seq"]] = (msg, rec.log_time * 1e-9)
        elif topic == "expert":
            expert[msg["seq"]] = (msg, rec.log_time * 1e-9)
        else:
            odom.append(msg)
    return scans, expert, odom


@dataclass(frozen=True)
class BagTruth:
    """What the bag's writer knows and its reader must find out. Scans by header stamp (ns)."""
    commands: dict[int, tuple[float, float]]   # the (v, w) the expert answered each scan with
    scan_received: dict[int, float]            # s on the bag's clock
    cmd_received: np.ndarray                   # (n,) s on the bag's clock, in order
    cmd_vw: np.ndarray                         # (n, 2) each /cmd_vel's (v, w)

    def in_force(self, stamp: int, after: float) -> tuple[float, float] | None:
        """The command the recorder had last received `after` s past the scan's receipt."""
        newest = int(np.searchsorted(self.cmd_received, self.scan_received[stamp] + after, side="right")) - 1
        return tuple(self.cmd_vw[newest]) if newest >= 0 else None


def robot_bag(recording: Path, out: Path, storage: str = "mcap", transport: float = 0.003,
              seed: int = 0) -> BagTruth:
    """Write the bag (see the module docstring) and say what is true of it."""
    rng = np.random.default_rng(seed)
    scans, expert, odom = _run(recording)
    delay = lambda: transport * rng.uniform(0.5, 1.5)  # noqa: E731
    messages, issued, truth, scan_received = [], [], {}, {}
    for seq, (scan, received) in sorted(scans.items()):
        t = EPOCH + scan["stamp"]
        ranges = scan_ranges(scan).copy()
        ranges[np.isposinf(ranges)] = 0.0                 # as the LDS driver writes no return
        msg = laser_scan({**scan, "stamp": t}, ranges)
        stamp = int(round(t * 1e9))
        scan_received[stamp] = t + delay()
        messages.append((scan_received[stamp], "/scan", LASER_SCAN, msg))
        if seq in expert:
            command, answered = expert[seq]
            reaction = float(np.clip(answered - received, 0.0, 0.05))
            issued.append((t + delay() + reaction, command["v"], command["w"]))
            truth[stamp] = (command["v"], command["w"])
    for o in odom:
        t = EPOCH + o["stamp"]
        messages.append((t + delay(), "/odom", ODOMETRY, odometry({**o, "stamp": t})))
    issued.sort()
    times = np.array([i[0] for i in issued])
    tick = times[0] + rng.uniform(0, 1 / TELEOP_HZ)
    while tick < times[-1] + 1 / TELEOP_HZ:
        newest = issued[int(np.searchsorted(times, tick, side="right")) - 1]
        messages.append((tick + delay(), "/cmd_vel", TWIST, twist_of(newest[1], newest[2])))
        tick += 1 / TELEOP_HZ
    messages.sort(key=lambda m: m[0])                    # a recorder writes in receipt order
    writer = Writer(out, version=8, storage_plugin=STORAGES[storage])
    writer.open()
    connections = {}
    for received, topic, ros_type, msg in messages:
        if topic not in connections:
            connections[topic] = writer.add_connection(topic, ros_type, typestore=TYPESTORE)
        writer.write(connections[topic], int(round(received * 1e9)), TYPESTORE.serialize_cdr(msg, ros_type))
    writer.close()
    cmd = sorted((m[0], m[3].linear.x, m[3].angular.z) for m in messages if m[1] == "/cmd_vel")
    return BagTruth(truth, scan_received, np.array([c[0] for c in cmd]), np.array([c[1:] for c in cmd]))


def pairing_error(log, truth: BagTruth, lag: LagWindow) -> tuple[float, int]:
    """The share of labelled scans of a bag's RobotLog whose label is not their true command
    (1 when none is labelled), and how many were labelled."""
    labels = label_scans(log.scan_t, log.cmd_t, log.cmd_v, log.cmd_w, lag, idle_after=1.0)
    ok = labels.command >= 0
    if not ok.any():
        return 1.0, 0
    true = np.array([truth.commands[int(round(s * 1e9))] for s in log.scan_stamp[ok]])
    got = np.stack([log.cmd_v[labels.command[ok]], log.cmd_w[labels.command[ok]]], 1)
    return float(np.mean(np.any(got != true, axis=1))), int(ok.sum())


def main(recording: str) -> None:
    latest = np.round(np.arange(0.10, 0.26, 0.01), 2)
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        for transport in (0.003, 0.04):
            for seed in range(5):
                bag = Path(tmp) / f"bag-{transport}-{seed}"
                truth = robot_bag(Path(recording), bag, transport=transport, seed=seed)
                log = read_robot_log(bag)
                for hi in latest:
                    error, labelled = pairing_error(log, truth, LagWindow(0.0, float(hi)))
                    rows.setdefault(float(hi), []).append((transport, error, labelled, len(truth.commands)))
    print("lag window   worst error  mean error  (3 ms, 40 ms transport; 5 teleop phases each)  labelled")
    for hi, results in rows.items():
        errors = [r[1] for r in results]
        print(f"0,{hi:<9g}  {max(errors):10.4f}  {np.mean(errors):10.4f}  "
              f"{' '.join(f'{r[1]:.3f}' for r in results)}  {min(r[2] / r[3] for r in results):.3f}")


if __name__ == "__main__":
    main(sys.argv[1])
