"""common/process.py: a program ended by exit_without_teardown still does what a normal exit
does (its threads finish, its atexit handlers run, its buffered output is written, its
status is kept), only without the interpreter's teardown."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import pytest

from tests.conftest import ROOT

PROGRAM = """
import atexit, sys, threading, time
from pathlib import Path
from common.process import exit_without_teardown
out = Path(sys.argv[1])
def late_writer():
    time.sleep(0.3)
    (out / "thread").write_text("done")
threading.Thread(target=late_writer).start()            # not a daemon: waited for
atexit.register(lambda: (out / "atexit").write_text("ran"))
sys.stdout.write("buffered, no newline")                 # a pipe: block-buffered
exit_without_teardown(eval(sys.argv[2]))
"""


def ended(tmp_path, status: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", PROGRAM, str(tmp_path), status], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)


def test_threads_finish_atexit_runs_output_is_flushed_and_the_status_is_kept(tmp_path):
    run = ended(tmp_path, "3")
    assert run.returncode == 3, run.stderr
    assert run.stdout == "buffered, no newline"
    assert (tmp_path / "thread").read_text() == "done" and (tmp_path / "atexit").read_text() == "ran"


def test_none_is_success_and_a_message_is_printed_with_status_1(tmp_path):
    assert ended(tmp_path, "None").returncode == 0
    run = ended(tmp_path, "'wary: error: it broke'")
    assert run.returncode == 1 and run.stderr.strip() == "wary: error: it broke"


def test_a_reader_gone_before_the_exit_is_no_traceback_and_no_other_status(tmp_path):
    """`wary ... | head`, or a launcher killed: stdout's reader is gone when the program exits
    with output still in its buffer."""
    program = PROGRAM.replace("exit_without_teardown(", "sys.stdin.read(); exit_without_teardown(")
    buffered = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}   # as a user's shell has it
    proc = subprocess.Popen([sys.executable, "-c", program, str(tmp_path), "5"], cwd=ROOT, stdin=subprocess.PIPE,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=buffered)
    proc.stdout.close()     # the reader goes first ...
    proc.stdin.close()      # ... then the program ends, "buffered, no newline" still in its buffer
    assert proc.wait(60) == 5
    assert proc.stderr.read() == ""


SERVICES = ("sim", "policy", "safety", "arbiter", "expert", "recorder", "trainer", "ros2")

# Loaded by the service's interpreter before its __main__ (site imports sitecustomize from
# PYTHONPATH): at the first import of zenoh it notes whether Python's SIGTERM handler is in.
# Zenoh's runtime installs a handler of its own, so /proc's SigCgt cannot tell the two apart.
ZENOH_IMPORT_WITNESS = """
import os, signal, sys
def _witness(event, args):
    if event == "import" and args[0] == "zenoh" and not getattr(_witness, "seen", False):
        _witness.seen = True
        handler = signal.getsignal(signal.SIGTERM)
        with open(os.environ["WARY_TEST_WITNESS"], "w") as f:
            f.write("default" if handler in (signal.SIG_DFL, None) else "handled")
sys.addaudithook(_witness)
"""


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
@pytest.mark.parametrize("service", SERVICES)
def test_a_service_stopped_while_it_starts_exits_0_without_a_traceback(bus, tmp_path, service, signum):
    """The contract: on SIGTERM or SIGINT a service exits with status 0. A stack whose run ended
    before its trainer had imported torch got -15 from it, and wary up called the run failed
    (a suite with both cores busy); SIGINT printed a KeyboardInterrupt traceback."""
    extra = ["--out", str(tmp_path / "out")] if service in ("recorder", "trainer") else []
    (tmp_path / "site").mkdir()
    (tmp_path / "site" / "sitecustomize.py").write_text(ZENOH_IMPORT_WITNESS)
    witness = tmp_path / "zenoh-import"
    env = {**os.environ, "PYTHONPATH": f"{tmp_path / 'site'}{os.pathsep}{ROOT}", "WARY_TEST_WITNESS": str(witness)}
    proc = subprocess.Popen([sys.executable, "-m", f"services.{service}", "--connect", bus.endpoint,
                             "--robot", "startstop", *extra], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # Once its handler is in (SIGTERM caught: /proc's SigCgt), while it still imports: a signal
    # before the interpreter reaches the first line of __main__ meets the default action.
    end = time.monotonic() + 20
    while time.monotonic() < end and not _catches_sigterm(proc.pid):
        time.sleep(0.005)
    proc.send_signal(signum)
    out, _ = proc.communicate(timeout=30)
    assert proc.returncode == 0 and "Traceback" not in out, out
    # No witness: stopped before zenoh was imported, so the handler that caught it was Python's.
    assert not witness.exists() or witness.read_text() == "handled", \
        "zenoh was imported before the service's SIGTERM handler was in: none during the imports"


# A Ctrl-C that comes after the start-up handler for SIGTERM is in and before SIGINT's: the
# moment the test above can hit (it sends once SIGTERM is caught), here made certain.
BETWEEN_THE_INSTALLS = """
import os, signal, sys, time
signal.signal(signal.SIGINT, signal.SIG_IGN)          # as a pytest-xdist worker's child inherits it
install = signal.signal
def install_then_interrupt(sig, handler):
    old = install(sig, handler)
    if sig == signal.SIGTERM:
        os.kill(os.getpid(), signal.SIGINT)
    return old
signal.signal = install_then_interrupt
from common.process import exit_on_stop_until_ready
exit_on_stop_until_ready()
signal.signal = install
time.sleep(2)
print("the stop was lost")
"""


def test_a_stop_between_the_start_up_handlers_installs_still_ends_the_process():
    run = subprocess.run([sys.executable, "-c", BETWEEN_THE_INSTALLS], cwd=ROOT, capture_output=True, text=True,
                         timeout=60)
    assert run.returncode == 0 and "lost" not in run.stdout and run.stderr == "", (run.stdout, run.stderr)


def _catches_sigterm(pid: int) -> bool:
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("SigCgt:"):
                return bool(int(line.split()[1], 16) >> (signal.SIGTERM - 1) & 1)
    except OSError:
        pass
    return False
