"""`wary train`'s summary line: R^2 where it means something, and n/a where the labels of the
held-out samples do not vary (R^2 = 1 - SSE/SST has no value when SST is 0)."""
from __future__ import annotations

import math
import subprocess
import sys

import numpy as np

from navpolicy.training import r2
from tests.conftest import ROOT
from tests.test_replay import write_run


def test_r2_is_the_coefficient_of_determination_and_undefined_for_constant_labels():
    # 1 - SSE/SST: SSE 1, SST 42/9 about the mean 7/3.
    assert abs(r2(np.array([1.0, 2.0, 3.0]), np.array([1.0, 2.0, 4.0])) - (1 - 1 / (42 / 9))) < 1e-12
    # Eighty equal float32 labels (the expert's constant speed): their float32 mean is off by
    # its rounding, which is no variance.
    assert math.isnan(r2(np.full(80, 0.1, np.float32), np.full(80, 0.18, np.float32)))


def test_a_bag_whose_commands_never_change_says_r2_is_not_available(tmp_path):
    run = tmp_path / "run.mcap"
    write_run(run, n=60)            # the expert's v is 0.18 and its w 0.4 throughout
    done = subprocess.run([sys.executable, "-m", "wary.cli", "train", str(run), "--out", str(tmp_path / "m.pt"),
                           "--epochs", "1", "--cache", str(tmp_path / "cache")], cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    summary = [line for line in done.stdout.splitlines() if "R^2" in line]
    assert len(summary) == 1 and "R^2 v n/a (v constant)  R^2 w n/a (w constant)" in summary[0], done.stdout
    # A new model has no conformal bands; the summary says once how to add them (docs/training.md).
    note = [line for line in done.stdout.splitlines() if "conformal" in line]
    assert len(note) == 1 and f"wary conformal --model {tmp_path / 'm.pt'} --out " in note[0], done.stdout
