"""`wary soak` in the suite: one simulated minute, one 20 s episode in each world at a
random spawn (a lockstep stack runs tens of times faster than real time here, so this takes
well under a minute of wall clock; the simulated hour is run outside the suite, figures in
docs/reliability.md)."""
import json
import subprocess
import sys

from tests.conftest import ROOT


def test_soak_one_simulated_minute_through_the_three_worlds(tmp_path):
    done = subprocess.run([sys.executable, "-m", "wary.cli", "soak", "--minutes", "1", "--episode", "20",
                           "--seed", "3", "--robot", "soaktest", "--out", str(tmp_path)],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    [run] = [p for p in tmp_path.iterdir() if p.is_dir()]
    f = json.loads((run / "soak.json").read_text())
    assert f["episodes"] == 3 and f["failure"] is None
    assert f["ticks"] == 3 * 101, "each 20 s episode: scans at 0.0, 0.2, ... 20.0 s"
    assert f["ok"] == f["ticks"] and f["stale"] == f["invalid"] == f["undecodable"] == 0
    assert all(r == 0 for r in f["rejected"].values()), f["rejected"]
    assert all(code == 0 for code in f["exit_codes"].values()), f["exit_codes"]
    assert set(f["rss_mib_start"]) == set(f["rss_mib_end"]) and "sim" in f["rss_mib_end"]
    for line in ("ticks 303", "RSS start MiB", "stale 0"):
        assert line in done.stdout
    # It went through the three worlds.
    assert "episode 3/3: turtlebot3_world" in done.stdout and "episode 2/3: house" in done.stdout
