"""The sim's pure modules on real MuJoCo: LiDAR geometry, REP 117, driving, contacts, worlds."""
from __future__ import annotations

import math
import os
import subprocess
import sys

import numpy as np
import pytest

from navsim import core
from navsim import world as worlds
from navsim.core import CLEARANCE_CAP, LIDAR_NOISE_SIGMA, Simulation, SpawnError, random_spawn

# Four sigma of range noise: a beam further than this from the geometry is a real error.
TOL = 4 * LIDAR_NOISE_SIGMA
LIDAR_BEHIND_AXLE = 0.032

# A user world: one crate whose near face is the plane x = 0.5, 0.6 m wide.
CRATE_WORLD = """<mujoco model="crate">
  <custom><numeric name="spawn" data="-1.0 0 0"/></custom>
  <worldbody>
    <geom name="crate" type="box" pos="0.6 0 0.2" size="0.1 0.3 0.2"/>
  </worldbody>
</mujoco>
"""


@pytest.fixture
def crate_world(tmp_path):
    path = tmp_path / "crate.xml"
    path.write_text(CRATE_WORLD)
    return str(path)


def test_beams_match_turtlebot3_world_geometry():
    sim = Simulation("turtlebot3_world", spawn=(-1.5, 0.0, 0.0), seed=1)
    ranges = sim.scan()
    lidar_x = -1.5 - LIDAR_BEHIND_AXLE
    assert ranges.shape == (360,) and ranges.dtype == np.float32
    # Forward: pillar_1_2 at (-1.1, 0), radius 0.15.
    assert ranges[0] == pytest.approx(-1.1 - 0.15 - lidar_x, abs=TOL)
    # Backward: the wall's inner vertex on the -x axis at x = -2.933.
    assert ranges[180] == pytest.approx(lidar_x + 2.933, abs=TOL)
    # Left (+y): the flat underside of block_nw (circumradius 0.807 at y = 2.7), which hides
    # the wall's north-west face.
    assert ranges[90] == pytest.approx(2.7 - 0.807 * math.cos(math.radians(30)), abs=TOL)


def test_beams_turn_with_the_robot():
    # Facing -y with the sensor at (-1.1, 0.5): beam 0 looks down at pillar_1_2 at (-1.1, 0).
    sim = Simulation("turtlebot3_world", spawn=(-1.1, 0.5 - LIDAR_BEHIND_AXLE, -math.pi / 2), seed=1)
    assert sim.scan()[0] == pytest.approx(0.5 - 0.15, abs=TOL)


def test_empty_world_is_all_positive_infinity():
    ranges = Simulation("empty", seed=3).scan()
    assert np.all(np.isposinf(ranges))


def test_return_closer_than_range_min_is_negative_infinity(crate_world):
    # The sensor 0.08 m from the crate's face: inside range_min (0.12) by 4 sigma.
    sim = Simulation(crate_world, spawn=(0.5 - 0.08 + LIDAR_BEHIND_AXLE, 0.0, 0.0), seed=0)
    ranges = sim.scan()
    assert np.isneginf(ranges[0])
    in_range = ranges[np.isfinite(ranges)]
    assert np.all((in_range >= 0.12) & (in_range <= 3.5))   # the LDS-01's range
    assert not np.any(np.isnan(ranges))
    assert np.isposinf(ranges[180])


def test_user_world_gets_robot_floor_and_default_spawn(crate_world):
    assert worlds.default_spawn(crate_world) == (-1.0, 0.0, 0.0)
    sim = Simulation(crate_world)
    assert sim.pose() == pytest.approx((-1.0, 0.0, 0.0))
    assert sim.scan()[0] == pytest.approx(0.5 - (-1.0 - LIDAR_BEHIND_AXLE), abs=TOL)
    for _ in range(5):
        sim.step(0.0, 0.0)
    assert abs(sim.data.qpos[2]) < 1e-3, "the robot should stand on the floor the sim added"


def test_same_seed_same_commands_bit_identical():
    commands = [(0.2, 0.0)] * 5 + [(0.1, 1.5)] * 5 + [(-0.05, -2.84)] * 5

    def run(seed):
        sim = Simulation("turtlebot3_world", seed=seed)
        out = [sim.scan().tobytes()]
        for v, w in commands:
            sim.step(v, w)
            out.append(sim.scan().tobytes())
        return out, sim.pose()

    first, second, other = run(7), run(7), run(8)
    assert first == second
    assert first[0] != other[0][0]


def test_scan_is_the_same_until_the_sim_steps():
    sim = Simulation("turtlebot3_world", seed=1)
    assert sim.scan().tobytes() == sim.scan().tobytes()
    sim.step(0.0, 0.0)
    assert sim.seq == 1 and sim.stamp == pytest.approx(0.2)


def test_drives_straight_at_the_commanded_speed():
    sim = Simulation("turtlebot3_world", seed=1)  # spawn (-2.0, -0.5, 0)
    poses = []
    for _ in range(30):
        assert sim.step(0.2, 0.0) == []
        poses.append(sim.pose())
    per_tick = (poses[29][0] - poses[9][0]) / 20
    assert per_tick == pytest.approx(0.2 * 0.2, rel=0.02)
    assert max(abs(y + 0.5) for _, y, _ in poses) < 0.005
    assert max(abs(yaw) for _, _, yaw in poses) < 0.005
    assert sim.velocity()[0] == pytest.approx(0.2, rel=0.02)


@pytest.mark.parametrize("dt", [0.005, 0.01])
def test_a_coarser_physics_step_keeps_the_period_and_the_commanded_speed(dt):
    sim = Simulation("turtlebot3_world", seed=1, physics_dt=dt)
    assert sim.model.opt.timestep == dt
    for _ in range(30):
        assert sim.step(0.2, 0.0) == []
    assert sim.data.time == pytest.approx(30 * 0.2)         # MuJoCo's clock: a tick is still one 5 Hz period
    assert sim.velocity()[0] == pytest.approx(0.2, rel=0.02)


@pytest.mark.parametrize("dt, says", [(0.003, "does not divide the control period"), (0.0, "positive"),
                                      (0.25, "up to the control period"), (float("nan"), "positive")])
def test_a_physics_step_that_does_not_fit_the_period_is_refused(dt, says):
    from services.sim.config import SimConfig

    with pytest.raises(ValueError, match=says):
        Simulation("turtlebot3_world", physics_dt=dt)
    with pytest.raises(ValueError, match="^--physics-dt: .*" + says):
        SimConfig(physics_dt=dt)


# The Burger's limits as the README gives them (ROBOTIS e-Manual; the seed's Gazebo model's
# acceleration), written here rather than read from common.robot.
MAX_V, MAX_W, MAX_ACCEL = 0.22, 2.84, 1.0
WHEEL_SEPARATION = 0.160


def test_linear_and_angular_acceleration_are_limited():
    sim = Simulation("empty", seed=0)
    sim.step(MAX_V, 0.0)
    # From rest at 1 m/s^2 for 0.2 s: at most 0.2 m/s and 0.02 m.
    assert sim.velocity()[0] <= MAX_ACCEL * 0.2 + 0.01
    assert sim.pose()[0] <= 0.5 * MAX_ACCEL * 0.2 ** 2 + 0.003
    sim = Simulation("empty", seed=0)
    sim.step(0.0, MAX_W)
    # Each wheel at 1 m/s^2: 2 x 1.0 / 0.160 = 12.5 rad/s^2 turning on the spot.
    assert abs(sim.velocity()[1]) <= 2 * MAX_ACCEL / WHEEL_SEPARATION * 0.2 + 0.1
    for _ in range(3):
        sim.step(0.0, 10.0)  # beyond the limit: clamped to MAX_W
    assert sim.velocity()[1] == pytest.approx(MAX_W, rel=0.03)


def test_speed_changes_at_one_metre_per_second_squared_at_most():
    """At 20 Hz a period is 0.05 s: 0.05 m/s of speed change, well under the 0.22 m/s a
    looser limit would allow at once; the same going forward, braking and reversing."""
    sim = Simulation("empty", seed=0, rate=20.0)
    speeds = [sim.velocity()[0]]
    for v in [MAX_V] * 8 + [-MAX_V] * 12:
        sim.step(v, 0.0)
        speeds.append(sim.velocity()[0])
    steps = np.abs(np.diff(speeds))
    assert steps.max() <= MAX_ACCEL * 0.05 + 0.01, steps      # + the physics' transient
    # ...and not less: past the first period's transient, each period adds 0.05 m/s.
    assert np.allclose(np.diff(speeds)[1:4], MAX_ACCEL * 0.05, atol=0.001), speeds[:5]
    assert speeds[8] == pytest.approx(MAX_V, abs=0.01), "it does reach the commanded speed"
    assert speeds[-1] == pytest.approx(-MAX_V, abs=0.01)
    # Braking from 0.22 to -0.22 m/s takes 0.44 s at 1 m/s^2: 9 periods, not fewer.
    assert speeds[8 + 8] > -MAX_V + 0.02
    # Turning: 12.5 rad/s^2 (each wheel at 1 m/s^2) is 0.625 rad/s a period, both ways.
    turns = [sim.velocity()[1]]
    for w in [MAX_W] * 8 + [-MAX_W] * 12:
        sim.step(0.0, w)
        turns.append(sim.velocity()[1])
    assert np.abs(np.diff(turns)).max() <= 2 * MAX_ACCEL / WHEEL_SEPARATION * 0.05 + 0.1
    assert turns[-1] == pytest.approx(-MAX_W, rel=0.03)


def test_commands_beyond_the_limits_are_clamped():
    sim = Simulation("empty", seed=0)
    for _ in range(5):
        sim.step(5.0, 0.0)
    assert sim.velocity()[0] == pytest.approx(MAX_V, abs=0.005)
    sim = Simulation("empty", seed=0)
    for _ in range(5):
        sim.step(-5.0, -10.0)
    v, w = sim.velocity()
    assert v == pytest.approx(-MAX_V, abs=0.01) and w == pytest.approx(-MAX_W, rel=0.03)
    with pytest.raises(ValueError, match="finite"):
        sim.step(math.nan, 0.0)


def test_a_contact_raises_one_event_however_long_it_lasts(crate_world):
    sim = Simulation(crate_world, spawn=(0.2, 0.0, 0.0))
    events = []
    for _ in range(25):  # 0.3 m to go at 0.2 m/s, then 3 s pressed against the crate
        events += sim.step(0.2, 0.0)
    assert events == ["crate"]
    assert sim.pose()[0] < 0.5 - 0.038 + 0.01, "the crate should stop the robot"
    for _ in range(5):
        assert sim.step(-0.2, 0.0) == []
    for _ in range(10):
        events += sim.step(0.2, 0.0)
    assert events == ["crate", "crate"], "backing off and driving in again is a new contact"


def test_skipping_contact_checks_far_from_obstacles_misses_nothing(crate_world, monkeypatch):
    """A period that starts farther from every obstacle than the robot can travel skips the
    per-substep contact check; driving in from far at full speed, turning, gives the same
    events in the same periods and the same trajectory as checking every substep."""
    def drive():
        sim = Simulation(crate_world, seed=1)          # spawn 1.5 m from the crate
        events = []
        for k in range(60):
            events.append(sim.step(MAX_V, 0.3 * math.sin(k / 3)))
        return events, sim.pose()
    skipping = drive()
    monkeypatch.setattr(core, "REACH_SPEED_FACTOR", math.inf)   # check every substep
    checking = drive()
    assert skipping == checking
    assert sum(len(e) for e in skipping[0]) >= 1, "the drive must reach the crate"


def test_clearance_is_hull_to_nearest_obstacle(crate_world):
    sim = Simulation("turtlebot3_world", spawn=(-1.5, 0.0, 0.0))
    hull_front = -1.5 + 0.07 - LIDAR_BEHIND_AXLE
    assert sim.clearance() == pytest.approx(-1.25 - hull_front, abs=1e-3)
    assert Simulation("empty").clearance() == CLEARANCE_CAP
    near = Simulation(crate_world, spawn=(0.2, 0.0, 0.0))
    assert near.clearance() == pytest.approx(0.5 - (0.2 + 0.038), abs=1e-3)


def test_spawn_inside_an_obstacle_is_refused():
    with pytest.raises(SpawnError, match="pillar_2_2"):
        Simulation("turtlebot3_world", spawn=(0.0, 0.0, 0.0))
    with pytest.raises(SpawnError):
        Simulation("empty", spawn=(0.0, math.nan, 0.0))


def test_spawn_outside_the_walls_of_a_walled_in_world_is_refused():
    # turtlebot3_world's hexagonal wall is about 2.3 m from its centre; house is 15 x 10.5 m.
    with pytest.raises(SpawnError, match="outside the walls"):
        Simulation("turtlebot3_world", spawn=(5.0, 5.0, 0.0))
    with pytest.raises(SpawnError, match="outside the walls"):
        Simulation("house", spawn=(30.0, 0.0, 0.0))
    assert Simulation("empty", spawn=(30.0, 0.0, 0.0)).pose()[0] == pytest.approx(30.0, abs=1e-6)


def test_random_spawn_is_seeded_collision_free_and_inside_the_arena():
    poses = [random_spawn("turtlebot3_world", np.random.default_rng(s)) for s in range(8)]
    assert poses[0] == random_spawn("turtlebot3_world", np.random.default_rng(0))
    for x, y, yaw in poses:
        assert math.hypot(x, y) < 2.933
        assert Simulation("turtlebot3_world", spawn=(x, y, yaw)).clearance() >= 0.3
    x, y, _ = random_spawn("empty", np.random.default_rng(1))
    assert abs(x) <= 2.5 and abs(y) <= 2.5


def test_house_default_spawn_is_free_and_table_legs_are_seen():
    assert Simulation("house").clearance() > 0.5
    # Facing -x along y = 2.15 toward table_1's leg at (-3.95, 2.15), radius 0.02.
    sim = Simulation("house", spawn=(-3.0 - LIDAR_BEHIND_AXLE, 2.15, math.pi))
    assert sim.scan()[0] == pytest.approx(3.95 - 3.0 - 0.02, abs=TOL)


def test_obstacle_outlines_are_footprints():
    outlines = dict(worlds.obstacle_outlines("turtlebot3_world"))
    assert len(outlines) == 9 + 6 + 5 and "floor" not in outlines
    pillar = outlines["pillar_1_2"]
    assert np.allclose(np.hypot(pillar[:, 0] + 1.1, pillar[:, 1]), 0.15)
    block = outlines["block_e"]
    x, y = block[:, 0], block[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))
    assert area == pytest.approx(1.5 * math.sqrt(3) * 1.173 ** 2, rel=1e-3)
    assert worlds.obstacle_outlines("empty") == []
    names = {name for name, _ in worlds.obstacle_outlines("house")}
    assert {"bookshelf_1", "cabinet_1", "table_1_leg_1", "wall_n"} <= names


def test_bad_worlds_are_named_in_the_error(tmp_path):
    with pytest.raises(worlds.WorldError, match="house, turtlebot3_world"):
        worlds.resolve_world("castle")
    with pytest.raises(worlds.WorldError, match="does not exist"):
        worlds.build_model(str(tmp_path / "missing.xml"))
    broken = tmp_path / "broken.xml"
    broken.write_text("<mujoco><worldbody><geom")
    with pytest.raises(worlds.WorldError, match="broken.xml is not usable MJCF"):
        worlds.build_model(str(broken))
    moving = tmp_path / "moving.xml"
    moving.write_text('<mujoco><worldbody><body><freejoint/><geom size="0.1"/></body></worldbody></mujoco>')
    with pytest.raises(worlds.WorldError, match="static obstacles only"):
        worlds.build_model(str(moving))
    bad_spawn = tmp_path / "bad_spawn.xml"
    bad_spawn.write_text('<mujoco><custom><numeric name="spawn" data="1 2"/></custom></mujoco>')
    with pytest.raises(worlds.WorldError, match="spawn"):
        worlds.default_spawn(str(bad_spawn))


def test_the_simulation_loads_no_gl_library_and_starts_no_helper():
    """navsim sets MUJOCO_GL=disable: `import mujoco` would otherwise import glfw, which starts
    `python -c` helpers on pipes that print a traceback when their parent is killed."""
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    done = subprocess.run([sys.executable, "-c", "import sys, navsim.core; print('glfw' in sys.modules)"],
                          capture_output=True, text=True, timeout=60, env=env)
    assert done.returncode == 0 and done.stdout.strip() == "False", done.stderr
