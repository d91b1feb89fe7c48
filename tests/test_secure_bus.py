"""--zenoh-config / NAV_ZENOH_CONFIG (contract v2): a Zenoh configuration file as the base of
every service's and tool's session, the contract's options set over it."""
import json
import os
import subprocess
import sys

import pytest
import zenoh
from conftest import ROOT

from common.bus import zenoh_config


def _get(conf: zenoh.Config, key: str):
    return json.loads(conf.get_json(key))


def test_the_file_is_the_base_and_the_options_go_over_it(tmp_path):
    client = tmp_path / "client.json5"
    client.write_text('{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:7001"] },'
                      '  scouting: { multicast: { enabled: true } } }')
    conf = zenoh_config([], [], False, str(client))
    assert _get(conf, "mode") == "client"
    assert _get(conf, "connect/endpoints") == ["tcp/127.0.0.1:7001"]   # the file's, none given
    assert _get(conf, "listen/endpoints") == []                         # a client listens on nothing
    assert _get(conf, "scouting/multicast/enabled") is False            # --scout off wins
    over = zenoh_config(["tcp/127.0.0.1:7002"], [], True, str(client))
    assert _get(over, "connect/endpoints") == ["tcp/127.0.0.1:7002"]
    assert _get(over, "scouting/multicast/enabled") is True
    # A file that names no mode opens a peer, which listens on loopback unless told otherwise.
    bare = tmp_path / "bare.json5"
    bare.write_text('{ transport: { unicast: { max_links: 2 } } }')
    peer = zenoh_config([], [], False, str(bare))
    assert _get(peer, "mode") == "peer" and _get(peer, "listen/endpoints") == ["tcp/127.0.0.1:0"]
    assert _get(peer, "transport/unicast/max_links") == 2
    listening = tmp_path / "listening.json5"
    listening.write_text('{ listen: { endpoints: ["tcp/127.0.0.1:7003"] } }')
    assert _get(zenoh_config([], [], False, str(listening)), "listen/endpoints") == ["tcp/127.0.0.1:7003"]
    assert _get(zenoh_config([], ["tcp/127.0.0.1:7004"], False, str(listening)), "listen/endpoints") == \
        ["tcp/127.0.0.1:7004"]


@pytest.mark.parametrize("content", [None, "{ mode: "])
def test_a_missing_or_broken_file_is_one_line_naming_it(tmp_path, content):
    path = tmp_path / "zenoh.json5"
    if content is not None:
        path.write_text(content)
    proc = subprocess.run([sys.executable, "-m", "services.safety"], cwd=ROOT, capture_output=True, text=True,
                          timeout=60, env={**os.environ, "NAV_ZENOH_CONFIG": str(path)})
    assert proc.returncode != 0
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"error: --zenoh-config {path}: "), proc.stderr


@pytest.mark.parametrize("module", ["services.sim", "services.policy", "services.safety", "services.arbiter",
                                    "services.expert", "services.recorder", "services.trainer", "common.health",
                                    "wary.adversary"])
def test_every_service_and_tool_takes_the_option(module):
    proc = subprocess.run([sys.executable, "-m", module, "--help"], cwd=ROOT, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0 and "--zenoh-config FILE" in proc.stdout and "NAV_ZENOH_CONFIG" in proc.stdout
