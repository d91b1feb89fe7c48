"""Every service runs numpy's OpenBLAS on one thread unless told otherwise (services/__init__.py):
its helper threads spin between calls and took a second core from the stack for no speed
(docs/performance.md, "BLAS threads")."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT

# The service's module imported as `python -m services.NAME` imports it, then OpenBLAS asked
# through numpy's own bundled library how many threads it runs.
PROBE = """
import ctypes, importlib, sys
importlib.import_module(sys.argv[1])
import numpy
path = next(l.split()[-1] for l in open('/proc/self/maps') if 'openblas' in l.lower())
print(ctypes.CDLL(path).scipy_openblas_get_num_threads64_())
"""


def blas_threads(module: str, **env: str) -> int:
    environ = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    out = subprocess.run([sys.executable, "-c", PROBE, module], cwd=ROOT, env={**environ, **env},
                         capture_output=True, text=True, timeout=120, check=True)
    return int(out.stdout.strip())


@pytest.mark.parametrize("module", ["services.policy.service", "services.sim.service", "services.expert.service"])
def test_a_service_runs_openblas_on_one_thread(module):
    assert blas_threads(module) == 1


def test_the_environment_still_decides_when_it_says():
    assert blas_threads("services.policy.service", OPENBLAS_NUM_THREADS="2") == 2
