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


class LateWatch:
    """What a busy machine gives the soak's watch at an episode's end: the sim has already
    exited 0 when its last scan, its episode end and that scan's command are heard, after
    `silent` empty polls."""

    def __init__(self, silent: int, gone: dict | None = None):
        import math

        import numpy as np

        from common.messages import CMD_VEL, EPISODE, SCAN, pack_ranges

        scan = SCAN.encode({"seq": 100, "stamp": 20.0, "angle_min": 0.0, "angle_increment": 2 * math.pi / 360,
                            "range_min": 0.12, "range_max": 3.5, "ranges": pack_ranges(np.full(360, 2.0, np.float32))})
        end = EPISODE.encode({"event": "end", "stamp": 20.0, "world": "empty", "seed": 0, "reason": "duration"})
        cmd = CMD_VEL.encode({"seq": 100, "stamp": 20.0, "v": 0.1, "w": 0.0, "alpha": 1.0, "unc_level": "low",
                              "risk_level": "low", "reason": "ok", "v_policy": 0.1, "w_policy": 0.0})
        self.polls = [None] * silent + [("nav/t/scan", scan, 0.0), ("nav/t/episode", end, 0.0),
                                        ("nav/t/cmd_vel", cmd, 0.0)]
        self.procs, self.gone = {}, gone or {"sim": 0}

    def next_message(self, timeout):
        return self.polls.pop(0) if self.polls else None

    def exited(self):
        return self.gone

    def status(self, service, timeout=2.0):
        return {"rejected": 0}


def test_an_episode_ends_when_its_last_scan_and_command_are_heard_not_when_its_sim_exits():
    """The sim exits at --duration without waiting for its last scan's command, and a busy
    machine can hear that scan after the sim is gone: the soak counted 302 ticks of 303 (the
    last episode's last scan) when it stopped at the first empty 0.1 s poll after the exit."""
    import argparse
    import threading

    from common.progress import Progress
    from wary.soak import Soak

    for silent in (0, 3):
        soak = Soak(LateWatch(silent), None, [("empty", (0, 0, 0), 20.0)], argparse.Namespace(episode=20.0, seed=0),
                    Progress("soak", 20.0), threading.Event())
        assert soak.run_episode(0, 20.0) is None, "a sim that exited 0 at its duration is no failure"
        assert soak.counts["ticks"] == 1 and soak.counts["ok"] == 1, (silent, soak.counts)

    # Another service that exits at the sim's end is a failure, however late the messages come.
    soak = Soak(LateWatch(3, {"sim": 0, "arbiter": 1}), None, [("empty", (0, 0, 0), 20.0)],
                argparse.Namespace(episode=20.0, seed=0), Progress("soak", 20.0), threading.Event())
    assert soak.run_episode(0, 20.0) == "arbiter exited with status 1"
