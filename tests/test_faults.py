"""Faults injected into a running stack: real processes over real Zenoh, wall clock, MuJoCo.

One stack for the module (starting torch and MuJoCo costs seconds on this machine): a
router process (the launcher's own rendezvous, `wary.stack.open_rendezvous`) that every
service and the test connect to, policy, safety, arbiter, expert, recorder and a sim
paced by the wall clock in turtlebot3_world. Each test injects one fault, asserts what the
stack does, then repairs it by starting the killed service again and waits until the robot
drives, so the next test starts from a healthy stack. Only behaviour is asserted (stops
appear, the robot halts, driving resumes), never how fast.
"""
from __future__ import annotations

import json
import queue
import signal
import subprocess
import sys
import time
import warnings

import msgpack
import psutil
import pytest
import zenoh

from common.messages import MessageError
from common.recording import TruncatedRecordingWarning, decode, read_messages
from tests.conftest import ROOT, Bus, ServiceProcess, take

# One worker runs the whole module (pytest-xdist, --dist loadgroup): its services are started
# once, by the module's fixture.
pytestmark = pytest.mark.xdist_group("faults")

# The launcher's rendezvous in a process of its own (so that it can be killed), answering
# which peers are connected to it.
ROUTER = """
import sys, msgpack
from wary.stack import open_rendezvous
s, endpoint = open_rendezvous(sys.argv[1])
peers = s.declare_queryable("test/rendezvous/peers")
print(endpoint, flush=True)
for query in peers.handler:
    query.reply("test/rendezvous/peers", msgpack.packb([str(z) for z in s.info.peers_zid()]))
    query.drop()
"""
SERVICES = ("policy", "safety", "arbiter", "expert", "recorder")
MOVING = 0.03        # m/s: the robot is driving
HALTED = 0.005       # m/s and rad/s*0.1: the robot has stopped
WAIT_S = 60.0        # generous bound for "eventually" on a loaded two-core machine


class Probe(Bus):
    """The test's session: a peer that connects to the router, like every service."""

    def __init__(self, endpoint: str):
        self.endpoint = endpoint
        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        conf.insert_json5("listen/endpoints", '["tcp/127.0.0.1:0"]')
        conf.insert_json5("scouting/multicast/enabled", "false")
        self.session = zenoh.open(conf)
        self._pubs, self._subs = {}, []

    def listen(self, key: str) -> "queue.Queue":
        """Like Bus.listen, but only messages that honour the contract: the flood's garbage
        on the same keys must not reach the assertions."""
        q: queue.Queue = queue.Queue()

        def got(sample):
            k, raw = str(sample.key_expr), sample.payload.to_bytes()
            try:
                q.put((k, decode(k, raw), raw))
            except MessageError:
                pass

        self._subs.append(self.session.declare_subscriber(key, got))
        return q


class Stack:
    def __init__(self, tmp, robot: str):
        self.tmp, self.robot = tmp, robot
        self.sock_dir = tmp / "router"
        self.sock_dir.mkdir()
        self.router = self._start_router()
        self.bus = Probe(self.endpoint)
        self.procs: dict[str, ServiceProcess] = {}
        self.starts = 0
        self.out = tmp / "rec"
        self.cmd = self.bus.listen(self.key("cmd_vel"))
        self.odom = self.bus.listen(self.key("odom"))
        self.policy = self.bus.listen(self.key("policy"))
        self.risk = self.bus.listen(self.key("risk"))
        self.collisions = self.bus.listen(self.key("collision"))
        for name in SERVICES:
            self.start(name)
        self.start("sim", wait=False)

    def key(self, topic: str) -> str:
        return f"nav/{self.robot}/{topic}"

    def _start_router(self) -> subprocess.Popen:
        proc = subprocess.Popen([sys.executable, "-c", ROUTER, str(self.sock_dir)], cwd=ROOT,
                                stdout=subprocess.PIPE, text=True)
        self.endpoint = proc.stdout.readline().strip()
        assert self.endpoint.startswith("unixsock-stream/"), self.endpoint
        return proc

    def args(self, name: str) -> list[str]:
        return {"sim": ["--world", "turtlebot3_world", "--cmd-timeout", "0.5"],
                "recorder": ["--out", str(self.out)],
                "policy": ["--seed", "1"]}.get(name, [])

    def start(self, name: str, wait: bool = True) -> ServiceProcess:
        self.starts += 1
        svc = ServiceProcess(name, self.args(name), self.bus, self.robot, self.tmp / f"{name}-{self.starts}.log")
        self.procs[name] = svc
        if wait:
            assert self.bus.alive(f"nav/{self.robot}/alive/{name}", timeout=WAIT_S), svc.output()
        return svc

    def kill(self, *names: str) -> None:
        for name in names:
            self.procs[name].proc.send_signal(signal.SIGKILL)
        for name in names:
            self.procs[name].proc.wait()

    def status(self, name: str) -> dict:
        st = None
        for _ in range(10):
            st = self.bus.query(f"nav/{self.robot}/{name}/status")
            if st is not None:
                return st
        raise AssertionError(f"{name} did not answer its status query")

    def running(self) -> dict[str, int]:
        return {n: s.proc.pid for n, s in self.procs.items() if s.proc.poll() is None}

    def drain(self, q) -> list[dict]:
        out = []
        while True:
            try:
                _, msg, _ = q.get_nowait()
            except queue.Empty:
                return out
            if msg is not None:
                out.append(msg)

    def driving(self) -> None:
        """Wait until the arbiter passes the policy's commands and the robot moves."""
        for q in (self.cmd, self.odom, self.collisions):
            self.drain(q)
        ok = take(self.cmd, lambda m: m["reason"] == "ok", timeout=WAIT_S)
        assert ok is not None, "no ok command: " + self.procs["arbiter"].output()[-2000:]
        moving = take(self.odom, lambda m: m["seq"] > ok["seq"] and abs(m["v"]) > MOVING, timeout=WAIT_S)
        assert moving is not None, "the robot does not drive"

    def halts(self, after_seq: int) -> dict:
        return take(self.odom, lambda m: m["seq"] > after_seq and abs(m["v"]) < HALTED
                    and abs(m["w"]) < 10 * HALTED, timeout=WAIT_S)

    def close(self) -> None:
        for svc in reversed(list(self.procs.values())):
            svc.stop()
        self.bus.close()
        self.router.kill()
        self.router.wait()


@pytest.fixture(scope="module")
def stack(tmp_path_factory):
    s = Stack(tmp_path_factory.mktemp("faults"), f"flt{time.time_ns() % 10**8}")
    try:
        s.driving()
        yield s
    finally:
        s.close()


def assert_stale_from_next_tick(stack: Stack, killed_topics: tuple[str, ...], before: int) -> None:
    """After the kill: every command past the last input the dead service sent is a stop.

    `before`: the newest seq of those inputs seen before the kill."""
    last_odom = max((m["seq"] for m in stack.drain(stack.odom)), default=-1)
    halted = stack.halts(last_odom)
    assert halted is not None, "the robot did not halt"
    # Every command since the kill, up to a few ticks past the halt.
    cmds: list[dict] = []
    while not cmds or cmds[-1]["seq"] <= halted["seq"] + 5:
        cmds.append(take(stack.cmd, timeout=WAIT_S))
        assert cmds[-1] is not None, "the arbiter stopped publishing"
    last_input = max([before] + [m["seq"] for t in killed_topics for m in stack.drain(getattr(stack, t))])
    after = [c for c in cmds if c["seq"] > last_input]
    assert after and after[0]["seq"] == last_input + 1, "a command for the very next tick"
    assert all(c["reason"] == "stale" and c["v"] == c["w"] == 0.0 for c in after), after[:5]
    assert not stack.drain(stack.collisions), "collided while halting"


@pytest.mark.parametrize("victims", [("policy",), ("safety",), ("policy", "safety")],
                         ids=["policy", "safety", "both"])
def test_kill_9_inputs_stops_the_robot_and_a_restart_resumes(stack, victims):
    stack.driving()
    others = {n: p for n, p in stack.running().items() if n not in victims}
    topics = tuple({"policy": "policy", "safety": "risk"}[v] for v in victims)
    before = max(m["seq"] for t in topics for m in stack.drain(getattr(stack, t)))
    stack.kill(*victims)
    assert_stale_from_next_tick(stack, topics, before)
    assert stack.status("arbiter")["stale"] > 0
    for name in victims:
        stack.start(name)
    stack.driving()
    assert {n: p for n, p in stack.running().items() if n in others} == others, "nothing else restarted"


def test_kill_9_arbiter_the_sim_times_out_to_a_stop(stack):
    stack.driving()
    sim_pid = stack.running()["sim"]
    stack.kill("arbiter")
    last = max((m["seq"] for m in stack.drain(stack.odom)), default=-1)
    assert stack.halts(last) is not None, "--cmd-timeout did not stop the robot"
    assert not stack.drain(stack.collisions)
    stack.start("arbiter")
    stack.driving()
    assert stack.running()["sim"] == sim_pid


def test_kill_9_recorder_leaves_a_readable_file_and_a_new_one_starts(stack):
    stack.driving()
    first = sorted(stack.out.glob("*.mcap"))
    assert len(first) == 1
    scans = stack.bus.listen(stack.key("scan"))
    time.sleep(3)   # some seconds of the loop into the file
    stack.kill("recorder")
    sent = [m["seq"] for m in stack.drain(scans)]
    with pytest.warns(TruncatedRecordingWarning):
        stored = [r.decode()["seq"] for r in read_messages(first[0], keys=stack.key("scan"))]
    assert stored and stored == list(range(stored[0], stored[-1] + 1)), "a gapless prefix"
    # "Up to its last second": the recorder writes its chunk every 0.5 s; 5 Hz scans, so
    # what was lost is at most the scans of the last flush interval plus the one in flight
    # (allowing a second of scheduling slack on a loaded machine).
    assert sent[-1] - stored[-1] <= 2 * 5, (sent[-1], stored[-1])

    stack.start("recorder")
    take(scans, timeout=5)
    time.sleep(2)
    files = sorted(stack.out.glob("*.mcap"))
    assert len(files) == 2 and files[0] == first[0], files
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", TruncatedRecordingWarning)   # still being written
        assert any(True for _ in read_messages(files[1], keys=stack.key("scan")))


def test_router_restart_services_reconnect_by_themselves(stack):
    stack.driving()
    stack.router.send_signal(signal.SIGKILL)
    stack.router.wait()
    stack.router = stack._start_router()
    # Every service and the test's own session find the new router by themselves.
    expected, peers = len(stack.running()) + 1, []
    end = time.monotonic() + WAIT_S
    while len(peers) < expected and time.monotonic() < end:
        peers = stack.bus.query("test/rendezvous/peers") or []
        time.sleep(0.2)
    assert len(peers) == expected, peers
    # Peers are linked to each other directly, so the loop need not stop; what proves that
    # they found the new router is a policy started after the restart: it knows only the
    # router's endpoint, and it gets scans only once the sim has reconnected to the router
    # and the router has told it where the sim is (a router does not forward between peers).
    stack.kill("policy")
    assert stack.halts(max((m["seq"] for m in stack.drain(stack.odom)), default=-1)) is not None
    stack.start("policy")
    stack.driving()
    stack.kill("safety")    # and likewise for safety (a scan consumer) and the arbiter's inputs
    stack.start("safety")
    stack.driving()


GARBAGE = [b"", b"\xc1", b"\xff" * 64, msgpack.packb([1, 2, 3]), msgpack.packb("scan"),
           msgpack.packb({"seq": "x", "stamp": None}), msgpack.packb({"seq": -1, "stamp": 0.0}),
           msgpack.packb({"seq": 1, "stamp": float("nan"), "v": float("inf"), "w": 0.0}),
           msgpack.packb({"seq": 3, "stamp": 0.0, "ranges": b"\0" * 7}),
           msgpack.packb({"ranges": b"\0" * 100_000, "seq": 2**40}),
           msgpack.packb({str(i): i for i in range(2000)})]
INPUTS = ("scan", "odom", "policy", "risk", "cmd_vel", "expert", "collision", "episode")


def private_rss(pid: int) -> int:
    """The process's own resident memory: RSS less the pages it shares (libraries, and the
    shared-memory segments Zenoh maps; see the flood test)."""
    info = psutil.Process(pid).memory_info()
    return info.rss - info.shared


def test_flood_of_garbage_every_service_keeps_answering_and_memory_is_bounded(stack):
    stack.driving()
    pids = stack.running()
    # 10x the scan rate (5 Hz) of garbage on every input key and on nav/model.
    keys = [stack.key(t) for t in INPUTS] + ["nav/model"]

    def flood(seconds: float) -> None:
        period, n = 1 / 50, 0
        next_put = time.monotonic()
        end = next_put + seconds
        while time.monotonic() < end:
            for key in keys:
                stack.bus.put(key, GARBAGE[n % len(GARBAGE)])
            n += 1
            next_put += period
            time.sleep(max(0.0, next_put - time.monotonic()))

    def counted(field: str) -> dict[str, int]:
        return {n: stack.status(n)[field] for n in pids}

    # What a flood costs once, measured on this project's host (AMD EPYC, 2 cores; RSS of
    # each service sampled every second through a 10 s flood, then a 20 s one): within the
    # first second of payloads above 3 kB every service's RSS steps up by about 20 MiB, then
    # stays flat (the 20 s flood added 0 to 0.8 MiB, the policy 2.7, the recorder 4 with its
    # chunk buffer). 17.2 MiB of the step, in every service alike, is RssShmem: Zenoh's
    # shared-memory transport (on by default in zenoh 1.10) puts each payload above 3 kB in
    # the sending session's 16 MiB pool (/dev/shm/<id>.zenoh, beside a 1.2 MiB segment),
    # which each receiver maps on the first such payload and then counts in its RSS: shared,
    # one-off, the same for any flood. The rest, 3 to 5 MiB of RssAnon, came in the same
    # second. Whether the step fell before or after the old baseline (one round of garbage)
    # decided whether safety and expert met an absolute 20 MiB bound on RSS.
    # The policy keeps the heap its passes free (common/process.py: malloc's trim threshold
    # raised), so its heap's high-water mark is a one-off cost too, and one that a busy
    # machine makes larger: with a 3 s first flood, under load 7-9, the policy's private
    # memory grew 5.4 MiB through the second (10 s) flood, against 9.1 MiB of garbage received.
    # What must not happen is memory that grows *with* the flood: after a first flood as long
    # as the measured one has paid the one-off costs, a second, longer one may grow a
    # service's private memory by less than half of what keeping the garbage it received in it
    # would.
    flood(10.0)
    stack.driving()
    rejected0, received0 = counted("rejected"), counted("received")
    private0 = {n: private_rss(p) for n, p in pids.items()}
    stack.drain(stack.cmd)
    time.sleep(5.0)
    before = stack.drain(stack.cmd)
    flood(15.0)
    during = stack.drain(stack.cmd)
    # The real traffic went on: no scan's command twice, and garbage never taken for an input
    # (no `invalid`). Not in seq order: a tick whose answers are in goes out at once, and the
    # stale stop of the tick before it, at its deadline, can follow it (seen with both cores
    # busy). How many answers beat the arbiter's 0.1 s wall-clock
    # deadline depends on the CPU left over, so the flood's share of `ok` is held to half of
    # what the same stack gave just before it, on the same machine under the same load (quiet:
    # all ok before and during; four test workers on 2 cores: 26 of 60 during). With both
    # cores busy a scan can also go unanswered (2 of 75 once: the flood fills the arbiter's
    # scan ring faster than its worker empties it); the sim's --cmd-timeout then stops the robot.
    reasons = lambda cmds: {r: sum(c["reason"] == r for c in cmds) for r in ("ok", "stale", "invalid")}  # noqa: E731
    seqs = [c["seq"] for c in during]
    assert during and len(seqs) == len(set(seqs)), "a scan's command twice"
    assert reasons(during)["invalid"] == 0, reasons(during)
    share = lambda cmds: reasons(cmds)["ok"] / len(cmds)  # noqa: E731
    assert share(during) > 0 and share(during) >= share(before) / 2, (reasons(before), reasons(during))
    stack.driving()
    for name, pid in pids.items():
        st = stack.status(name)
        assert st["pid"] == pid and st["ready"], st
        if name != "recorder":   # it stores whatever comes, garbage included
            assert st["rejected"] - rejected0[name] > 0, (name, st)
    grown = {n: (private_rss(p) - private0[n]) / 2**20 for n, p in pids.items()}
    # The flood cycles through GARBAGE; the real traffic is a tenth of what is received.
    mean_size = sum(map(len, GARBAGE)) / len(GARBAGE)
    kept = {n: (received - received0[n]) * mean_size / 2**20 for n, received in counted("received").items()}
    print("private memory grown in the second flood, and its garbage (MiB):",
          {n: (round(grown[n], 1), round(kept[n], 1)) for n in pids})
    assert all(grown[n] < kept[n] / 2 for n in pids), (grown, kept)


# A stand-in for the policy that honours the contract but answers every third scan only
# after --delay s (above the arbiter's 0.1 s deadline), which also delays the scan after it.
SLOW_POLICY = """
import argparse, time
from common.bus import add_bus_args, open_session
from common.messages import POLICY, SCAN
from common.runtime import Input, Node, Output, ServiceRuntime

p = argparse.ArgumentParser()
p.add_argument("--delay", type=float)
add_bus_args(p)
a = p.parse_args()
node = Node("policy", inputs={"scan": Input("nav/{robot}/scan", SCAN, capacity=8)},
            outputs={"policy": Output("nav/{robot}/policy", POLICY)})
with open_session(a) as s, ServiceRuntime(node, a.robot, s) as rt:
    out = rt.publisher("policy")
    rt.set_ready()
    for sample in rt.samples():
        scan = sample.msg
        if scan["seq"] % 3 == 0:
            time.sleep(a.delay)
        rt.last_seq = scan["seq"]
        out.put({"seq": scan["seq"], "stamp": scan["stamp"], "v": 0.1, "w": 0.0,
                 "sigma_v": 0.01, "sigma_w": 0.01, "u": 0.014, "samples": 20,
                 "model": "slow", "infer_ms": a.delay * 1e3})
"""


def test_slow_policy_gives_stale_stops_and_no_late_command_is_applied(bus, robot, start_service, tmp_path):
    script = tmp_path / "slow_policy.py"
    script.write_text(SLOW_POLICY)
    log = open(tmp_path / "slow.log", "w")
    slow = subprocess.Popen([sys.executable, str(script), "--delay", "0.3", "--robot", robot,
                             "--connect", bus.endpoint], cwd=ROOT, stdout=log, stderr=subprocess.STDOUT)
    try:
        cmds, watch = bus.listen(f"nav/{robot}/cmd_vel"), bus.listen(f"nav/{robot}/cmd_vel")
        for name in ("safety", "arbiter"):
            start_service(name)
        for name in ("policy", "safety", "arbiter"):
            assert bus.alive(f"nav/{robot}/alive/{name}", timeout=WAIT_S), name
        # Lockstep: the sim waits for each scan's own command, so any command for another
        # seq that reached it would be counted in its `ignored`.
        sim_proc = start_service("sim", "--world", "empty", "--lockstep", "--deadline", "2")
        assert take(watch, lambda m: m["seq"] >= 30, timeout=WAIT_S) is not None
        sim, arbiter = (bus.query(f"nav/{robot}/{n}/status") for n in ("sim", "arbiter"))
        assert sim_proc.stop() == 0   # no more scans, so the command stream ends
    finally:
        slow.send_signal(signal.SIGTERM)
        slow.wait(timeout=10)
        log.close()
    seen = []
    while (m := take(cmds, timeout=0.5)) is not None:
        seen.append(m)
    seqs = [c["seq"] for c in seen]
    assert seqs == list(range(seqs[0], seqs[0] + len(seqs))), "one command per scan, in order"
    stale = [c for c in seen if c["reason"] == "stale"]
    assert stale and all(c["v"] == c["w"] == 0.0 for c in stale)
    assert any(c["reason"] == "ok" for c in seen), "the prompt answers still drive"
    assert arbiter["late"] > 0, arbiter
    assert sim["ignored"] == 0 and sim["missed"] == 0, sim
