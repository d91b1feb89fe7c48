"""Zenoh access control: only the arbiter may publish nav/*/cmd_vel.

Configuration, not code: a router with user-password authentication and the ACL below
(the same block docs/reliability.md shows for compose's router), three sessions that
connect to it as clients, so every message goes through the router's ACL: the sim (a
subscriber), the arbiter and a second, rogue publisher on the same key.
"""
from __future__ import annotations

import json
import queue
import time

import pytest
import zenoh

ACL = {
    "enabled": True,
    "default_permission": "allow",
    "rules": [{"id": "cmd_vel", "messages": ["put", "delete"], "flows": ["ingress"],
               "permission": "deny", "key_exprs": ["nav/*/cmd_vel"]}],
    # Every user but the arbiter; usrpwd refuses users not in the dictionary, so this list
    # is complete by construction.
    "subjects": [{"id": "not the arbiter", "usernames": ["sim", "policy", "safety", "expert", "recorder", "rogue"]}],
    "policies": [{"rules": ["cmd_vel"], "subjects": ["not the arbiter"]}],
}
USERS = {"arbiter": "a-secret", "sim": "s-secret", "policy": "p", "safety": "s", "expert": "e",
         "recorder": "r", "rogue": "guessed"}


def _config(mode: str, endpoint: str, **extra) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(mode))
    conf.insert_json5("listen/endpoints" if mode == "router" else "connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    for key, value in extra.items():
        conf.insert_json5(key, json.dumps(value))
    return conf


@pytest.fixture
def router(tmp_path):
    users = tmp_path / "users.txt"
    users.write_text("".join(f"{u}:{p}\n" for u, p in USERS.items()))
    endpoint = f"unixsock-stream/{tmp_path}/router.sock"
    session = zenoh.open(_config("router", endpoint, **{
        "transport/auth/usrpwd": {"user": "router", "password": "router", "dictionary_file": str(users)},
        "access_control": ACL}))
    yield endpoint
    session.close()


def client(endpoint: str, user: str, password: str) -> zenoh.Session:
    return zenoh.open(_config("client", endpoint, **{"transport/auth/usrpwd": {"user": user, "password": password}}))


def test_only_the_arbiter_may_publish_cmd_vel(router):
    got: queue.Queue = queue.Queue()
    with client(router, "sim", USERS["sim"]) as sim, \
            client(router, "arbiter", USERS["arbiter"]) as arbiter, \
            client(router, "rogue", USERS["rogue"]) as rogue:
        sub = sim.declare_subscriber("nav/**", lambda s: got.put((str(s.key_expr), s.payload.to_bytes())))
        pubs = {name: s.declare_publisher("nav/tb3/cmd_vel") for name, s in (("arbiter", arbiter), ("rogue", rogue))}
        # Both publishers see a matching subscriber: nothing but the ACL stands between them.
        end = time.monotonic() + 10
        while not all(p.matching_status.matching for p in pubs.values()) and time.monotonic() < end:
            time.sleep(0.05)
        for i in range(5):
            pubs["rogue"].put(f"rogue {i}")
            pubs["arbiter"].put(f"arbiter {i}")
        rogue.put("nav/tb3/odom", "rogue elsewhere")   # the rogue may still publish other keys
        seen = []
        while len(seen) < 6:
            try:
                seen.append(got.get(timeout=10))
            except queue.Empty:
                break
        time.sleep(0.5)    # anything refused would have come by now, in order behind these
        while not got.empty():
            seen.append(got.get())
        sub.undeclare()
    cmd = [payload.decode() for key, payload in seen if key == "nav/tb3/cmd_vel"]
    assert cmd == [f"arbiter {i}" for i in range(5)], seen
    assert ("nav/tb3/odom", b"rogue elsewhere") in seen


def test_a_wrong_password_is_refused_at_connect(router):
    with pytest.raises(zenoh.ZError):
        client(router, "arbiter", "not-the-password")
