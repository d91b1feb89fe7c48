"""TurtleBot3 Burger constants shared by the services.

Sources: ROBOTIS TurtleBot3 e-Manual, "Specifications" (max linear 0.22 m/s, max angular
2.84 rad/s, wheel radius 0.033 m, wheel separation 0.160 m) and turtlebot3_burger.urdf
(base collision box 0.140 x 0.140 x 0.143 m centred 0.032 m behind the wheel axle; LDS-01
scan frame 0.032 m behind the axle, 0.172 m above the ground, range 0.12-3.5 m).
worlds/robots/turtlebot3_burger.xml carries the same numbers in MJCF.
"""
import numpy as np

MAX_V = 0.22          # m/s
MAX_W = 2.84          # rad/s
MAX_ACCEL = 1.0       # m/s^2, as the seed's Gazebo model limited it
WHEEL_RADIUS = 0.033  # m
WHEEL_SEPARATION = 0.160  # m

# The hull as seen from the LiDAR: the collision box is centred under the sensor, so in the
# sensor frame it spans +-HULL_HALF in x and y.
HULL_HALF = 0.070     # m
LIDAR_OFFSET_X = -0.032  # m, sensor behind the wheel axle (the robot's reference point)

BEAMS = 360
RANGE_MIN = 0.12      # m
RANGE_MAX = 3.5       # m
CONTROL_RATE = 5.0    # Hz, the seed's control loop
# m: odom.clearance where nothing is in reach (the sim) or nothing is known (a real robot's,
# sent with clearance_known False): finite, as the contract wants, and read as "none".
CLEARANCE_CAP = 10.0


def hull_distance(angles, half: float = HULL_HALF) -> np.ndarray:
    """Distance from the sensor to the edge of the square hull (half-side `half`, centred on
    the sensor) along each angle: what a beam crosses before it leaves the robot."""
    angles = np.asarray(angles)
    return half / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))
