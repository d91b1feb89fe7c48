"""`wary up --config FILE.yaml`: services' options by field name from a parameters file, checked
by each service's config before anything starts, and the effective configuration kept in the
run folder and in the recording's metadata (issue 13)."""
from __future__ import annotations

import json

import pytest

from common.recording import read_messages, read_metadata
from tests.test_up import only_run, wary_up


def test_a_config_file_sets_services_options_and_is_kept_with_the_run(tmp_path):
    config = tmp_path / "fast.yaml"
    config.write_text("# a faster sim, a slower arbiter, the seed's risk profile\n"
                      "sim: {rate: 10}\narbiter: {deadline: 0.4}\nsafety: {risk_profile: paper}\n")
    runs = tmp_path / "runs"
    done = wary_up(runs, "--lockstep", "--duration", "2", "--robot", "upcfg", "--skip", "trainer,expert",
                   "--config", str(config))
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]
    run = only_run(runs)
    # 10 Hz for 2 simulated s: twice the ticks of the default 5 Hz (11).
    assert json.loads((run / "summary.json").read_text())["figures"]["ticks"] == 21
    risks = [r.decode() for r in read_messages(run / "run.mcap", "nav/upcfg/risk")]
    assert risks and {r["profile"] for r in risks} == {"paper"}
    arbiter = next(line for line in done.stdout.splitlines() if line.startswith("arbiter | $ "))
    # The file's deadline, once: not also lockstep's 0.5 s.
    assert arbiter.count("--deadline") == 1 and "--deadline=0.4" in arbiter, arbiter
    effective = json.loads((run / "config.json").read_text())
    commands = {c[2].split(".")[1]: c for c in effective["services"]}
    assert "--rate=10.0" in commands["sim"] and "--risk-profile=paper" in commands["safety"]
    meta = dict(read_metadata(run / "run.mcap"))["wary.config"]
    assert meta["services"] == effective["services"] and meta["seeds"] == {"sim": 0, "policy": 0}


@pytest.mark.parametrize("text, says", [
    ("arbiter: {nosuch: 1}\n", "arbiter: unknown key 'nosuch' (known: deadline, mode, matrix, shield, recovery, stuck_after, fleet)"),
    ("arbiter: {deadline: -1}\n", "arbiter: --deadline must be a positive number"),
    ("arbiter: {matrix: /nonexistent.yaml}\n", "arbiter: --matrix /nonexistent.yaml"),
    ("safety: {risk_profile: [a, b]}\n", "safety: risk_profile must be str, got ['a', 'b']"),
    ("- sim\n", "a map of service names"),
    ("nosuch: {rate: 1}\n", "unknown service 'nosuch'"),
    ("sim: {rate: 10\n", "not YAML"),
])
def test_a_bad_config_file_is_one_line_before_anything_starts(tmp_path, text, says):
    config = tmp_path / "bad.yaml"
    config.write_text(text)
    runs = tmp_path / "runs"
    done = wary_up(runs, "--lockstep", "--config", str(config), timeout=120)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and says in lines[0], done.stderr
    assert "$ " not in done.stdout and not runs.exists()


def test_option_names_the_old_spelling_are_read_with_one_deprecation_line(tmp_path, capsys):
    from wary.up import config_options

    old, new = tmp_path / "old.yaml", tmp_path / "new.yaml"
    old.write_text("sim: {rate: 10, cmd-timeout: 0.4}\nsafety: {risk-profile: paper}\nrecorder: {keys: [a/**, b/**]}\n")
    new.write_text("sim: {rate: 10, cmd_timeout: 0.4}\nsafety: {risk_profile: paper}\nrecorder: {keys: [a/**, b/**]}\n")
    assert config_options(str(old)) == config_options(str(new)) == {
        "sim": ("--rate=10.0", "--cmd-timeout=0.4"), "safety": ("--risk-profile=paper",),
        "recorder": ("--keys=a/**", "--keys=b/**")}
    assert capsys.readouterr().err == (f"wary up: warning: --config {old}: option names (cmd-timeout, risk-profile) "
                                       "are deprecated, write field names (cmd_timeout, risk_profile)\n")
