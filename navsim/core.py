"""The simulation itself: a TurtleBot3 Burger in a MuJoCo world, one control period at a time.

No Zenoh: the sim service (services/sim/service.py) puts it on the bus; the expert's
evaluation (services/expert/evaluate.py) drives it in-process, and `wary collect` and `wary
soak` draw their spawns with `random_spawn`. Everything random comes from one numpy Generator
seeded by `seed`, and MuJoCo is deterministic, so the same seed and commands give
bit-identical scans.
"""
from __future__ import annotations

import functools
import math

import mujoco
import numpy as np

from common import robot as tb3
from navsim import world as worlds

LIDAR_NOISE_SIGMA = 0.01   # m, Gaussian range noise of the seed's LiDAR model
# Rays look a little past range_max so a return just beyond it can still be noised into range.
_RAY_CUTOFF = tb3.RANGE_MAX + 4 * LIDAR_NOISE_SIGMA
ANGLE_MIN = 0.0
ANGLE_INCREMENT = 2 * math.pi / tb3.BEAMS

# Each wheel may accelerate at MAX_ACCEL; turning on the spot at that wheel acceleration
# gives the yaw acceleration limit 2 * MAX_ACCEL / WHEEL_SEPARATION = 12.5 rad/s^2.
MAX_ANGULAR_ACCEL = 2 * tb3.MAX_ACCEL / tb3.WHEEL_SEPARATION

# How far the robot must back off an obstacle before touching it again is a new collision.
CONTACT_RELEASE = 0.01     # m

# clearance() reports farther obstacles (or none at all) as this, so it stays finite.
CLEARANCE_CAP = tb3.CLEARANCE_CAP

# A period that starts with more clearance than the robot can cover in it cannot begin a
# contact, so its substeps skip the contact check (a third of a period's cost). Covered
# distance is bounded with twice the speed limits, a margin for the physics' transients.
REACH_SPEED_FACTOR = 2.0


class SpawnError(ValueError):
    """A spawn pose the robot cannot start from."""


class _RobotIndex:
    """Ids of the robot's parts in a combined model, and of the obstacles around it."""

    def __init__(self, model: mujoco.MjModel):
        self.body = model.body(worlds.ROBOT_BODY).id
        joint = model.joint(worlds.ROBOT_JOINT).id
        self.qpos = model.jnt_qposadr[joint]
        self.qvel = model.jnt_dofadr[joint]
        self.lidar = model.site(worlds.LIDAR_SITE).id
        self.actuators = [model.actuator(name).id for name in worlds.WHEEL_ACTUATORS]
        robot_bodies = {b for b in range(model.nbody) if model.body_rootid[b] == self.body}
        in_robot = np.isin(model.geom_bodyid, list(robot_bodies))
        collides = (model.geom_contype != 0) | (model.geom_conaffinity != 0)
        self.hull = np.flatnonzero(in_robot & collides)
        self.obstacles = np.array([g for g in range(model.ngeom)
                                   if not in_robot[g] and not worlds.is_floor(model, g)], dtype=int)
        self.is_obstacle = np.zeros(model.ngeom, bool)
        self.is_obstacle[self.obstacles] = True
        self.is_robot = in_robot
        # robot_obstacle[g1, g2]: a contact between g1 and g2 is the robot touching an obstacle.
        self.robot_obstacle = np.outer(in_robot, self.is_obstacle) | np.outer(self.is_obstacle, in_robot)
        self.labels = [worlds.geom_label(model, g) for g in range(model.ngeom)]

    def place(self, model, data, pose) -> None:
        x, y, yaw = pose
        data.qpos[self.qpos:self.qpos + 7] = [x, y, 0.0, math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2)]
        data.qvel[self.qvel:self.qvel + 6] = 0.0

    def clearance(self, model, data) -> tuple[float, int | None]:
        """Smallest signed distance from any robot collision geom to any obstacle, and which."""
        if not len(self.obstacles):
            return CLEARANCE_CAP, None
        best, nearest = CLEARANCE_CAP, None
        for h in self.hull:
            # Bounding spheres give a lower bound, so most pairs never reach the exact query.
            gaps = (np.linalg.norm(data.geom_xpos[self.obstacles] - data.geom_xpos[h], axis=1)
                    - model.geom_rbound[self.obstacles] - model.geom_rbound[h])
            for k in np.argsort(gaps):
                if gaps[k] >= best:
                    break
                g = self.obstacles[k]
                dist = mujoco.mj_geomDistance(model, data, int(h), int(g), best, None)
                if dist < best:
                    best, nearest = dist, int(g)
        return best, nearest


def physics_step(dt: float, period: float) -> float:
    """`dt` when it is a usable physics step for a control `period`: positive and a whole
    number of steps to the period, so that a tick is still exactly one period; ValueError
    saying what it wants otherwise."""
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and 0 < dt <= period):
        raise ValueError(f"the physics step must be a positive number of seconds up to the control period "
                         f"({period:g} s), got {dt!r}")
    steps = period / dt
    if abs(steps - round(steps)) > 1e-6 * steps:
        raise ValueError(f"the physics step {dt:g} s does not divide the control period {period:g} s into whole "
                         f"steps (e.g. 0.001, 0.002, 0.004, 0.005, 0.01)")
    return float(dt)


def _yaw(quat) -> float:
    w, x, y, z = quat
    return math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))


class Simulation:
    """The robot in `world` (a name in worlds.WORLDS or an MJCF path), stepped at `rate` Hz.

    `seq` counts control periods (0 at the spawn pose) and `stamp` is seq / rate seconds.
    Raises WorldError for an unusable world and SpawnError for a spawn inside an obstacle.
    """

    def __init__(self, world: str, spawn: tuple | None = None, seed: int = 0, rate: float = tb3.CONTROL_RATE,
                 physics_dt: float = worlds.TIMESTEP):
        if not (isinstance(rate, (int, float)) and math.isfinite(rate) and rate > 0):
            raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
        self.world = str(world)
        self.model = worlds.build_model(world)
        self.model.opt.timestep = physics_step(physics_dt, 1.0 / rate)
        self.data = mujoco.MjData(self.model)
        self.rate = float(rate)
        self.period = 1.0 / self.rate
        self._substeps = round(self.period / self.model.opt.timestep)
        self._robot = _RobotIndex(self.model)
        self._rng = np.random.default_rng(seed)
        spawn = worlds.default_spawn(world) if spawn is None else spawn
        if len(spawn) != 3 or not all(math.isfinite(float(v)) for v in spawn):
            raise SpawnError(f"spawn must be 3 finite numbers x, y, yaw, got {spawn!r}")
        self.spawn = tuple(float(v) for v in spawn)
        self._robot.place(self.model, self.data, self.spawn)
        mujoco.mj_forward(self.model, self.data)
        gap, nearest = self._robot.clearance(self.model, self.data)
        if gap < 0:
            raise SpawnError(f"spawn ({self.spawn[0]}, {self.spawn[1]}) puts the robot inside "
                             f"{self._robot.labels[nearest]} in world {self.world}")
        home = worlds.default_spawn(world)
        if (_enclosed(self.model, self.data, self._robot, home[0], home[1])
                and not _enclosed(self.model, self.data, self._robot, self.spawn[0], self.spawn[1])):
            raise SpawnError(f"spawn ({self.spawn[0]}, {self.spawn[1]}) is outside the walls of world "
                             f"{self.world} (its own spawn is ({home[0]}, {home[1]}))")
        # Farthest any collision geom reaches from the robot's origin (its rotation centre).
        origin = self.data.xpos[self._robot.body]
        self._reach = max((float(np.linalg.norm(self.data.geom_xpos[h, :2] - origin[:2]) + self.model.geom_rbound[h])
                           for h in self._robot.hull), default=0.0)
        self._gap_seq, self._gap = -1, CLEARANCE_CAP
        self.seq = 0
        self._v_set = self._w_set = 0.0
        self._touching: set[int] = set()
        self._scan_seq, self._scan = -1, None
        # Precomputed beam directions in the sensor frame: beam i at ANGLE_MIN + i * increment.
        angles = ANGLE_MIN + ANGLE_INCREMENT * np.arange(tb3.BEAMS)
        self._beams = np.stack([np.cos(angles), np.sin(angles), np.zeros(tb3.BEAMS)], axis=1)
        self._ray_geom = np.zeros(tb3.BEAMS, np.int32)
        self._ray_dist = np.zeros(tb3.BEAMS, np.float64)

    @property
    def stamp(self) -> float:
        return self.seq * self.period

    # -- sensing -----------------------------------------------------------------------
    def scan(self) -> np.ndarray:
        """The LiDAR scan at `seq`: 360 float32 ranges (REP 117). Cast once per step; each
        call returns its own copy, so a caller that edits it cannot change the next one's."""
        if self._scan_seq != self.seq:
            self._scan = self._cast()
            self._scan_seq = self.seq
        return self._scan.copy()

    def _cast(self) -> np.ndarray:
        m, d = self.model, self.data
        origin = d.site_xpos[self._robot.lidar].copy()
        rays = (self._beams @ d.site_xmat[self._robot.lidar].reshape(3, 3).T).ravel()
        mujoco.mj_multiRay(m, d, origin, rays, None, 1, self._robot.body,
                           self._ray_geom, self._ray_dist, None, tb3.BEAMS, _RAY_CUTOFF)
        # One draw per beam whatever the geometry, so the noise stream never depends on it.
        noisy = self._ray_dist + self._rng.normal(0.0, LIDAR_NOISE_SIGMA, tb3.BEAMS)
        ranges = noisy.astype(np.float32)
        ranges[noisy < tb3.RANGE_MIN] = -np.inf
        ranges[(noisy > tb3.RANGE_MAX) | (self._ray_dist < 0)] = np.inf
        return ranges

    def beam_hits(self) -> tuple[np.ndarray, np.ndarray]:
        """(the geom id, the distance in m) each beam of the newest cast hit, -1 for both where
        it hit nothing: which body a range came from."""
        return self._ray_geom.copy(), self._ray_dist.copy()

    def pose(self) -> tuple[float, float, float]:
        """(x, y, yaw) of the wheel-axle centre."""
        q = self.data.qpos[self._robot.qpos:self._robot.qpos + 7]
        return float(q[0]), float(q[1]), _yaw(q[3:7])

    def velocity(self) -> tuple[float, float]:
        """Measured (v forward, w yaw rate)."""
        qv = self.data.qvel[self._robot.qvel:self._robot.qvel + 6]
        yaw = self.pose()[2]
        # A free joint's linear velocity is in the world frame, its angular one in the body's.
        return float(qv[0] * math.cos(yaw) + qv[1] * math.sin(yaw)), float(qv[5])

    def clearance(self) -> float:
        """Ground-truth distance from the robot's collision geoms to the nearest obstacle (m)."""
        if self._gap_seq != self.seq:
            self._gap = float(self._robot.clearance(self.model, self.data)[0])
            self._gap_seq = self.seq
        return self._gap

    # -- acting ------------------------------------------------------------------------
    def step(self, v: float, w: float) -> list[str]:
        """One control period with command (v, w); the obstacles first touched during it."""
        if not (math.isfinite(v) and math.isfinite(w)):
            raise ValueError(f"command must be finite, got v={v}, w={w}")
        v = min(max(v, -tb3.MAX_V), tb3.MAX_V)
        w = min(max(w, -tb3.MAX_W), tb3.MAX_W)
        m, d = self.model, self.data
        # The set points ramp towards (v, w) at the acceleration limits, substep by substep;
        # the ramp does not depend on the physics, so the whole period's wheel speeds are
        # computed at once (per-substep Python was half the cost of a period).
        ramp = np.arange(1, self._substeps + 1) * m.opt.timestep
        v_set = self._v_set + np.clip(v - self._v_set, -tb3.MAX_ACCEL * ramp, tb3.MAX_ACCEL * ramp)
        w_set = self._w_set + np.clip(w - self._w_set, -MAX_ANGULAR_ACCEL * ramp, MAX_ANGULAR_ACCEL * ramp)
        half_track = tb3.WHEEL_SEPARATION / 2
        wheels = np.zeros((self._substeps, m.nu))
        left, right = self._robot.actuators
        wheels[:, left] = (v_set - w_set * half_track) / tb3.WHEEL_RADIUS
        wheels[:, right] = (v_set + w_set * half_track) / tb3.WHEEL_RADIUS
        self._v_set, self._w_set = float(v_set[-1]), float(w_set[-1])
        reachable = REACH_SPEED_FACTOR * (tb3.MAX_V + tb3.MAX_W * self._reach) * self.period
        check_contacts = bool(self._touching) or self.clearance() <= reachable
        started: list[int] = []
        for ctrl in wheels:
            d.ctrl[:] = ctrl
            mujoco.mj_step(m, d)
            if check_contacts:
                started += [g for g in self._update_contacts() if g not in started]
        self.seq += 1
        return [self._robot.labels[g] for g in started]

    def _update_contacts(self) -> list[int]:
        """Track robot-obstacle contacts; the obstacles whose contact began in this step.

        A contact begins at penetration and ends only once the robot is CONTACT_RELEASE
        away from that obstacle again: a robot pushing against a wall bounces in and out of
        contact by fractions of a millimetre, which must not read as new collisions.
        """
        n = self.data.ncon
        pairs = self.data.contact.geom[:n]
        # Most steps have only the wheels' and caster's contacts with the floor: one table
        # look-up per contact rules them out without a Python loop.
        hits = self._robot.robot_obstacle[pairs[:, 0], pairs[:, 1]] & (self.data.contact.dist[:n] <= 0)
        if not hits.any() and not self._touching:
            return []
        now: set[int] = {int(g2) if self._robot.is_robot[g1] else int(g1) for g1, g2 in pairs[hits]}
        began = [g for g in now if g not in self._touching]
        for g in self._touching - now:
            if min(mujoco.mj_geomDistance(self.model, self.data, int(h), g, CONTACT_RELEASE, None)
                   for h in self._robot.hull) < CONTACT_RELEASE:
                now.add(g)
        self._touching = now
        return sorted(began)


@functools.lru_cache(maxsize=8)
def _spawn_space(path: str):
    """What random_spawn needs of a world, built once per file."""
    model = worlds.build_model(path)
    outlines = worlds.obstacle_outlines(path)
    return model, _RobotIndex(model), outlines, worlds.default_spawn(path)


_ENCLOSURE_RAYS = 36


def _enclosed(model, data, index: _RobotIndex, x: float, y: float) -> bool:
    """Whether every horizontal direction from (x, y) at LiDAR height meets an obstacle."""
    angles = 2 * np.pi * np.arange(_ENCLOSURE_RAYS) / _ENCLOSURE_RAYS
    rays = np.stack([np.cos(angles), np.sin(angles), np.zeros(_ENCLOSURE_RAYS)], axis=1).ravel()
    geom = np.zeros(_ENCLOSURE_RAYS, np.int32)
    dist = np.zeros(_ENCLOSURE_RAYS)
    origin = np.array([x, y, model.site_pos[index.lidar][2]])
    mujoco.mj_multiRay(model, data, origin, rays, None, 1, index.body, geom, dist, None,
                       _ENCLOSURE_RAYS, 1e3)
    return bool(np.all(dist >= 0))


def random_spawn(world: str, rng: np.random.Generator, min_clearance: float = 0.3,
                 tries: int = 10_000) -> tuple[float, float, float]:
    """A seeded random pose whose clearance is at least `min_clearance` m.

    It is drawn over the obstacles' bounding box. When the world's default spawn is walled
    in (every direction meets an obstacle, as in turtlebot3_world and house), the pose must
    be walled in too, so it is never outside the arena. A world without obstacles draws
    within 2.5 m of its default spawn.
    """
    model, index, outlines, home = _spawn_space(str(worlds.resolve_world(world)))
    data = mujoco.MjData(model)
    if outlines:
        corners = np.concatenate([poly for _, poly in outlines])
        low, high = corners.min(axis=0), corners.max(axis=0)
        mujoco.mj_kinematics(model, data)
        walled_in = _enclosed(model, data, index, home[0], home[1])
    else:
        low, high = np.array(home[:2]) - 2.5, np.array(home[:2]) + 2.5
        walled_in = False
    for _ in range(tries):
        x, y = rng.uniform(low, high)
        pose = (float(x), float(y), float(rng.uniform(-math.pi, math.pi)))
        index.place(model, data, pose)
        mujoco.mj_kinematics(model, data)
        if index.clearance(model, data)[0] < min_clearance:
            continue
        if walled_in and not _enclosed(model, data, index, pose[0], pose[1]):
            continue
        return pose
    raise SpawnError(f"no pose with {min_clearance} m clearance found in {world} after {tries} tries")
