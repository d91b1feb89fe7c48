"""wary collect: the expert drives a real stack (via the launcher) into real recordings."""
import json

from navpolicy.dataset import extract, load
from wary import cli
from wary.collect import spawn_plan


def test_spawn_plan_is_seeded_and_starts_at_the_given_pose():
    a = spawn_plan("turtlebot3_world", 3, seed=5, first="0,0,0")
    assert a == spawn_plan("turtlebot3_world", 3, seed=5, first="0,0,0")
    assert a[0] == {"spawn": "0,0,0", "sim_seed": 5} and [r["sim_seed"] for r in a] == [5, 6, 7]
    assert a[1]["spawn"] != a[2]["spawn"] != spawn_plan("turtlebot3_world", 3, seed=6)[2]["spawn"]


def test_collect_two_spawns_gives_one_labelled_recording_each(tmp_path):
    out = tmp_path / "demo"
    assert cli.main(["collect", "--world", "turtlebot3_world", "--duration", "3", "--spawns", "2",
                     "--seed", "4", "--out", str(out)]) == 0
    record = json.loads((out / "collect.json").read_text())
    assert [r["samples"] for r in record["runs"]] == [16, 16] and record["samples"] == 32
    assert record["command"].startswith("wary ")
    for k, _run in enumerate(record["runs"]):
        data = extract(out / f"run-{k:02d}" / "run.mcap", cache=None)
        assert len(data) == 16 and data.report.dropped == {} and data.seq.tolist() == list(range(16))
    assert len(load([out], cache=None)) == 32   # the folder stands for its recordings
    assert not list(out.glob(".run-*"))
