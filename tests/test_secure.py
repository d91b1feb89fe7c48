"""The secure set-up (`wary up --secure`, common/secure.py) over real processes and real TLS.

One secure rendezvous with a real sim behind it (wall clock, driving on cmd_vel, no arbiter:
every command it applies comes from this test), and sessions opened the way a service opens
its own: `common.bus.zenoh_config` over an identity's configuration file. What the issue
asks (#19): a stranger cannot connect; an identity that is not the arbiter cannot get a
cmd_vel applied (the arbiter's identity, same message, can: the control); no process can
link to a service around the router; only named tools may ask the trainer to train; and
the whole secure stack still drives in lockstep with no stale stop.
"""
from __future__ import annotations

import argparse
import json
import os
import queue
import re
import threading
import time
from pathlib import Path

import msgpack
import pytest
import zenoh

from common.bus import open_session, zenoh_config
from common.secure import client_config, issue
from wary.stack import Stack, StackConfig, plan_services
from wary.stack import run as run_stack

# One worker runs the whole module (pytest-xdist, --dist loadgroup):
# its certificates and router are made once, by the module's fixture.
pytestmark = pytest.mark.xdist_group("secure")


def identity_session(path: Path, mode: str | None = None) -> zenoh.Session:
    conf = zenoh_config([], [], False, str(path))
    if mode is not None:   # over a client's file: it keeps the client's empty listen (TLS only, no certificate to listen)
        conf.insert_json5("mode", json.dumps(mode))
    return zenoh.open(conf)


def sim_status(session: zenoh.Session, robot: str) -> dict:
    for reply in session.get(f"nav/{robot}/sim/status", timeout=3.0):
        if reply.ok is not None:
            return msgpack.unpackb(reply.ok.payload.to_bytes())
    raise AssertionError("the sim did not answer its status query")


def command(seq: int, v: float) -> bytes:
    return msgpack.packb({"seq": seq, "stamp": seq * 0.2, "v": v, "w": 0.0, "alpha": 1.0, "unc_level": "low",
                          "risk_level": "low", "reason": "ok", "v_policy": v, "w_policy": 0.0})


@pytest.fixture(scope="module")
def secure(tmp_path_factory):
    """(stack, robot): a secure rendezvous and a real sim on it, in wall-clock mode."""
    run_dir = tmp_path_factory.mktemp("secure")
    robot = f"sec{os.getpid()}"
    sim = plan_services(StackConfig(robot=robot, duration=0, only=("sim",), secure=True), run_dir)[0]
    with Stack(robot, run_dir, secure=True) as stack:
        stack.start(sim)
        stack.wait_alive("sim")
        yield stack, robot


def test_a_stranger_cannot_connect(secure, tmp_path):
    stack, robot = secure
    host_port = stack.endpoint.split("/", 1)[1]
    plain = zenoh.Config()
    plain.insert_json5("mode", '"client"')
    plain.insert_json5("connect/endpoints", json.dumps([f"tcp/{host_port}"]))
    plain.insert_json5("scouting/multicast/enabled", "false")
    with pytest.raises(zenoh.ZError):   # TLS only: a plain TCP hello is not answered
        zenoh.open(plain)
    # TLS, trusting the right CA, but with a certificate the run's CA never signed.
    ca_pem = (stack.credentials_dir / "ca.pem").read_bytes()
    _, _, forged = issue(("127.0.0.1",), ("arbiter",))
    (tmp_path / "forged.json5").write_text(json.dumps(client_config(stack.endpoint, ca_pem, forged["arbiter"])))
    with pytest.raises(SystemExit, match="cannot reach"):   # as a service would say it
        open_session(argparse.Namespace(connect=None, listen=None, scout=False,
                                        zenoh_config=str(tmp_path / "forged.json5")))
    # And no certificate at all.
    anonymous = client_config(stack.endpoint, ca_pem, forged["arbiter"])
    tls = anonymous["transport"]["link"]["tls"]
    del tls["connect_certificate_base64"], tls["connect_private_key_base64"]
    (tmp_path / "anonymous.json5").write_text(json.dumps(anonymous))
    with pytest.raises(zenoh.ZError):
        identity_session(tmp_path / "anonymous.json5")
    # The sim kept its scans to the run: its status says it is still ticking.
    with identity_session(stack.identity_config("operator")) as operator:
        assert sim_status(operator, robot)["ready"] is True


def test_only_the_arbiter_identity_gets_a_cmd_vel_applied(secure):
    stack, robot = secure
    key = f"nav/{robot}/cmd_vel"
    with identity_session(stack.identity_config("operator")) as operator:
        before = sim_status(operator, robot)["commands"]
        # A valid identity that is not the arbiter: its puts are dropped at the router.
        with identity_session(stack.identity_config("policy")) as rogue:
            pub = rogue.declare_publisher(key)
            end = time.monotonic() + 10
            while not pub.matching_status.matching and time.monotonic() < end:
                time.sleep(0.05)
            for seq in range(15):   # three seconds of the sim's 5 Hz ticks
                pub.put(command(seq, 0.2))
                time.sleep(0.2)
        after_rogue = sim_status(operator, robot)["commands"]
        # The control: the same messages under the arbiter's identity are applied.
        with identity_session(stack.identity_config("arbiter")) as arbiter:
            pub = arbiter.declare_publisher(key)
            end = time.monotonic() + 10
            while not pub.matching_status.matching and time.monotonic() < end:
                time.sleep(0.05)
            for seq in range(15):
                pub.put(command(seq, 0.2))
                time.sleep(0.2)
        after_arbiter = sim_status(operator, robot)["commands"]
    assert after_rogue == before, "a cmd_vel from the policy's identity reached the sim"
    assert after_arbiter >= before + 5, (before, after_arbiter)


def _listening_sockets(pid: int) -> list[str]:
    """The listening TCP and unix sockets process `pid` holds, from /proc."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            m = re.fullmatch(r"socket:\[(\d+)\]", os.readlink(fd))
        except OSError:
            continue
        if m:
            inodes.add(m.group(1))
    found = []
    for table in ("tcp", "tcp6"):
        for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
            cols = line.split()
            if cols[3] == "0A" and cols[9] in inodes:   # 0A: LISTEN
                found.append(f"{table} {cols[1]}")
    for line in Path(f"/proc/{pid}/net/unix").read_text().splitlines()[1:]:
        cols = line.split()
        if cols[5] == "01" and cols[3] == "00010000" and cols[6] in inodes:   # listening stream socket
            found.append(f"unix {cols[7] if len(cols) > 7 else ''}")
    return found


def test_no_process_can_link_to_a_service_around_the_router(secure):
    stack, robot = secure
    # The sim, a client, listens on nothing: there is no endpoint to link to but the router's.
    assert _listening_sockets(stack.procs["sim"].pid) == []
    # A peer-mode session with valid credentials is linked to the router only, and the ACL
    # still holds it: its cmd_vel is not applied.
    with identity_session(stack.identity_config("expert"), mode="peer") as peer, \
            identity_session(stack.identity_config("operator")) as operator:
        assert list(peer.info.routers_zid())
        before = sim_status(operator, robot)["commands"]
        pub = peer.declare_publisher(f"nav/{robot}/cmd_vel")
        for seq in range(10):
            pub.put(command(seq, 0.2))
            time.sleep(0.2)
        assert list(peer.info.peers_zid()) == []
        assert sim_status(operator, robot)["commands"] == before


def test_only_a_named_tool_may_ask_the_trainer_to_train(secure):
    stack, robot = secure
    key = f"nav/{robot}/trainer/train"
    asked: queue.Queue = queue.Queue()
    with identity_session(stack.identity_config("trainer")) as trainer:
        queryable = trainer.declare_queryable(key, zenoh.handlers.FifoChannel(8))

        done = threading.Event()

        def answer():   # replies off Zenoh's thread
            while not done.is_set():
                query = queryable.try_recv()
                if query is None:
                    time.sleep(0.01)
                    continue
                asked.put(query.payload.to_bytes() if query.payload is not None else b"")
                query.reply(key, b"queued")

        worker = threading.Thread(target=answer)
        worker.start()
        time.sleep(0.5)   # the queryable's declaration reaches the router

        def ask(identity: str) -> list[bytes]:
            with identity_session(stack.identity_config(identity)) as s:
                return [r.ok.payload.to_bytes() for r in s.get(key, payload=identity.encode(), timeout=3.0)
                        if r.ok is not None]

        assert ask("policy") == []
        assert ask("operator") == [b"queued"]
        done.set()
        worker.join()
        queryable.undeclare()
    assert [asked.get_nowait() for _ in range(asked.qsize())] == [b"operator"]


def test_the_secure_stack_drives_in_lockstep(tmp_path):
    lines = []
    config = StackConfig(robot=f"secd{os.getpid()}", duration=4.0, lockstep=True, secure=True,
                         skip=("trainer", "recorder", "expert"))
    result = run_stack(config, tmp_path / "run", lambda name, line: lines.append(f"{name}| {line}"))
    assert result.ok, (result.failure, result.exit_codes)
    f = result.figures
    assert f["ticks"] >= 20 and f["stops"] == {"stale": 0, "invalid": 0}, f
    assert f["distance_m"] > 0.1, f
    connect = next(line for line in lines if "NAV_CONNECT=" in line)
    assert re.search(r"NAV_CONNECT=tls/127\.0\.0\.1:\d+", connect), connect
    assert any("NAV_ZENOH_CONFIG=" in line and "operator.json5" in line for line in lines), lines
    # Each identity's file holds its private key: its owner's alone.
    for path in (tmp_path / "run" / "secure").glob("*.json5"):
        assert path.stat().st_mode & 0o077 == 0, path
    # The rendezvous takes TLS from the run's identities only, so every service that drove
    # came in with its own: one file per service and tool, and the CA's certificate without
    # its key (no identity can be added to the run).
    assert sorted(p.name for p in (tmp_path / "run" / "secure").iterdir()) == sorted(
        [f"{n}.json5" for n in ("router", "sim", "policy", "safety", "arbiter", "expert", "recorder", "trainer",
                                "launcher", "operator")] + ["ca.pem"])
    assert "PRIVATE KEY" not in (tmp_path / "run" / "secure" / "ca.pem").read_text()


def test_no_identity_can_pose_as_another_service(secure):
    stack, robot = secure
    with identity_session(stack.identity_config("policy")) as policy, \
            identity_session(stack.identity_config("operator")) as operator:
        forged = policy.liveliness().declare_token(f"nav/{robot}/alive/arbiter")
        own = policy.liveliness().declare_token(f"nav/{robot}/alive/policy")
        time.sleep(0.5)
        seen = {str(r.ok.key_expr) for r in operator.liveliness().get(f"nav/{robot}/alive/*", timeout=2.0)
                if r.ok is not None}
        forged.undeclare()
        own.undeclare()
    assert seen == {f"nav/{robot}/alive/policy", f"nav/{robot}/alive/sim"}, seen
