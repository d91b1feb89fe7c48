"""The held-out judge worlds (worlds/judge/): each loads by name in the real sim core, starts
the robot clear of everything, passes the generator's reachability check, is fair to a
LiDAR-only driver (nothing that can touch the hull hides below the scan plane), and the
scripted expert drives it; and no command that collects, trains or calibrates reaches them.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from common.contract import DEFAULT_WORLD, WORLDS
from navsim.core import Simulation
from navsim.world import WORLDS as NAMED_WORLDS
from navsim.world import WorldError, resolve_world
from services.expert.controller import ExpertParams
from services.expert.evaluate import run_one
from tests.conftest import ROOT
from worlds.generate import generate_world
from worlds.judge.build import problems, read_world, world_xml
from worlds.judge.parts import Scene, World

JUDGE = ("office", "cafeteria", "corridor", "warehouse", "thin")
FOLDER = ROOT / "worlds" / "judge"
SPAWN_CLEARANCE = 0.30      # m, what random_spawn asks of any start (services/sim/README.md)
HULL_TOP = 0.1515           # m, the Burger's hull box: centre 0.080, half height 0.0715
SCAN_PLANE = 0.171          # m, the LiDAR site
SCAN_MARGIN = 0.02          # m above the plane, so a pitching robot still sees it


def test_the_folder_holds_exactly_the_five_judge_worlds():
    assert sorted(p.stem for p in FOLDER.glob("*.xml")) == sorted(JUDGE)


@pytest.mark.parametrize("name", JUDGE)
def test_loads_by_name_in_the_sim_with_its_spawn_clear(name):
    path = FOLDER / f"{name}.xml"
    assert resolve_world(f"judge/{name}") == path == resolve_world(f"judge_{name}")
    sim = Simulation(f"judge/{name}")
    _, spawn, geoms = read_world(path)
    assert sim.pose() == pytest.approx(spawn[:3], abs=1e-3)
    assert sim.clearance() >= SPAWN_CLEARANCE
    assert len(geoms) >= 40        # a building, not a box


def test_an_unknown_judge_name_is_refused_naming_the_judge_worlds():
    with pytest.raises(WorldError, match=r"unknown world 'judge_attic'.*judge/office"):
        resolve_world("judge_attic")
    with pytest.raises(WorldError, match="does not exist"):
        resolve_world("judge/attic")


@pytest.mark.parametrize("name", JUDGE)
def test_passes_the_generators_reachability_and_spawn_checks(name):
    assert problems(FOLDER / f"{name}.xml") == []


@pytest.mark.parametrize("name", JUDGE)
def test_nothing_that_can_touch_the_hull_hides_below_the_scan_plane(name):
    _, _, geoms = read_world(FOLDER / f"{name}.xml")
    hidden = [g.name for g in geoms if g.bottom < HULL_TOP and g.z + g.size[-1] < SCAN_PLANE + SCAN_MARGIN]
    assert hidden == []


def test_the_committed_files_are_what_the_plans_write():
    from worlds.judge import plans

    assert [w.name for w in plans.WORLDS] == list(JUDGE)
    for world in plans.WORLDS:
        assert (FOLDER / f"{world.name}.xml").read_text() == world_xml(world), world.name


def _walled(tmp_path: Path, spawn, inner_room: bool) -> Path:
    s = Scene()
    s.outer_walls(3.0, 2.0)
    if inner_room:               # a closed room: its floor cannot be reached
        s.box("room", "wall", 0.5, -1.0, 2.0, -0.9, 1.0)
        s.box("room_top", "wall", 0.5, 0.9, 2.0, 1.0, 1.0)
        s.box("room_w", "wall", 0.5, -1.0, 0.6, 1.0, 1.0)
        s.box("room_e", "wall", 1.9, -1.0, 2.0, 1.0, 1.0)
    path = tmp_path / "walled.xml"
    path.write_text(world_xml(World("walled", ["a test world"], (3.0, 2.0), spawn, s.geoms)))
    return path


def test_the_check_finds_a_cut_off_room_and_a_spawn_against_a_wall(tmp_path):
    assert problems(_walled(tmp_path, (-1.5, 0.0, 0.0), inner_room=False)) == []
    found = problems(_walled(tmp_path, (-1.5, 0.0, 0.0), inner_room=True))
    assert len(found) == 1 and "cut off" in found[0]
    found = problems(_walled(tmp_path, (-2.6, 0.0, 0.0), inner_room=False))   # 0.25 m from the wall
    assert len(found) == 1 and "spawn (-2.6, 0.0)" in found[0]


@pytest.mark.parametrize("name", JUDGE)
def test_the_expert_drives_twenty_seconds_from_the_spawn_untouched(name):
    r = run_one(f"judge/{name}", seed=0, seconds=20.0, params=ExpertParams(), home=True)
    assert r.spawn == pytest.approx(read_world(FOLDER / f"{name}.xml")[1])
    assert r.collisions == 0, r.hit
    assert r.distance >= 2.0       # the expert cruises 0.15-0.18 m/s where it has room


# Where the judge may be named: the sim core's name resolver. A reporting command that drives
# the judge adds itself here with its reason; nothing that collects, trains, tunes or calibrates may.
MAY_NAME_THE_JUDGE = {"navsim/world.py": "resolves judge/NAME and judge_NAME to the file",
                      "wary/bench/uncertainty/driver_study.py": "reports the driver's u and familiarity there, "
                                                                "apart from the sets choices were made on"}
# A world by name, the folder, or the resolver's table; "judge" alone is a common word here.
JUDGE_REFERENCE = re.compile(rf"""judge[/_]({'|'.join(JUDGE)})\b|worlds[./]judge\b|JUDGE_WORLDS|/ *["']judge["']""")
MACHINE_READ = (".py", ".yaml", ".yml", ".json", ".toml")


def test_no_training_or_calibration_path_names_a_judge_world():
    files = [p for folder in ("common", "navpolicy", "navsim", "services", "wary", "models", "worlds")
             for p in (ROOT / folder).rglob("*") if p.suffix in MACHINE_READ and "judge" not in p.parts]
    files += [p for p in ROOT.iterdir() if p.suffix in MACHINE_READ]
    assert ROOT / "wary" / "calibrate.py" in files and ROOT / "worlds" / "generate.py" in files
    naming = sorted(str(p.relative_to(ROOT)) for p in files if JUDGE_REFERENCE.search(p.read_text()))
    assert naming == sorted(MAY_NAME_THE_JUDGE)
    # The lists the commands iterate over and their default stay the shipped worlds.
    assert not any("judge" in w for w in (*WORLDS, *NAMED_WORLDS, DEFAULT_WORLD))
    assert not any("judge" in generate_world(seed) for seed in range(3))


def test_the_build_command_checks_the_committed_files_and_refuses_a_bad_option():
    ok = subprocess.run([sys.executable, "-m", "worlds.judge.build", "--check"], cwd=ROOT,
                        capture_output=True, text=True, timeout=60)
    assert ok.returncode == 0 and ok.stderr == "", ok.stderr
    bad = subprocess.run([sys.executable, "-m", "worlds.judge.build", "--chek"], cwd=ROOT,
                         capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2 and len(bad.stderr.splitlines()) == 1 and "--chek" in bad.stderr
