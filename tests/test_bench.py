"""`wary bench --quick` end to end: the harness runs every section and writes its JSON.
No timing is asserted: the figures of a quick run on a test machine mean nothing."""
from __future__ import annotations

import json
import subprocess
import sys

from conftest import ROOT

from wary.bench import SECTIONS, TARGETS


def _numbers(figure: dict) -> list:
    return [figure[k] for k in ("median", "p99", "min", "max", "value") if k in figure]


def test_quick_bench_writes_every_section_with_numbers(tmp_path):
    out = tmp_path / "quick.json"
    run = subprocess.run([sys.executable, "-m", "wary.cli", "bench", "--quick", "--out", str(out)], cwd=ROOT,
                         capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stdout[-3000:] + run.stderr[-3000:]
    result = json.loads(out.read_text())
    assert list(result["sections"]) == list(SECTIONS)
    assert result["machine"]["cores"] >= 1 and result["machine"]["cpu"]
    assert len(result["machine"]["load_at_start"]) == 3 and isinstance(result["shared"], bool)
    assert {"python", "torch", "eclipse-zenoh", "mujoco", "mcap", "msgpack", "wary"} <= set(result["versions"])
    for name, section in result["sections"].items():
        assert "error" not in section, (name, section)
        assert section["figures"] and len(section["load_before"]) == 3, name
        for fig, f in section["figures"].items():
            numbers = _numbers(f)
            assert numbers and all(isinstance(x, (int, float)) for x in numbers), (name, fig, f)
    assert [(t["section"], t["figure"]) for t in result["targets"]] == [(s, f) for s, f, *_ in TARGETS]
    assert all(t["measured"] is not None for t in result["targets"])
    assert result["sections"]["recorder"]["figures"]["lost"]["value"] == 0   # lossless by design, not a timing
    assert "| inference | mc_t20_ms |" in run.stdout and "load average at start" in run.stdout
