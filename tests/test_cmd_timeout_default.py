"""The sim's stop on a silent arbiter, as shipped: the stack that compose.yaml and `wary up`
start (their commands, no --cmd-timeout of the test's own) halts the robot when its arbiter
dies. tests/test_faults.py starts the sim with --cmd-timeout 0.5 itself; tests/test_defaults.py
holds the default for a sim alone, the test sending its commands; this one holds it for the
whole stack as it is started, the arbiter killed: with the default changed to 30 s, or wary
up giving the sim a timeout of its own, the robot here drives on.

The services are started by the launcher's own Stack from the commands `wary up` plans out
of compose.yaml, without `wary up`'s watch, which would stop the whole stack once a service
exits: under compose nothing does that, and the sim's timeout is all that stops the robot.
"""
from __future__ import annotations

import os
import signal
import time

import msgpack
import yaml

from tests.conftest import ROOT
from wary.stack import Stack, StackConfig, plan_services

# services/sim/README.md and docs/reliability.md: "stop the robot when no command came for
# this long", 0.5 s.
DOCUMENTED_CMD_TIMEOUT_S = 0.5
# The sim ticks at 5 Hz (0.2 s): a halt shows in the odometry of the tick after the timeout;
# the rest is for a loaded two-core machine.
MARGIN_S = 1.5
MOVING = 0.05        # m/s: a command that drives
HALTED = 0.005       # m/s, and ten times that in rad/s: the robot stands
START_S = 120.0      # torch's import alone took 30 s at a load of 13


def odom_and_commands(stack: Stack, until: float):
    """(key kind, message, receipt time) of the watched odom and cmd_vel until `until`."""
    while time.monotonic() < until:
        got = stack.next_message(0.2)
        if got is None:
            continue
        key, payload, t = got
        kind = key.rsplit("/", 1)[-1]
        if kind in ("odom", "cmd_vel"):
            yield kind, msgpack.unpackb(payload), t


def test_the_stack_as_shipped_halts_the_robot_when_its_arbiter_dies(tmp_path):
    robot = f"halt{os.getpid()}"
    config = StackConfig(robot=robot, duration=0.0, skip=("trainer",))
    services = plan_services(config, tmp_path)
    sim = next(s for s in services if s.name == "sim")
    assert not any(a.startswith("--cmd-timeout") for a in sim.command), sim.command
    with Stack(robot, tmp_path) as stack:
        stack.start_in_order(services)
        # The arbiter is killed right after it sent a command that drives, while the robot drives.
        driving, killed = False, None
        for kind, msg, _ in odom_and_commands(stack, time.monotonic() + START_S):
            if kind == "odom" and abs(msg["v"]) > MOVING:
                driving = True
            if kind == "cmd_vel" and driving and msg["reason"] == "ok" and msg["v"] > MOVING:
                os.kill(stack.procs["arbiter"].pid, signal.SIGKILL)
                killed = time.monotonic()
                break
        assert killed is not None, "the robot never drove: see the logs in " + str(tmp_path)
        last_command, halted = msg, None
        for kind, msg, t in odom_and_commands(stack, killed + DOCUMENTED_CMD_TIMEOUT_S + MARGIN_S):
            if kind == "cmd_vel":
                last_command = msg
            elif abs(msg["v"]) < HALTED and abs(msg["w"]) < 10 * HALTED:
                halted = t - killed
                break
        assert last_command["v"] > MOVING, last_command   # the robot's last order was to drive on
        assert halted is not None, (f"the robot still drove {DOCUMENTED_CMD_TIMEOUT_S + MARGIN_S:g} s after its "
                                    f"arbiter died: the sim's --cmd-timeout default no longer stops it")


def test_compose_starts_the_sim_with_the_documented_command_timeout():
    # Docker's stack has no launcher watching its services: the sim's own timeout is the stop.
    for name in ("compose.yaml", "compose.local.yaml", "compose.secure.yaml"):
        sim = (yaml.safe_load((ROOT / name).read_text()).get("services") or {}).get("sim") or {}
        command = sim.get("command") or []
        command = command.split() if isinstance(command, str) else command
        given = [(a, command[i + 1] if a == "--cmd-timeout" and i + 1 < len(command) else a.partition("=")[2])
                 for i, a in enumerate(command) if a.startswith("--cmd-timeout")]
        assert all(float(value) == DOCUMENTED_CMD_TIMEOUT_S for _, value in given), (name, command)
