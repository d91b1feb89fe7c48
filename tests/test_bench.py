"""`wary bench --quick` end to end: the harness runs every section and writes its JSON.
No timing is asserted: the figures of a quick run on a test machine mean nothing."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
from conftest import ROOT

from wary.bench import SECTIONS, TARGETS


def _numbers(figure: dict) -> list:
    return [figure[k] for k in ("median", "p99", "min", "max", "value") if k in figure]


def test_quick_bench_writes_every_section_with_numbers(tmp_path):
    out = tmp_path / "quick.json"
    run = subprocess.run([sys.executable, "-m", "wary.cli", "bench", "--quick", "--out", str(out)], cwd=ROOT,
                         capture_output=True, text=True, timeout=420)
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
    cpu = result["sections"]["lockstep"]["figures"]["cpu_ms_per_tick"]
    assert {"sim", "policy", "safety", "arbiter"} <= set(cpu["services"]), cpu
    assert all(v > 0 for v in cpu["services"].values()) and cpu["value"] == sum(cpu["services"].values())
    # The floor's ceilings are what its docstring says they are, from its own parts: the
    # lockstep one from the serial chain at the contract's 5 Hz, the aggregate one from the
    # simulated seconds every core's fleet process covered in its wall seconds.
    floor = result["sections"]["floor"]["figures"]
    chain = sum(floor[f"{s}_ms"]["median"] for s in ("physics", "sensing", "policy", "arbiter"))
    assert floor["chain_ms"]["value"] == pytest.approx(chain)
    assert floor["lockstep_ceiling_x"]["value"] == pytest.approx(1000 / (5 * chain))
    fleet = floor["aggregate_ceiling_x"]
    assert fleet["processes"] == result["machine"]["cores"] and fleet["robots_each"] >= 2
    assert fleet["value"] == pytest.approx(fleet["sim_s"] / fleet["wall_s"], rel=0.01)
    assert floor["collisions"]["value"] == 0, "the stack's own code drove into an obstacle with no bus in the way"
    # The campaign beside the floor, as the campaign section's docstring defines each figure.
    campaign = result["sections"]["campaign"]["figures"]
    rtf = campaign["real_time_factor"]
    assert campaign["robot_ticks"]["value"] == rtf["runs"] * (result["plan"]["campaign_s"] * 5 + 1)
    assert campaign["floor_ratio"]["value"] == pytest.approx(rtf["value"] / fleet["value"])
    assert campaign["cpu_vs_floor"]["value"] == pytest.approx(
        campaign["cpu_ms_per_robot_tick"]["value"] / floor["fleet_ms_per_robot_tick"]["value"])
    assert all(campaign[f"ticking_ms.{s}"]["value"] > 0 for s in ("sim", "policy", "safety", "arbiter", "recorder"))
    assert campaign["ticking_vs_floor.policy"]["floor_ms"] == pytest.approx(floor["policy_ms"]["median"], abs=1e-3)


def test_profiling_scripts_run_and_report_each_figure():
    """wary/bench/profile/: the scripts behind docs/performance.md's in-process figures."""
    def script(name, *args):
        run = subprocess.run([sys.executable, "-m", f"wary.bench.profile.{name}", *args], cwd=ROOT,
                             capture_output=True, text=True, timeout=180)
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
        return run.stdout
    echo = script("echo_cost")
    assert "callback " in echo and "fifo " in echo and echo.count("us a message") == 2
    lockstep = script("lockstep_cpu", "4", "--only", "sim,policy,safety,arbiter")
    assert "x real time" in lockstep and all(f"  {s} " in lockstep for s in ("sim", "policy", "safety", "arbiter"))
    campaign = script("campaign_cost", "--duration", "2", "--runs", "2", "--workers", "2", "--fleets", "2")
    assert all(f"  {s} " in campaign for s in ("policy", "safety", "arbiter", "recorder"))
    assert "start-up " in campaign and "workers 2, fleet 2: 2 runs, 4 simulated s in" in campaign
    physics = script("physics_dt", "--seconds", "2", "--worlds", "turtlebot3_world", "--steps", "0.002,0.01")
    assert physics.splitlines()[0] == "3 runs of 2 simulated s a step, reference 2 ms", physics
    assert "    2 ms: " in physics and "path 0.000 m (max 0.000)" in physics and "   10 ms: " in physics


def test_a_policy_pass_with_kept_memory_maps_no_new_pages():
    """common/process.py: with glibc's defaults every batched pass maps its buffers afresh
    (thousands of page faults a pass); with the thresholds the services set, almost none."""
    run = subprocess.run([sys.executable, "-m", "wary.bench.profile.malloc_cost", "--rounds", "5"], cwd=ROOT,
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    faults = {"default": [], "kept": []}
    for line in run.stdout.splitlines():
        arm, rest = line.split(maxsplit=1)
        faults[arm].append(float(rest.split(": ")[1].split(" page faults")[0]))
    assert len(faults["default"]) == len(faults["kept"]) == 2, run.stdout
    assert min(faults["default"]) > 500 and max(faults["kept"]) < 100, run.stdout


def test_the_mutation_script_counts_a_targets_mutants():
    """wary/bench/mutation.py's full run is too slow for the suite; --list checks that cosmic-ray
    and the targets still fit together (a scratch copy, its session, the filters)."""
    run = subprocess.run([sys.executable, "-m", "wary.bench.mutation", "--list", "--only", "preprocess"],
                         cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    [line] = run.stdout.strip().splitlines()
    name, count, word = line.split()
    assert (name, word) == ("preprocess:", "mutants") and int(count) > 10, line
    bad = subprocess.run([sys.executable, "-m", "wary.bench.mutation", "--only", "nosuch"],
                         cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and bad.stderr.strip().splitlines() == [
        "error: unknown target(s) nosuch (known: decision, pairing, shield, risk, summarize, preprocess, sim-step, "
        "recorder)"], bad.stderr
