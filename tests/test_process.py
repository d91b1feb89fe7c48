"""common/process.py: a program ended by exit_without_teardown still does what a normal exit
does (its threads finish, its atexit handlers run, its buffered output is written, its
status is kept), only without the interpreter's teardown."""
from __future__ import annotations

import subprocess
import sys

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
