"""wary reproduce --quick end to end, in the teleop-like regime (the person-like expert drives
every demonstration), two repetitions at once: the report's tables show the seed's values
beside ours, every claim has a verdict, and the report can be rewritten from what is left."""
import json
import re

from wary import cli

SECTIONS = ("claims: verdicts", "phenomena appear", "Table 1", "Table 3", "Table 4", "Table 5", "Table 6", "The shield", "Table 7",
            "did not report", "Open question 1", "Open question 2", "Open question 3")
VERDICTS = {"reproduced", "not reproduced", "undecided"}


def test_quick_reproduction_writes_a_complete_report(tmp_path, capsys):
    out = tmp_path / "quick"
    assert cli.main(["reproduce", "--quick", "--regimes", "teleop-like", "--out", str(out)]) == 0
    # Its progress: a count of the repetitions' steps (and the system runs) that reached its end.
    progress = capsys.readouterr().err
    assert re.search(r"^wary reproduce: (\d+)/\1 steps \(100%\), .* elapsed, ETA 0:00", progress, re.M), progress[-2000:]
    report = (out / "report.md").read_text()
    m = json.loads((out / "metrics.json").read_text())

    assert m["repeats"] == 2 and m["regimes"] == ["teleop-like"]
    sections = re.split(r"^## ", report, flags=re.M)
    for heading in SECTIONS:
        section = next((s for s in sections if heading in s.splitlines()[0]), None)
        assert section is not None, f"no section for {heading}"
        lines = section.splitlines()
        # A table's header is the line above its |---| separator; a section may hold two tables.
        rows = [line for k, line in enumerate(lines) if line.startswith("| ")
                and not (k + 1 < len(lines) and lines[k + 1].startswith("|---"))]
        assert rows, f"{heading}: no table rows"
        for row in rows:   # every row has a measured number
            cells = [c.strip() for c in row.strip("|").split("|")][1:]
            assert any(re.search(r"\d", c) and not c.startswith("n/a") for c in cells), f"{heading}: {row}"
    # The seed's own numbers stand beside ours (Tables 1, 3, 5, 6 of the paper).
    for value in ("1113", "0.239", "99.8", "0.073", "0.192", "0.08"):
        assert value in report, value
    assert "QUICK" in report

    # The rows: the uniform labels and the ensemble, each beside the others, with verdicts.
    assert re.search(r"^\| uniform \| \d+", report, re.M) and re.search(r"^\| ensemble \| [\d.]+", report, re.M)
    # ... and compose.yaml's own u (README: `--uncertainty reference`) beside MC dropout.
    assert re.search(r"^\| reference \| [\d.]+", report, re.M)
    questions = m["questions"]["teleop-like"]
    assert len(questions) == 6 and {q["verdict"] for q in questions} <= VERDICTS
    claims = m["claims"]["teleop-like"]
    assert {c["verdict"] for c in claims} <= VERDICTS and len(claims) >= 12
    assert any(c["claim"].startswith("Table 6") and len(c["parts"]) == 5 for c in claims)
    reps = m["reps"]["teleop-like"]
    assert [r["index"] for r in reps] == [0, 1]
    # New demonstrations each repetition; the targeted DAgger adds dagger_s at 5 Hz.
    assert reps[0]["phase1"]["card"]["data_sha256"] != reps[1]["phase1"]["card"]["data_sha256"]
    for r in reps:
        assert 0.9 * 16 * 5 <= r["phase2.5"]["labels"] <= 16 * 5 + 2   # one more a drive: its spawn tick
        assert set(r["q2"]["sources"]) == {"mc", "novelty", "combined", "reference", "ensemble"}
        # Open question 1 at equal labels: as many chosen by u as drawn uniformly, a quarter of the
        # rollout's states (docs/study.md), so that the two arms are different choices.
        arms = r["q1"]["arms"]
        assert arms["uniform"]["labels"] == arms["highest u"]["labels"] == int(0.25 * r["q1"]["visited"]) > 0
        assert arms["uniform"]["held_out_mse"] != arms["highest u"]["held_out_mse"]
        assert r["q3"]["tau_h"] >= r["q3"]["tau_m"] > 0
        for run in r["runs"]:
            assert (out / run["recording"]).exists()
    assert set(m["system"]["shipped"]) == {"turtlebot3_world", "house"}
    # The shipped runs are labelled with the u they ran with: compose.yaml's `reference` (README).
    assert m["system"]["shipped_estimator"] == "reference"
    assert "(shield on, `--uncertainty reference`, as the runs recorded it)" in report
    for name in m["figures"]:
        assert (out / name).stat().st_size > 1000 and f"]({name})" in report

    # The report can be rewritten from what the run left behind.
    (out / "report.md").unlink()
    assert cli.main(["reproduce", "--report-only", "--out", str(out)]) == 0
    assert (out / "report.md").read_text() == report


def test_the_report_cites_the_seed_paper_by_title_and_nothing_outside_the_repository():
    # A clone has the report's code and the seed's numbers (wary/study/seed.py), not the paper:
    # the header names the paper by its title and cites no path outside the repository.
    from pathlib import Path

    from wary.report.tables import header

    root = Path(__file__).resolve().parents[1]
    m = json.loads((root / "docs/results/full/metrics.json").read_text())
    text = header(m)
    assert '"Uncertainty-Aware Imitation Learning for Safe Indoor Robot Navigation"' in text
    assert "../" not in text and "shared/" not in text, text
    for cited in re.findall(r"\b(?:wary|services|docs)/[\w/.]+\.(?:py|md)\b", text):
        assert (root / cited).is_file(), cited
    assert "../" not in json.dumps(m["seed_paper"]["source"])
