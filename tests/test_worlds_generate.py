"""The indoor world generator: seeded and deterministic, worlds the real sim loads, doorways
0.5-0.8 m wide measured from the MJCF, every room reachable for a 0.2 m wide robot.

The geometry checks parse the MJCF here with ElementTree and rasterise it on a grid of their
own; nothing of the generator but its two entry points is used.
"""
from __future__ import annotations

import math
import subprocess
import sys
import xml.etree.ElementTree as ET
from collections import deque

import numpy as np
import pytest

from common import robot as tb3
from navsim.core import ANGLE_INCREMENT, ANGLE_MIN, Simulation, random_spawn
from services.expert.controller import command_from_scan
from tests.conftest import ROOT
from worlds.generate import generate_world, write_world
from worlds.params import IndoorParams

# One worker runs the whole module (pytest-xdist, --dist loadgroup):
# its worlds are generated once, by the module's fixture.
pytestmark = pytest.mark.xdist_group("worlds_generate")

SEEDS = range(10)
DOOR_MIN, DOOR_MAX = 0.5, 0.8        # m, issue 14
ROBOT_HALF_WIDTH = 0.10              # m, a 0.2 m wide robot
HULL_HEIGHT = 0.19                   # m; geoms wholly above it cannot touch the Burger
SPAWN_CLEARANCE = 0.30               # m
CELL = 0.05                          # m


@pytest.fixture(scope="module")
def world_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("indoor")
    return {seed: write_world(seed, folder / f"indoor_{seed}.xml") for seed in SEEDS}


# -- the MJCF, read independently ---------------------------------------------------------

def parse(text: str) -> tuple[list[dict], tuple[float, float, float]]:
    root = ET.fromstring(text)
    spawn = tuple(float(v) for v in root.find("custom/numeric[@name='spawn']").get("data").split())
    geoms = []
    for g in root.find("worldbody").iter("geom"):
        if g.get("type") == "plane":
            continue
        quat = [float(v) for v in g.get("quat", "1 0 0 0").split()]
        assert quat[1] == quat[2] == 0, f"{g.get('name')} is tilted: {quat}"
        geoms.append({"name": g.get("name"), "type": g.get("type"),
                      "pos": np.array([float(v) for v in g.get("pos").split()]),
                      "size": np.array([float(v) for v in g.get("size").split()]),
                      "yaw": 2 * math.atan2(quat[3], quat[0])})
    return geoms, spawn


def distance_field(geoms: list[dict], xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """Distance from each grid point to the nearest geom footprint (negative inside)."""
    px, py = np.meshgrid(xs, ys, indexing="ij")
    field = np.full(px.shape, np.inf)
    for g in geoms:
        dx, dy = px - g["pos"][0], py - g["pos"][1]
        if g["type"] == "cylinder":
            d = np.sqrt(dx ** 2 + dy ** 2) - g["size"][0]
        else:
            c, s = math.cos(g["yaw"]), math.sin(g["yaw"])
            u, v = np.abs(c * dx + s * dy) - g["size"][0], np.abs(-s * dx + c * dy) - g["size"][1]
            outside = np.sqrt(np.clip(u, 0, None) ** 2 + np.clip(v, 0, None) ** 2)
            d = np.where((u <= 0) & (v <= 0), np.maximum(u, v), outside)
        field = np.minimum(field, d)
    return field


def low_enough(g: dict) -> bool:
    half_height = g["size"][2] if g["type"] == "box" else g["size"][1]
    return g["pos"][2] - half_height < HULL_HEIGHT


def doorways(geoms: list[dict]) -> list[dict]:
    """Each doorway from its two jambs: width between their inner faces, midpoint, normal."""
    jambs = {}
    for g in geoms:
        if g["name"].startswith("door_frame_"):
            door, side = g["name"].rsplit("_", 1)
            jambs.setdefault(door, {})[side] = g
    doors = []
    for name, pair in sorted(jambs.items()):
        assert set(pair) == {"a", "b"}, f"{name} has jambs {sorted(pair)}"
        a, b = pair["a"], pair["b"]
        along = int(np.argmax(np.abs(a["pos"][:2] - b["pos"][:2])))
        width = abs(a["pos"][along] - b["pos"][along]) - a["size"][along] - b["size"][along]
        normal = np.zeros(2)
        normal[1 - along] = 1.0
        doors.append({"name": name, "width": width, "mid": (a["pos"][:2] + b["pos"][:2]) / 2,
                      "normal": normal, "along": along, "jambs": (a, b)})
    return doors


def components(free: np.ndarray) -> np.ndarray:
    """4-connected labels of the free cells (0 = blocked)."""
    labels = np.zeros(free.shape, int)
    count = 0
    for start in map(tuple, np.argwhere(free)):
        if labels[start]:
            continue
        count += 1
        labels[start] = count
        queue = deque([start])
        while queue:
            i, j = queue.popleft()
            for a, b in ((i + 1, j), (i - 1, j), (i, j + 1), (i, j - 1)):
                if 0 <= a < free.shape[0] and 0 <= b < free.shape[1] and free[a, b] and not labels[a, b]:
                    labels[a, b] = count
                    queue.append((a, b))
    return labels


class Floor:
    """The world on a CELL grid: rooms (doorways closed) and what the robot can reach."""

    def __init__(self, text: str):
        self.geoms, self.spawn = parse(text)
        self.doors = doorways(self.geoms)
        walls = [g for g in self.geoms if g["name"].startswith(("wall_", "door_frame_"))]
        # A doorway closed by a box filling the gap between its jambs.
        plugs = []
        for door in self.doors:
            a, b = door["jambs"]
            size = a["size"].copy()
            size[door["along"]] = door["width"] / 2
            plugs.append({"name": door["name"], "type": "box", "pos": (a["pos"] + b["pos"]) / 2,
                          "size": size, "yaw": 0.0})
        corners = np.array([[g["pos"][0] + sx * g["size"][0], g["pos"][1] + sy * g["size"][1]]
                            for g in walls for sx in (-1, 1) for sy in (-1, 1)])
        low, high = corners.min(axis=0), corners.max(axis=0)
        self.xs = np.arange(low[0] + CELL / 2, high[0], CELL)
        self.ys = np.arange(low[1] + CELL / 2, high[1], CELL)
        self.rooms = components(distance_field(walls + plugs, self.xs, self.ys) > CELL / 2)
        hit = [g for g in self.geoms if low_enough(g)]
        reachable = components(distance_field(hit, self.xs, self.ys) > ROBOT_HALF_WIDTH)
        start = self.cell(self.spawn[:2])
        assert reachable[start], f"spawn {self.spawn} is not free for a 0.2 m robot"
        self.reached = reachable == reachable[start]

    def cell(self, point) -> tuple[int, int]:
        return int(np.abs(self.xs - point[0]).argmin()), int(np.abs(self.ys - point[1]).argmin())


# -- tests --------------------------------------------------------------------------------

def test_same_seed_same_bytes_and_seeds_differ():
    assert generate_world(7) == generate_world(7)
    assert len({generate_world(seed) for seed in SEEDS}) == len(SEEDS)


def test_a_one_room_world_has_no_doorway_and_is_written(tmp_path):
    # IndoorParams allows rooms=(1, 1): an open hall, no inner wall, so no doorway (the
    # summary comment once asked for the narrowest of none and raised).
    path = write_world(3, tmp_path / "hall.xml", IndoorParams(rooms=(1, 1), width=(7.0, 8.0)))
    assert "0 doorways," in path.read_text()
    assert Simulation(str(path)).clearance() >= SPAWN_CLEARANCE


@pytest.mark.parametrize("seed", SEEDS)
def test_world_loads_in_the_sim_with_a_clear_spawn(world_files, seed):
    path = str(world_files[seed])
    sim = Simulation(path)  # raises SpawnError for a spawn inside an obstacle
    assert sim.clearance() >= SPAWN_CLEARANCE
    assert sim.spawn == parse(world_files[seed].read_text())[1]
    pose = random_spawn(path, np.random.default_rng(0))
    assert Simulation(path, spawn=pose).clearance() >= SPAWN_CLEARANCE


@pytest.mark.parametrize("seed", SEEDS)
def test_doorways_and_reachable_rooms(world_files, seed):
    floor = Floor(world_files[seed].read_text())
    assert floor.doors, "no doorway"
    for door in floor.doors:
        assert DOOR_MIN - 1e-6 <= door["width"] <= DOOR_MAX + 1e-6, (door["name"], door["width"])
    rooms = range(1, floor.rooms.max() + 1)
    # 2-5 rooms, and a corridor on top of them in some worlds.
    assert 2 <= len(rooms) <= 6, len(rooms)
    # From a doorway's middle to the floor either side: half the jamb's depth (the 0.1 m
    # wall and 0.02 m proud), half the robot, a cell.
    step = 0.05 + 0.02 + ROBOT_HALF_WIDTH + CELL
    for door in floor.doors:
        # Each doorway joins two different rooms, and the robot can stand in it.
        sides = {floor.rooms[floor.cell(door["mid"] + sign * step * door["normal"])] for sign in (-1, 1)}
        assert len(sides) == 2 and 0 not in sides, (door["name"], sides)
        assert floor.reached[floor.cell(door["mid"])], f"{door['name']} is blocked"
    for room in rooms:
        assert (floor.reached & (floor.rooms == room)).any(), f"room {room} cannot be reached"


def test_names_say_what_each_geom_is(world_files):
    kinds = ("wall_", "door_frame_", "box_", "cylinder_", "table_")
    for path in world_files.values():
        geoms, _ = parse(path.read_text())
        names = [g["name"] for g in geoms]
        assert len(set(names)) == len(names)
        assert all(name.startswith(kinds) for name in names), names
        for g in geoms:
            if g["name"].startswith("table_") and g["name"].endswith("_top"):
                # A top the robot drives under: it must be above the hull.
                assert g["pos"][2] - g["size"][2] >= 0.7
            if "_leg_" in g["name"]:
                assert g["type"] == "cylinder" and g["size"][0] == pytest.approx(0.02)


def test_the_expert_drives_a_generated_world_without_contact(world_files):
    for seed in (0, 1):
        sim = Simulation(str(world_files[seed]), seed=seed)
        hits, distance, last = [], 0.0, sim.pose()
        for _ in range(300):   # 60 s at 5 Hz
            v, w = command_from_scan(sim.scan(), ANGLE_MIN, ANGLE_INCREMENT, tb3.RANGE_MIN, tb3.RANGE_MAX)
            hits += sim.step(v, w)
            pose = sim.pose()
            distance += math.dist(pose[:2], last[:2])
            last = pose
        assert not hits and distance > 2.0, (seed, hits, distance)


def run_cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "worlds.generate", *args], cwd=ROOT,
                          capture_output=True, text=True, timeout=60)


def test_cli_writes_the_seeds_files(tmp_path):
    done = run_cli("--seed", "3", "--count", "2", "--out", str(tmp_path / "out"))
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == ["indoor_3.xml", "indoor_4.xml"]
    # Another process, the same bytes.
    assert (tmp_path / "out" / "indoor_4.xml").read_text() == generate_world(4)
    help_text = run_cli("--help").stdout
    assert "door_width" in help_text and "--count" in help_text


@pytest.mark.parametrize("args,says", [
    (["--seed", "-1", "--out", "x"], "--seed"),
    (["--seed", "1", "--count", "0", "--out", "x"], "--count"),
    (["--seed", "one", "--out", "x"], "--seed"),
    (["--seed", "1"], "--out"),
])
def test_cli_bad_options_are_one_line(tmp_path, args, says):
    done = run_cli(*args)
    lines = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(lines) == 1 and lines[0].startswith("error:"), done.stderr
    assert says in lines[0]


def test_cli_out_that_is_a_file(tmp_path):
    target = tmp_path / "taken"
    target.write_text("")
    done = run_cli("--seed", "0", "--out", str(target))
    assert done.returncode == 2 and str(target) in done.stderr and "not a folder" in done.stderr
