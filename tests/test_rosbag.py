"""ROS 2 bags in: real bags written by rosbags (MCAP and sqlite3) from a collected run, as a
robot records them (tests/robot_bag.py), read back through common.rosbag into training
data, a replay, and a model that drives a stand-in robot through the bridge (docs/ros2.md's
walkthrough); and bad bags, each refused or cut in one line."""
from __future__ import annotations

import math

import numpy as np
import pytest
from robot_bag import EPOCH, robot_bag
from rosbags.rosbag2 import StoragePlugin, Writer

from common.recording import decode
from common.rosbag import LASER_SCAN, TWIST, TYPESTORE, is_bag
from navpolicy.dataset import extract
from wary import cli
from wary.export_rosbag2 import laser_scan, twist_of

# One worker runs the whole module (pytest-xdist, --dist loadgroup):
# its bag is written once, by the module's fixture.
pytestmark = pytest.mark.xdist_group("rosbag")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("collect")
    assert cli.main(["collect", "--world", "turtlebot3_world", "--duration", "12", "--seed", "3",
                     "--out", str(out)]) == 0
    return out / "run-00" / "run.mcap"


def _bag_commands(bag) -> tuple[int, int]:
    """(commands on /cmd_vel, those equal to the one before) as rosbags reads the bag. The
    collected run's expert may leave a scan unlabelled on a busy machine, and then the bag's
    teleop republishes a command fewer."""
    from rosbags.rosbag2 import Reader
    with Reader(bag) as reader:
        twists = [TYPESTORE.deserialize_cdr(bytes(data), TWIST) for c, _, data in reader.messages()
                  if c.topic == "/cmd_vel"]
    vw = [(t.linear.x, t.angular.z) for t in twists]
    return len(vw), sum(a == b for a, b in zip(vw, vw[1:]))


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
@pytest.mark.parametrize("transport", [0.003, 0.04])
def test_a_robots_bag_of_a_collected_run_gives_the_recordings_own_samples(run, tmp_path, storage, transport):
    bag = tmp_path / "bag"
    truth = robot_bag(run, bag, storage=storage, transport=transport, seed=1)
    assert is_bag(bag) and len(truth.commands) == 61
    own, from_bag = extract(run, cache=None), extract(bag, cache=None)
    assert len(from_bag) == 61 and len(own) >= 55 and from_bag.seq.tolist() == list(range(61))
    assert np.array_equal(from_bag.x[own.seq], own.x)
    assert from_bag.report.kept == 61 and from_bag.report.dropped == {}
    assert "61 scans on /scan" in from_bag.report.notes[0] and "odometry" in from_bag.report.notes[0]
    # Every scan whose answer was the command in force on the recorder's clock at the lag
    # window's end (docs/ros2.md: 0 to 0.19 s after the scan's receipt) is paired with it, at
    # 5 Hz scans against 10 Hz repeats and wall-clock stamps: the seq-paired recording's own
    # label. With 3 ms of transport that is every scan the expert answered; with 40 ms (+-50 %),
    # an answer the expert gave late on a busy machine can still be on its way, and a robot's
    # bag then holds the command before it (one of 5 teleop phases measured at 0.19 s lost
    # none in 986 scans: docs/ros2.md's table). (A scan the expert did not answer at all has no
    # label in the recording; in the bag it has the command still in force, as on a robot.)
    stamps = sorted(truth.commands)
    in_time = [seq for seq in own.seq if truth.in_force(stamps[seq], 0.19) == truth.commands[stamps[seq]]]
    if transport < 0.01:
        assert len(in_time) == len(own)
    assert len(in_time) >= 50
    rows = np.searchsorted(own.seq, in_time)
    assert np.array_equal(from_bag.y[in_time], own.y[rows])
    late = sorted(set(range(61)) - set(in_time))
    in_force = np.array([truth.in_force(stamps[seq], 0.19) for seq in late], np.float32).reshape(-1, 2)
    assert np.array_equal(from_bag.y[late], in_force)


def test_the_walkthrough_train_from_a_bag_then_drive_back_through_the_bridge(run, tmp_path, capsys):
    """docs/ros2.md's walkthrough with a stand-in robot: the bag trains a model (`wary train
    BAG` prints what it kept), then a peer plays the bag's own LaserScan and Odometry CDR onto
    rmw_zenoh's keys as the robot's drivers would, and `wary up --ros2 --model` answers it
    with Twists from that model."""
    import json
    import signal
    import subprocess
    import sys
    import threading
    import time

    import zenoh
    from conftest import ROOT
    from mcap.reader import make_reader
    from ros2_peer import RobotPeer
    from rosbags.rosbag2 import Reader

    bag = tmp_path / "bag"
    robot_bag(run, bag, storage="sqlite3", transport=0.04)
    model = tmp_path / "tb3.pt"
    assert cli.main(["train", str(bag / "bag.db3"), "--out", str(model), "--epochs", "1",
                     "--cache", str(tmp_path / "cache")]) == 0
    out = capsys.readouterr().out
    commands, repeats = _bag_commands(bag)
    assert commands >= 119 and f"61 scans on /scan, {commands} commands on /cmd_vel ({repeats} repeats)" in out
    assert "61 of 61 scans kept; dropped: none" in out

    endpoint = f"unixsock-stream/{tmp_path}/rmw_zenohd.sock"    # a stand-in for rmw_zenohd
    conf = zenoh.Config()
    conf.insert_json5("mode", '"router"')
    conf.insert_json5("listen/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    router = zenoh.open(conf)
    peer = RobotPeer(endpoint)
    proc = subprocess.Popen([sys.executable, "-m", "wary.cli", "up", "--ros2", "--connect", endpoint,
                             "--duration", "0", "--skip", "expert,trainer", "--robot", "walk",
                             "--model", str(model), "--out", str(tmp_path / "runs")],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True).start()
    twists = []
    try:
        assert peer.bridge_tokens(timeout=90), "".join(lines)
        with Reader(bag) as reader:
            for connection, _, data in reader.messages():
                if connection.topic == "/odom":
                    peer.put_odom(bytes(data))
                elif connection.topic == "/scan":
                    peer.put_scan(bytes(data))
                    twists += peer.take_commands(1, timeout=1.0)
                if len(twists) >= 10:
                    break
        time.sleep(0.5)
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=60)
        peer.close()
        router.close()
    assert proc.returncode == 130 and len(twists) >= 10, "".join(lines[-40:])   # Ctrl-C (docs/cli.md)
    for payload, _ in twists:
        twist = TYPESTORE.deserialize_cdr(payload, TWIST)
        assert abs(twist.linear.x) <= 0.22 and abs(twist.angular.z) <= 2.84
    [run_dir] = list((tmp_path / "runs").iterdir())
    with open(run_dir / "run.mcap", "rb") as f:     # the policy that answered is the bag's model
        policies = [decode("nav/walk/policy", m.data) for _, _, m in make_reader(f).iter_messages(topics=["nav/walk/policy"])]
    assert len(policies) >= 10 and {p["model"] for p in policies} == {"tb3"}


def write_bag(path, messages, storage=StoragePlugin.MCAP):
    """messages: (topic, ros type, time s, rosbags message)."""
    writer = Writer(path, version=8, storage_plugin=storage)
    writer.open()
    connections = {}
    for topic, ros_type, t, msg in messages:
        if topic not in connections:
            connections[topic] = writer.add_connection(topic, ros_type, typestore=TYPESTORE)
        writer.write(connections[topic], int(t * 1e9), TYPESTORE.serialize_cdr(msg, ros_type))
    writer.close()
    return path


def scan_at(t, stamp=None):
    return laser_scan({"stamp": t if stamp is None else stamp, "angle_min": 0.0,
                       "angle_increment": 2 * math.pi / 360, "range_min": 0.12, "range_max": 3.5},
                      np.full(360, 1.5, np.float32))


def drive(seconds, scan_topic="/scan", cmd_topic="/cmd_vel", scan_type=LASER_SCAN, step=None):
    """5 Hz scans answered 0.05 s later by 10 Hz commands; `step` shifts the bag's clock (s)
    from the middle on while the scans' own stamps go on."""
    out = []
    for k in range(int(seconds * 5)):
        shift = step if step is not None and k >= seconds * 5 // 2 else 0.0
        t = EPOCH + 0.2 * k
        scan = scan_at(t) if scan_type == LASER_SCAN else twist_of(0.1, 0.0)
        out.append((scan_topic, scan_type, t + shift + 0.003, scan))
        for half in (0.05, 0.15):
            out.append((cmd_topic, TWIST, t + shift + half, twist_of(0.1, 0.2 * (k % 3))))
    return out


def train_error(bag, tmp_path, capsys, *extra) -> tuple[int, list[str], str]:
    code = cli.main(["train", str(bag), "--out", str(tmp_path / "m.pt"), "--epochs", "1", "--cache",
                     str(tmp_path / "cache"), *extra])
    captured = capsys.readouterr()   # (the epochs' progress goes to stderr too)
    return code, [line for line in captured.err.strip().splitlines() if not line.startswith("epoch ")], captured.out


@pytest.mark.parametrize("messages, extra, message", [
    ([m for m in drive(2) if m[0] != "/scan"], (), "no scan topic (sensor_msgs/msg/LaserScan); topics: /cmd_vel (geometry_msgs/msg/Twist)"),
    ([m for m in drive(2) if m[0] != "/cmd_vel"], (), "no command topic (geometry_msgs/msg/Twist or "
                                                      "geometry_msgs/msg/TwistStamped); topics: /scan (sensor_msgs/msg/LaserScan)"),
    (drive(2, scan_type=TWIST), (), "/scan is geometry_msgs/msg/Twist, not sensor_msgs/msg/LaserScan"),
    (drive(2, "/front/scan") + [(t, ty, s + 0.01, m) for t, ty, s, m in drive(2, "/rear/scan", "/teleop")], (),
     "several scan topics (/front/scan, /rear/scan): name one with --scan-topic"),
    (drive(2), ("--cmd-topic", "/teleop"), "no topic /teleop (--cmd-topic); topics: "
                                           "/cmd_vel (geometry_msgs/msg/Twist), /scan (sensor_msgs/msg/LaserScan)"),
    (drive(2), ("--scan-topic", "/cmd_vel"), "/cmd_vel is geometry_msgs/msg/Twist, not sensor_msgs/msg/LaserScan"),
])
def test_a_bag_without_what_training_needs_is_refused_in_one_line(tmp_path, capsys, messages, extra, message):
    bag = write_bag(tmp_path / "bag", messages)
    code, err, _ = train_error(bag, tmp_path, capsys, *extra)
    assert code == 2 and len(err) == 1 and err[0] == f"wary train: error: {bag}: {message}"


def test_an_empty_bag_is_refused_in_one_line(tmp_path, capsys):
    empty = tmp_path / "empty.db3"
    empty.write_bytes(b"")
    code, err, _ = train_error(empty, tmp_path, capsys)
    assert code == 2 and err == [f"wary train: error: {empty}: empty file"]
    bag = write_bag(tmp_path / "none", [], StoragePlugin.SQLITE3)
    code, err, _ = train_error(bag, tmp_path, capsys)
    assert code == 2 and err == [f"wary train: error: {bag}: no messages"]


def test_a_truncated_bag_is_read_up_to_the_cut_and_says_so(tmp_path):
    bag = write_bag(tmp_path / "bag", drive(200))             # rosbags closes a chunk at 1 MiB: 1000
    storage = bag / "bag.mcap"                                # scans make one and a half
    data = storage.read_bytes()
    storage.write_bytes(data[: len(data) * 2 // 3])          # the recorder killed: no footer
    report = extract(bag, cache=None).report
    assert any("truncated (its recorder did not finish the file); read the" in n for n in report.notes)
    assert 500 < report.kept < 1000 and report.dropped == {}  # the first chunk's scans
    (bag / "metadata.yaml").unlink()                          # and the folder as a killed recorder leaves it
    again = extract(bag, cache=None).report
    assert any("cannot be read whole (no metadata.yaml" in n for n in again.notes) and again.kept == report.kept


def test_a_clock_step_is_said_and_the_scans_around_it_dropped(tmp_path):
    bag = write_bag(tmp_path / "bag", sorted(drive(20, step=-1.0), key=lambda m: m[2]))
    report = extract(bag, cache=None).report
    assert any("clock jump at" in n and "part by -1.000 s" in n for n in report.notes)
    # 100 scans; the bag's clock went back 1 s at scan 50, so 1 s of scans from after the
    # step lie among those before it: those 5 and the 5 they interleave with, and the lag
    # window after, are dropped.
    assert report.scans == 100 and 10 <= report.dropped["clock jump"] <= 12
    assert report.kept == 100 - report.dropped["clock jump"]


def test_idle_stretches_are_dropped_and_counted(tmp_path):
    parked = [(topic, ty, t, twist_of(0.0, 0.0) if topic == "/cmd_vel" and t > EPOCH + 4 else m)
              for topic, ty, t, m in drive(10)]
    report = extract(write_bag(tmp_path / "bag", parked), cache=None).report
    # Scans from 4 s on are answered by zero commands: 6 s of them, the robot parked, not a stop.
    assert report.dropped == {"idle (zero command)": 30} and report.kept == 20


def test_a_run_exported_as_a_bag_trains_on_the_same_samples(run, tmp_path):
    assert cli.main(["export", str(run), "--rosbag2", str(tmp_path / "bag")]) == 0
    own, from_bag = extract(run, cache=None), extract(tmp_path / "bag", cache=None)
    # The expert's commands on /expert/cmd_vel (the only Twist topic), stamped as their scans.
    assert "commands on /expert/cmd_vel (0 repeats)" in from_bag.report.notes[0]
    assert np.array_equal(from_bag.x[own.seq], own.x) and np.array_equal(from_bag.y[own.seq], own.y)


def test_a_jazzy_teleops_twist_stamped_and_an_lds02s_230_beams_are_read(tmp_path):
    stamped = TYPESTORE.types["geometry_msgs/msg/TwistStamped"]
    messages = []
    for k in range(25):
        t = EPOCH + 0.2 * k
        scan = laser_scan({"stamp": t, "angle_min": 0.0, "angle_increment": 2 * math.pi / 230,
                           "range_min": 0.16, "range_max": 8.0}, np.arange(230, dtype=np.float32) * 0.01)
        twist = stamped(header=scan.header, twist=twist_of(0.05, -0.1 * (k % 2)))
        messages += [("/scan", LASER_SCAN, t + 0.003, scan),
                     ("/cmd_vel", "geometry_msgs/msg/TwistStamped", t + 0.08, twist)]
    data = extract(write_bag(tmp_path / "bag", messages, StoragePlugin.SQLITE3), cache=None)
    assert len(data) == 25 and np.array_equal(data.y[:2], np.array([[0.05, 0.0], [0.05, -0.1]], np.float32))
    # Beam 1 (1 degree) takes LDS-02 beam 1 (0.01 m): below range_min, so no reading: 3.5 m.
    # Beam 100 takes beam 64 (0.64 m): 0.64 / 3.5 as the network's input.
    assert data.x[0, 1] == 1.0 and data.x[0, 100] == np.float32(np.float32(0.64) * np.float32(1 / 3.5))


def test_a_bag_replays_as_the_contracts_messages(run, tmp_path, capsys):
    from common.recording import read_messages
    from common.rosbag import read_contract

    bag = tmp_path / "bag"
    robot_bag(run, bag, storage="sqlite3", transport=0.04)
    records = read_contract(bag)
    by_topic = {}
    for rec in records:
        by_topic.setdefault(rec.key, []).append(decode(rec.key, rec.data))
    commands, _ = _bag_commands(bag)
    assert {k: len(v) for k, v in by_topic.items()} == {"nav/tb3/scan": 61, "nav/tb3/odom": 61, "nav/tb3/expert": commands}
    recorded = [decode(r.key, r.data) for r in read_messages(run, keys="nav/*/scan")]
    for mine, theirs in zip(by_topic["nav/tb3/scan"], recorded):
        a, b = np.frombuffer(mine["ranges"], "<f4"), np.frombuffer(theirs["ranges"], "<f4")
        # The robot's LDS wrote 0.0 for no return (the contract's +inf): no valid reading, NaN.
        assert np.array_equal(a[np.isfinite(b)], b[np.isfinite(b)]) and np.isnan(a[~np.isfinite(b)]).all()
    odom = [decode(r.key, r.data) for r in read_messages(run, keys="nav/*/odom")]
    assert [(o["x"], o["y"]) for o in by_topic["nav/tb3/odom"]] == [(o["x"], o["y"]) for o in odom]
    assert all(o["clearance_known"] is False for o in by_topic["nav/tb3/odom"])
    assert cli.main(["replay", str(bag), "--save", str(tmp_path / "bag.rrd")]) == 0
    assert f"{commands} expert, 61 odom, 61 scan" in capsys.readouterr().err and (tmp_path / "bag.rrd").stat().st_size > 0
