"""`wary calibrate --quick`: the uncertainty benchmark end to end on the seed's one-world model
(models/seed-phase2.5.pt, the model the README's uncertainty claims are about; the pretrained
driver's are tests/test_pretrain.py's and docs/driver.md's).

The expected figures are the README's claims at the margin the quick sets (200 states each)
allow: the seed's MC u does not tell the house or the empty world from the training world
(AUROC below 0.5), the stack's combined u does (above 0.9), and it flags every corrupted
sensor the README lists."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_quick_benchmark_writes_its_report_and_holds_the_readme_claims(tmp_path):
    done = subprocess.run([sys.executable, "-m", "wary.cli", "calibrate", "--quick", "--out", str(tmp_path),
                           "--model", str(ROOT / "models" / "seed-phase2.5.pt")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    report = json.loads((tmp_path / "calibrate.json").read_text())
    est = report["estimators"]
    assert set(est) == {"mc", "novelty", "combined", "reference"}       # the shipped file holds a reference
    assert set(report["states"]) == {"train", "id", "clockwise", "house", "empty", "indoor_0", "noise5", "dropped",
                                     "occluded", "stuck"}
    # The near shift: whole runs never trained on against the training runs' own states. The
    # policy errs more off its training runs, and the stack's u tells them apart above chance.
    assert report["mean_error"]["id"] > report["mean_error"]["train"]
    assert est["combined"]["auroc"]["held-out run"] > 0.6
    for name in ("house", "empty"):
        assert est["mc"]["auroc"][name] < 0.5 and est["combined"]["auroc"][name] > 0.9
    for name in ("noise5", "dropped", "occluded", "stuck"):
        assert est["combined"]["auroc"][name] > 0.9
    # Unfamiliar worlds get the higher mean u under the stack's estimator.
    assert est["combined"]["mean_u"]["house"] > est["combined"]["mean_u"]["id"]
    # docs/uncertainty.md: inside the unfamiliar house only the learned estimate ranks the
    # policy's errors (reference 0.57, combined -0.22 on the full sets).
    assert est["reference"]["spearman_per_set"]["house"] > 0.3
    assert est["reference"]["spearman_per_set"]["house"] > est["combined"]["spearman_per_set"]["house"] + 0.3
    for png in ("roc.png", "risk_coverage.png", "reliability.png"):
        assert (tmp_path / png).stat().st_size > 10_000
    assert "| combined |" in (tmp_path / "report.md").read_text()
    # The shipped file's conformal bands: shown per set, coverage in the training world near
    # 90% (quick: 200 states, two runs, so a wide margin), and lower in the house, not hidden.
    bands = report["conformal"]["mc"]
    assert set(bands) == set(report["states"]) and 0.8 < bands["id"]["v"] <= 1 and 0.8 < bands["id"]["w"] <= 1
    assert bands["house"]["w"] < bands["id"]["w"] and bands["id"]["width_w"] > 0
    assert "Conformal 90% bands of the mc command" in (tmp_path / "report.md").read_text()


def test_a_model_without_a_reference_is_refused_in_one_line(tmp_path):
    import torch

    from navpolicy.modelfile import save_model
    from navpolicy.network import PolicyNet
    torch.manual_seed(0)
    save_model(tmp_path / "plain.pt", PolicyNet(), {"name": "plain", "data": {}, "metrics": {}, "command": "pytest"})
    done = subprocess.run([sys.executable, "-m", "wary.cli", "calibrate", "--quick", "--model",
                           str(tmp_path / "plain.pt"), "--out", str(tmp_path / "out")],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    [line] = done.stderr.strip().splitlines()
    assert "no novelty reference" in line and "wary train" in line
