"""Worlds: MJCF files of static obstacles, and the robot attached into them with MjSpec.

No Zenoh: the simulation core builds its model from it, and the viewers (`wary replay`,
`wary up --rerun`) draw its obstacle outlines.

A world file holds only static geoms (no joints, no actuators). It may carry its default
spawn pose as `<custom><numeric name="spawn" data="x y yaw"/></custom>` (yaw in radians);
without one the spawn is the origin facing +x. A world without a plane gets a floor. The
sim owns the physics options (time step, integrator): a world's own `<option>` is replaced.
"""
from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from common.contract import WORLDS as WORLD_NAMES

WORLDS_DIR = Path(__file__).resolve().parents[1] / "worlds"
ROBOT_XML = WORLDS_DIR / "robots" / "turtlebot3_burger.xml"
WORLDS = {name: WORLDS_DIR / f"{name}.xml" for name in WORLD_NAMES}
# The held-out judge (worlds/README.md): loadable by name as judge/NAME or judge_NAME, but kept
# out of WORLDS, which the commands that collect, train and calibrate iterate over.
JUDGE_WORLDS = {f"judge/{path.stem}": path for path in sorted((WORLDS_DIR / "judge").glob("*.xml"))}

# Names of the robot's elements in the combined model: "robot/hull", "robot/lidar", ...
ROBOT_PREFIX = "robot/"
ROBOT_BODY = ROBOT_PREFIX + "base_footprint"
ROBOT_JOINT = ROBOT_PREFIX + "root"
LIDAR_SITE = ROBOT_PREFIX + "lidar"
WHEEL_ACTUATORS = (ROBOT_PREFIX + "wheel_left_velocity", ROBOT_PREFIX + "wheel_right_velocity")

# 2 ms resolves wheel-floor contact cleanly and divides the 0.2 s control period exactly.
TIMESTEP = 0.002

_FLOOR_TYPES = (int(mujoco.mjtGeom.mjGEOM_PLANE), int(mujoco.mjtGeom.mjGEOM_HFIELD))

# Points on a circle when an outline approximates a round footprint.
_CIRCLE_POINTS = 48


class WorldError(ValueError):
    """A world that cannot be used; the message names the file and what is wrong."""


def resolve_world(name_or_path: str | Path) -> Path:
    """The MJCF file of a named world, or of a path to one; WorldError if there is none."""
    text = str(name_or_path)
    if text in WORLDS:
        return WORLDS[text]
    judge = "judge/" + text.removeprefix("judge_") if text.startswith("judge_") else text
    if judge in JUDGE_WORLDS:
        return JUDGE_WORLDS[judge]
    path = Path(text).expanduser()
    if path.is_file():
        return path.resolve()
    if path.suffix or "/" in text:
        raise WorldError(f"world file {path} does not exist")
    raise WorldError(f"unknown world {text!r}: give one of {', '.join(sorted(WORLDS))}, a held-out "
                     f"judge world ({', '.join(JUDGE_WORLDS)}) or the path of an MJCF file of static obstacles")


def _world_spec(world: str | Path) -> tuple[Path, mujoco.MjSpec]:
    path = resolve_world(world)
    try:
        spec = mujoco.MjSpec.from_file(str(path))
        alone = spec.compile()
    except ValueError as exc:
        reason = " ".join(str(exc).split())
        raise WorldError(f"world file {path} is not usable MJCF: {reason}") from None
    if alone.njnt or alone.nu:
        raise WorldError(f"world file {path} must hold static obstacles only, but has "
                         f"{alone.njnt} joints and {alone.nu} actuators")
    return path, spec


def default_spawn(world: str | Path) -> tuple[float, float, float]:
    """The world's `spawn` numeric (x, y, yaw), or (0, 0, 0) when it has none."""
    path, spec = _world_spec(world)
    for numeric in spec.numerics:
        if numeric.name == "spawn":
            data = [float(v) for v in numeric.data]
            if len(data) != 3 or not all(math.isfinite(v) for v in data):
                raise WorldError(f"world file {path}: numeric 'spawn' must be 3 finite numbers "
                                 f"x y yaw, got {data}")
            return data[0], data[1], data[2]
    return 0.0, 0.0, 0.0


def build_model(world: str | Path) -> mujoco.MjModel:
    """The world with the TurtleBot3 Burger attached at the origin (its free joint places it)."""
    _, spec = _world_spec(world)
    spec.option.timestep = TIMESTEP
    # implicitfast integrates the stiff wheel velocity servos stably at this step.
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    if not any(g.type == mujoco.mjtGeom.mjGEOM_PLANE for g in spec.geoms):
        spec.worldbody.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE, size=[50, 50, 0.1])
    robot = mujoco.MjSpec.from_file(str(ROBOT_XML))
    spec.worldbody.add_frame().attach_body(robot.body("base_footprint"), ROBOT_PREFIX, "")
    return spec.compile()


def geom_label(model: mujoco.MjModel, geom: int) -> str:
    """What to call a geom in events and drawings: its name, else its body's, else its index."""
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, geom)
    if name:
        return name
    body = model.geom_bodyid[geom]
    body_name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) if body else None
    return body_name or f"geom_{geom}"


def is_floor(model: mujoco.MjModel, geom: int) -> bool:
    """Planes and height fields are ground, not obstacles."""
    return int(model.geom_type[geom]) in _FLOOR_TYPES


def obstacle_outlines(world: str | Path) -> list[tuple[str, np.ndarray]]:
    """(name, Nx2 polygon) per obstacle geom: its footprint on the floor, counter-clockwise."""
    _, spec = _world_spec(world)
    model = spec.compile()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    outlines = []
    for g in range(model.ngeom):
        if is_floor(model, g):
            continue
        points = _geom_points(model, g) @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g]
        outlines.append((geom_label(model, g), _convex_hull(points[:, :2])))
    return outlines


def _geom_points(model: mujoco.MjModel, g: int) -> np.ndarray:
    """Points in the geom's frame whose convex hull is the geom (round ones sampled)."""
    kind, size = model.geom_type[g], model.geom_size[g]
    angles = np.linspace(0, 2 * np.pi, _CIRCLE_POINTS, endpoint=False)
    ring = np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=1)
    if kind == mujoco.mjtGeom.mjGEOM_BOX:
        corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], float)
        return corners * size
    if kind == mujoco.mjtGeom.mjGEOM_MESH:
        mesh = model.geom_dataid[g]
        start = model.mesh_vertadr[mesh]
        return model.mesh_vert[start:start + model.mesh_vertnum[mesh]].astype(float)
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        # A sphere's footprint is its equator whatever its orientation.
        return np.concatenate([ring * size[0], ring[:, [0, 2, 1]] * size[0], ring[:, [2, 0, 1]] * size[0]])
    if kind == mujoco.mjtGeom.mjGEOM_ELLIPSOID:
        return np.concatenate([ring * size, ring[:, [0, 2, 1]] * size, ring[:, [2, 0, 1]] * size])
    # Cylinder and capsule: the end circles (a capsule's caps add its radius all round).
    radius, half = size[0], size[1]
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ball = np.concatenate([ring, ring[:, [0, 2, 1]], ring[:, [2, 0, 1]]]) * radius
        return np.concatenate([ball + [0, 0, half], ball - [0, 0, half]])
    return np.concatenate([ring * radius + [0, 0, half], ring * radius - [0, 0, half]])


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """Andrew's monotone chain; counter-clockwise, no repeated first point."""
    pts = np.unique(np.round(points, 9), axis=0)
    if len(pts) < 3:
        return pts

    def turns_left(o, a, b) -> bool:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]) > 0

    def half(seq):
        chain: list = []
        for p in seq:
            while len(chain) >= 2 and not turns_left(chain[-2], chain[-1], p):
                chain.pop()
            chain.append(p)
        return chain[:-1]

    return np.array(half(pts) + half(pts[::-1]))
