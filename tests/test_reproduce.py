"""wary reproduce --quick end to end: the report, its tables and metrics.json are all there and filled."""
import json
import re

from wary import cli

TABLE_HEADINGS = ("Table 1", "Table 3", "Table 5", "Table 6", "Table 7", "Table 4",
                  "did not report", "Open question 1", "Open question 2", "Open question 3")


def test_quick_reproduction_writes_a_complete_report(tmp_path):
    out = tmp_path / "quick"
    assert cli.main(["reproduce", "--quick", "--out", str(out)]) == 0
    report = (out / "report.md").read_text()
    m = json.loads((out / "metrics.json").read_text())

    sections = re.split(r"^## ", report, flags=re.M)
    for heading in TABLE_HEADINGS:
        section = next((s for s in sections if heading in s.splitlines()[0]), None)
        assert section is not None, f"no section for {heading}"
        rows = [line for line in section.splitlines() if line.startswith("| ") and "---" not in line][1:]
        assert rows, f"{heading}: no table rows"
        for row in rows:   # every row has a measured number, not only n/a
            cells = [c.strip() for c in row.strip("|").split("|")][1:]
            assert any(re.search(r"\d", c) and not c.startswith("n/a") for c in cells), f"{heading}: {row}"

    assert "QUICK" in report
    for key in ("phase1", "phase2", "phase2.5", "multi_env", "ablation", "system", "q1", "q2", "q3", "seeds"):
        assert key in m, key
    assert m["phase1"]["card"]["parameters"] == 187_202
    assert set(m["multi_env"]) == {"empty", "house", "turtlebot3_world"}
    assert len(m["ablation"]) == 5
    assert set(m["q1"]["arms"]) == {"uncertainty", "uniform", "all"}
    assert set(m["q2"]["sources"]) == {"mc_dropout", "ensemble"}
    assert m["q3"]["tau_h"] > m["q3"]["tau_m"] > 0
    for name in m["figures"]:
        assert (out / name).stat().st_size > 1000 and f"]({name})" in report
    for run in m["phase2"]["runs"] + m["multi_env"]["house"]["runs"]:
        assert (out / run["recording"]).exists()

    # The report can be rewritten from what the run left behind.
    (out / "report.md").unlink()
    assert cli.main(["reproduce", "--report-only", "--out", str(out)]) == 0
    assert (out / "report.md").read_text() == report
