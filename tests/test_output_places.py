"""What a command writes, and where (docs/cli.md, "Output places" and "No command writes over
its inputs"): never a shipped model nor a file it reads; an output that exists only with
--overwrite; a collect folder only when the same arguments made it (then resumed); and one
rule for places: missing parent folders are made, an unwritable place is one line, exit 2.

The expected statuses and words are docs/cli.md's, not read from the code under test."""
from __future__ import annotations

import json
import signal

from navpolicy.modelcard import DEFAULT_MODEL
from tests.test_cli_errors import USAGE, demonstrations, one_error_line, sha256, wary
from tests.test_interrupts import interrupt, recording_grew, start, wait_for

SHIPPED_SHA256 = {line.split()[1]: line.split()[0]
                  for line in (DEFAULT_MODEL.parent / "SHA256SUMS").read_text().splitlines() if line}


def test_train_replaces_an_existing_model_only_with_overwrite(tmp_path, capsys):
    recording = demonstrations(tmp_path / "demos" / "run.mcap")
    out = tmp_path / "mine.pt"
    out.write_bytes(b"a model of the user's")
    argv = ["train", recording, "--out", out, "--epochs", "1", "--no-reference", "--cache", tmp_path / "cache"]
    code, lines = wary(capsys, *argv)
    line = one_error_line(lines, "train")
    assert code == USAGE and str(out) in line and "--overwrite" in line, line
    assert out.read_bytes() == b"a model of the user's"
    code, _ = wary(capsys, *argv, "--overwrite")
    assert code == 0 and out.read_bytes()[:2] == b"PK"      # a model file (a torch zip) in its place


def test_no_command_writes_over_the_shipped_model(tmp_path, capsys):
    """Through a symbolic link, so that the old code (which replaced the link) could not harm
    the checkout's model while this test showed it wrong."""
    recording = demonstrations(tmp_path / "demos" / "run.mcap")
    link = tmp_path / "driver.pt"
    link.symlink_to(DEFAULT_MODEL)
    code, lines = wary(capsys, "train", recording, "--out", link, "--epochs", "1", "--overwrite",
                       "--cache", tmp_path / "cache")
    assert code == USAGE and str(link) in one_error_line(lines, "train")
    # docs/training.md's old example: the round's model over the network it took its reference from.
    code, lines = wary(capsys, "dagger", "--data", tmp_path / "demos", "--out", tmp_path / "d", "--final", link,
                       "--epochs", "1", "--duration", "1", "--overwrite", "--cache", tmp_path / "cache")
    line = one_error_line(lines, "dagger")
    assert code == USAGE and "--final" in line and str(link) in line, line
    assert link.is_symlink() and sha256(DEFAULT_MODEL) == SHIPPED_SHA256["driver.pt"]
    assert not (tmp_path / "d").exists()


def test_wary_up_calls_the_default_model_shipped_only_when_its_hash_is_the_shipped_one(tmp_path, monkeypatch):
    from navpolicy import modelcard
    from wary.stack import StackConfig
    from wary.stack.launch import RunResult
    from wary.up import what_ran

    def model_row() -> str:
        result = RunResult(tmp_path, {}, {}, None, None, 1.0)
        return dict(what_ran(StackConfig(), tmp_path / "run", result))["model"]

    # models/README.md: the driver is the model wary up runs when given none.
    assert model_row() == "models/driver.pt (shipped)"
    # A list that ships another driver.pt: the file here is then not the shipped one (as after
    # a command wrote over it).
    sums = tmp_path / "SHA256SUMS"
    sums.write_text(f"{'0' * 64}  driver.pt\n")
    monkeypatch.setattr(modelcard, "SHIPPED_SUMS", sums)
    assert "(shipped)" not in model_row() and "NOT the shipped model" in model_row()


def test_dagger_writes_its_rounds_neither_into_nor_over_its_data_folder(tmp_path, capsys):
    demos = tmp_path / "demos"
    recording = demonstrations(demos / "run-00" / "run.mcap")
    before = sorted(p.name for p in demos.rglob("*"))
    for out in (demos, demos / "dagger"):
        code, lines = wary(capsys, "dagger", "--data", demos, "--out", out, "--epochs", "1", "--duration", "1",
                           "--cache", tmp_path / "cache")
        line = one_error_line(lines, "dagger")
        assert code == USAGE and str(demos) in line and "--out" in line, line
    assert sorted(p.name for p in demos.rglob("*")) == before and sha256(recording)


def collect(capsys, out, *argv) -> tuple[int, list[str]]:
    return wary(capsys, "collect", "--duration", "1", "--out", out, *argv)


def test_collect_resumes_its_own_folder_and_refuses_any_other(tmp_path, capsys):
    out = tmp_path / "D"
    assert collect(capsys, out, "--spawns", "2")[0] == 0
    first = json.loads((out / "collect.json").read_text())
    mine = out / "run-00" / "mine.txt"
    mine.write_text("the user's notes")
    # Other arguments into it: refused, nothing touched (the old collect left run-01 beside the new run-00).
    code, lines = collect(capsys, out, "--spawns", "1")
    assert code == USAGE and "--spawns 2" in one_error_line(lines, "collect")
    assert json.loads((out / "collect.json").read_text()) == first and mine.read_text() == "the user's notes"
    # The same arguments: resumed; its whole runs are kept as they were.
    recordings = {k: sha256(out / f"run-{k:02d}" / "run.mcap") for k in range(2)}
    assert collect(capsys, out, "--spawns", "2")[0] == 0
    again = json.loads((out / "collect.json").read_text())
    assert again["samples"] == first["samples"] and len(again["runs"]) == 2
    assert {k: sha256(out / f"run-{k:02d}" / "run.mcap") for k in range(2)} == recordings
    assert mine.read_text() == "the user's notes"
    # A folder that holds anything else: refused.
    (tmp_path / "E").mkdir()
    (tmp_path / "E" / "notes.txt").write_text("x")
    code, lines = collect(capsys, tmp_path / "E")
    assert code == USAGE and "not empty" in one_error_line(lines, "collect")
    assert [p.name for p in (tmp_path / "E").iterdir()] == ["notes.txt"]


def test_collect_resumes_where_an_interrupted_one_stopped_and_never_deletes_a_users_file(tmp_path, capsys):
    """Ctrl-C in the second of two runs (docs/cli.md: collect.json then says "interrupted":
    true), then the same command: the whole run is kept, the cut one made again; a file of
    the user's in the cut run's folder is named and kept, the resume refused."""
    out = tmp_path / "D"
    argv = ["--duration", "20", "--spawns", "2", "--out", out]
    proc, _, err = start(tmp_path, "collect", *argv)
    wait_for(proc, recording_grew(out / "run-01" / "run.mcap"), "the second run's messages")
    assert interrupt(proc, signal.SIGINT, err)[0] == 130
    assert json.loads((out / "collect.json").read_text())["interrupted"] is True
    kept = sha256(out / "run-00" / "run.mcap")
    mine = out / "run-01" / "mine.txt"
    mine.write_text("the user's")
    code, lines = wary(capsys, "collect", *argv)
    assert code == USAGE and "run-01/mine.txt" in one_error_line(lines, "collect") and mine.exists()
    mine.unlink()
    assert wary(capsys, "collect", *argv)[0] == 0
    done = json.loads((out / "collect.json").read_text())
    assert done["interrupted"] is False and len(done["runs"]) == 2 and min(r["samples"] for r in done["runs"]) > 0
    assert sha256(out / "run-00" / "run.mcap") == kept
    assert json.loads((out / "run-01" / "summary.json").read_text()).get("interrupted") is not True


def test_every_command_makes_the_missing_folders_of_its_output_place(tmp_path, capsys):
    recording = demonstrations(tmp_path / "rec.mcap")
    for argv, made in (
            (["replay", recording, "--save", tmp_path / "a" / "b" / "x.rrd"], tmp_path / "a" / "b" / "x.rrd"),
            (["export", recording, "--foxglove", tmp_path / "c" / "d" / "x.mcap"], tmp_path / "c" / "d" / "x.mcap"),
            (["export", recording, "--rosbag2", tmp_path / "e" / "bag"], tmp_path / "e" / "bag" / "metadata.yaml"),
            (["train", recording, "--out", tmp_path / "f" / "m.pt", "--epochs", "1", "--no-reference",
              "--cache", tmp_path / "cache"], tmp_path / "f" / "m.pt")):
        code, lines = wary(capsys, *argv)
        assert code == 0 and made.is_file(), (argv[0], lines)


def test_a_place_that_takes_no_file_is_one_line_naming_it(tmp_path, capsys):
    recording = demonstrations(tmp_path / "rec.mcap")
    for argv in (["collect", "--duration", "1", "--out", "/proc/x"],
                 ["train", recording, "--out", "/proc/x.pt"],
                 ["export", recording, "--foxglove", "/proc/x.mcap"],
                 ["replay", recording, "--save", "/proc/x.rrd"]):
        code, lines = wary(capsys, *argv)
        line = one_error_line(lines, argv[0])
        assert code == USAGE and "/proc" in line and "MiB" not in line and "writable" in line, line
