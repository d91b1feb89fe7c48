"""Expert-labelled states (wary/states.py), and the mirrored drive that takes the training
world's circuit the other way round (the uncertainty benchmark's `clockwise` near shift)."""
import numpy as np

from common.robot import RANGE_MAX, RANGE_MIN
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN
from services.expert.controller import command_from_scan
from wary.states import expert_drive, mirror_scan

BEAMS = 360     # the LDS-01's beams over the full circle from angle 0 (CONTRACT.md, scan)


def test_a_mirrored_scan_reads_at_angle_a_what_the_scan_read_at_minus_a():
    ranges = np.arange(BEAMS, dtype=float)
    mirrored = mirror_scan(ranges)
    assert mirrored[0] == ranges[0] and mirrored[180] == ranges[180]     # straight ahead and behind
    assert mirrored[90] == ranges[270] and mirrored[1] == ranges[359]   # left <-> right


def test_the_expert_is_its_own_mirror_image_but_for_its_tie_break():
    scans, labels = expert_drive("turtlebot3_world", 3, 64)
    mirrored = np.array([command_from_scan(mirror_scan(r), ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX)
                         for r in scans])
    # The same speed and the turn reflected, except where its counter-clockwise tie-break acts
    # (the way ahead blocked: the turn, and the speed that depends on it, differ there).
    same = np.isclose(mirrored[:, 0], labels[:, 0], atol=1e-5) & np.isclose(mirrored[:, 1], -labels[:, 1], atol=1e-5)
    assert 0.5 <= same.mean() < 1.0, same.mean()


def test_a_mirrored_drive_goes_elsewhere_and_keeps_the_expert_s_own_labels():
    plain, _ = expert_drive("turtlebot3_world", 101, 150)
    scans, labels = expert_drive("turtlebot3_world", 101, 150, mirrored=True)
    assert np.array_equal(scans[0], plain[0])            # the same spawn and LiDAR seed
    assert not np.allclose(scans[-1], plain[-1], atol=0.05)
    expert = np.array([command_from_scan(r, ANGLE_MIN, ANGLE_INCREMENT, RANGE_MIN, RANGE_MAX) for r in scans])
    assert np.allclose(labels, expert, atol=1e-6)


def _with_box(tmp_path, pos: str) -> str:
    """turtlebot3_world with one box named as near shifts name theirs (shift_0) at `pos`."""
    from conftest import ROOT

    text = (ROOT / "worlds" / "turtlebot3_world.xml").read_text().replace(
        "</worldbody>", f'<geom name="shift_0" type="box" size="0.15 0.15 0.25" pos="{pos}"/>\n</worldbody>', 1)
    path = tmp_path / f"box-{pos.replace(' ', '_')}.xml"
    path.write_text(text)
    return str(path)


def test_a_drive_sees_an_added_obstacle_only_where_a_beam_hits_it(tmp_path):
    """reference_study's ceiling for near shifts rests on this: a state sees an added
    obstacle when a beam of its scan hit it within the LiDAR's range, and only then."""
    import mujoco

    from wary.bench.uncertainty.reference_study import sees_added

    # 0.6 m ahead of the spawn (-2, -0.5) facing +x: beam 0 (straight ahead) hits its near face.
    seen, hits = [], []
    ahead = _with_box(tmp_path, "-1.4 -0.5 0.25")
    scans, _ = expert_drive(ahead, 0, 3, spawn=(-2.0, -0.5, 0.0),
                            watch=lambda sim: (seen.append(sees_added(sim)), hits.append(sim.beam_hits())))
    geoms, distances = hits[0]
    model = mujoco.MjModel.from_xml_path(ahead)
    assert geoms[0] == mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "shift_0")
    assert abs(distances[0] - 0.45) < 0.05 and seen[0]
    finite = np.isfinite(scans[0])
    assert np.all(np.abs(scans[0][finite] - distances[finite]) < 0.05)   # the noise, nothing more
    # The same box lifted above the scan plane: no beam meets it, so no state sees it.
    seen.clear()
    expert_drive(_with_box(tmp_path, "-1.4 -0.5 2.0"), 0, 20, spawn=(-2.0, -0.5, 0.0),
                 watch=lambda sim: seen.append(sees_added(sim)))
    assert len(seen) == 20 and not any(seen)


def test_the_bounds_tell_a_ranking_term_that_cannot_rank_from_a_perfect_one():
    """reference_study's bounds: the true error with a perfect detector puts every unfamiliar
    state above every training-world one (AUROC 1 by definition) and ranks each set
    perfectly, so it meets every target; a ranking term of pure noise meets none of the
    ranking targets whatever the detector, and the step grid still scores all 378 steps."""
    from wary.bench.uncertainty.reference_study import POOL, bounds

    rng = np.random.default_rng(4)
    errors = {n: rng.uniform(0, 0.1 if n in ("id", "clockwise") else 1.0, 200) for n in POOL}
    noise = {n: (rng.uniform(0, 1, 200), rng.uniform(0, 0.5 if n in ("id", "clockwise") else 3.0, 200)) for n in POOL}
    rows = {(ranking.split(",")[0], detector.split(" ")[0]): points for ranking, detector, points in bounds(noise, errors)}
    assert len(rows[("the estimate", "the")]) == 378 and len(rows[("the true error", "the")]) == 378
    assert not any(p["spearman"] >= 0.6 or p["inside"] >= 0.4 for p in rows[("the estimate", "perfect")])
    best = max(rows[("the true error", "perfect")], key=lambda p: p["step"][0])   # the tallest flag
    assert best["far"] == 1.0 and best["near"] == 1.0 and best["inside"] > 0.999 and best["aurc"] < 1.5


def test_patch_novelty_scores_a_scans_least_familiar_arc_whatever_its_heading():
    """patch_novelty's detector: every arc of a taught scan is in the bank, at every heading, so
    a taught scan turned by any number of cells scores 0; one cell far off what any training
    scan holds makes the scan as novel as that cell's arc, however familiar the rest."""
    from wary.bench.uncertainty.patch_novelty import PatchNovelty, arcs

    ring = np.arange(6, dtype=np.float32)[None]
    assert arcs(ring, 3)[0, 4].tolist() == [4.0, 5.0, 0.0]            # round the ring
    assert arcs(ring, 3, stride=2).shape == (1, 3, 3)
    training = np.random.default_rng(2).uniform(0, 1, (5, 12)).astype(np.float32)
    patch = PatchNovelty(training, 3, grid=None)                       # every arc kept
    assert np.allclose(patch.distance(training), 0, atol=1e-3)
    assert np.allclose(patch.distance(np.roll(training, 5, axis=1)), 0, atol=1e-3)
    odd = training[:1].copy()
    odd[0, 4] = 10.0
    assert patch.distance(odd)[0] > 8.9                                # 10 against cells in [0, 1)
    assert len(PatchNovelty(np.concatenate([training, training + 1e-6]), 3).bank) == len(patch.bank)   # near-copies kept once


def test_the_study_scripts_refuse_to_write_over_their_model_and_end_an_interrupt_in_one_line(tmp_path):
    """reference_study and patch_novelty: --out naming the model file is refused in one line
    before any work (the model untouched); Ctrl-C while the states are driven ends with one
    line, status 130, and no report (it is written whole or not at all)."""
    import shutil
    import signal
    import subprocess
    import sys
    import time

    from conftest import ROOT

    model = tmp_path / "m.pt"
    shutil.copy(ROOT / "models" / "seed-phase2.5.pt", model)
    before = model.read_bytes()
    for script in ("reference_study", "patch_novelty"):
        done = subprocess.run([sys.executable, "-m", f"wary.bench.uncertainty.{script}", "--model", str(model),
                               "--out", str(model)], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and "is the model file" in done.stderr.strip().splitlines()[-1], done.stderr
        assert "Traceback" not in done.stderr and model.read_bytes() == before
        under = subprocess.run([sys.executable, "-m", f"wary.bench.uncertainty.{script}", "--model", str(model),
                                "--out", str(model / "report.md")], cwd=ROOT, capture_output=True, text=True, timeout=120)
        assert under.returncode == 2 and "is a file, not a folder" in under.stderr.strip().splitlines()[-1], under.stderr
    report = tmp_path / "report.md"
    # SIGINT as at a terminal: a pytest-xdist worker ignores it, and its children would inherit that.
    proc = subprocess.Popen([sys.executable, "-m", "wary.bench.uncertainty.patch_novelty", "--model", str(model),
                             "--out", str(report)], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(15)            # past the imports and the model's load: driving the first set (60 s and more)
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130 and err.strip().splitlines() == ["patch_novelty: interrupted: the report was not written"], err
    assert not report.exists() and not list(tmp_path.glob(".report.md*"))
