"""CPU per message of a Python process that receives a scan-sized payload over Zenoh and
publishes it back (docs/performance.md, "Lockstep"): the cost of one hop between services.

    .venv/bin/python -m wary.bench.profile.echo_cost [callback|fifo ...]

`callback` hands each sample from Zenoh's callback to a worker through a queue (as
common.runtime does); `fifo` has the worker block in a FifoChannel's recv(). The echo runs in
a child process; its CPU time comes from /proc.
"""
from __future__ import annotations

import queue
import socket
import subprocess
import sys
import time

import zenoh

from common.bus import zenoh_config
from wary.stack.processes import process_cpu_seconds as cpu_seconds

MESSAGES = 3000
PAYLOAD = bytes(1600)


def echo(variant: str, endpoint: str) -> None:
    with zenoh.open(zenoh_config([endpoint], [])) as session:
        pub = session.declare_publisher("echo/out", congestion_control=zenoh.CongestionControl.BLOCK, express=True)
        if variant == "callback":
            inbox: queue.SimpleQueue = queue.SimpleQueue()
            sub = session.declare_subscriber("echo/in", lambda s: inbox.put(s.payload.to_bytes()))
            receive = inbox.get
        else:
            sub = session.declare_subscriber("echo/in", zenoh.handlers.FifoChannel(64))
            receive = lambda: sub.handler.recv().payload.to_bytes()  # noqa: E731
        print("ready", flush=True)
        while (payload := receive()) != b"quit":
            pub.put(payload)


def measure(variant: str) -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        endpoint = f"tcp/127.0.0.1:{s.getsockname()[1]}"
    with zenoh.open(zenoh_config([], [endpoint])) as session:
        answers = session.declare_subscriber("echo/out", zenoh.handlers.FifoChannel(64))
        pub = session.declare_publisher("echo/in", congestion_control=zenoh.CongestionControl.BLOCK, express=True)
        child = subprocess.Popen([sys.executable, "-m", __spec__.name, "--echo", variant, endpoint], stdout=subprocess.PIPE, text=True)
        child.stdout.readline()
        time.sleep(1.0)
        for _ in range(200):   # warm-up
            pub.put(PAYLOAD)
            answers.handler.recv()
        cpu0, t0 = cpu_seconds(child.pid), time.perf_counter()
        for _ in range(MESSAGES):
            pub.put(PAYLOAD)
            answers.handler.recv()
        wall, cpu = time.perf_counter() - t0, cpu_seconds(child.pid) - cpu0
        pub.put(b"quit")
        child.wait()
    return f"{variant:9s} round trip {1e6 * wall / MESSAGES:6.1f} us, echo CPU {1e6 * cpu / MESSAGES:6.1f} us a message"


if __name__ == "__main__":
    if sys.argv[1:2] == ["--echo"]:
        echo(sys.argv[2], sys.argv[3])
    else:
        for v in sys.argv[1:] or ["callback", "fifo"]:
            print(measure(v))
