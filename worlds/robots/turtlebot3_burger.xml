<!--
  ROBOTIS TurtleBot3 Burger, for attaching into an obstacle world with MjSpec
  (navsim/world.py does it; this file also loads on its own for inspection).

  Sources:
  - ROBOTIS turtlebot3_description/urdf/turtlebot3_burger.urdf (base collision box
    0.140 x 0.140 x 0.143 m at xyz -0.032 0 0.070 of base_link, base_link 0.010 m above
    base_footprint; wheels radius 0.033 m, width 0.018 m, at y +-0.080; caster at x -0.081;
    masses and inertias below).
  - ROBOTIS e-Manual, "Specifications": wheel separation 0.160 m, max 0.22 m/s, 2.84 rad/s.
  - The seed paper's setup: LiDAR plane 0.171 m above the floor, 0.032 m behind the axle.

  Frame: the body origin is the wheel-axle centre projected on the floor (base_footprint),
  x forward, z up, so the free joint's position is the robot's reference point.
  Angles: axes are given as vectors, so no compiler angle convention is involved.
-->
<mujoco model="turtlebot3_burger">
  <default>
    <default class="burger">
      <geom rgba="0.2 0.2 0.2 1"/>
      <default class="wheel">
        <geom type="cylinder" size="0.033 0.009" zaxis="0 1 0" friction="1.0 0.005 0.0001"
              rgba="0.1 0.1 0.1 1"/>
        <!-- armature: the XL430-W250's rotor seen through its 258.5:1 gearbox is about
             0.002 kg m^2, far above the wheel's own inertia; without it the stiff servo and
             the soft floor contact make the robot lurch when it starts. -->
        <joint type="hinge" axis="0 1 0" damping="0.001" armature="0.002"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base_footprint" childclass="burger">
      <freejoint name="root"/>
      <!-- URDF base_link inertial: 0.825 kg at x -0.032, z 0.010 (base_link origin). -->
      <inertial pos="-0.032 0 0.010" mass="0.82573504"
                diaginertia="2.2124416e-03 2.1193702e-03 2.0064271e-03"/>
      <!-- Collision hull: 0.140 x 0.140 x 0.143 box, centre 0.032 m behind the axle,
           0.080 m up (0.010 base_link offset + 0.070), bottom 8.5 mm above the floor. -->
      <geom name="hull" type="box" pos="-0.032 0 0.080" size="0.070 0.070 0.0715"
            rgba="0.3 0.3 0.3 1"/>
      <!-- Rear caster: the URDF's is a fixed 0.030 x 0.009 x 0.020 box that Gazebo lets
           slide; here a sphere touching the floor whose priority makes every contact it has
           frictionless (condim 1), so it never steers the robot. -->
      <geom name="caster" type="sphere" pos="-0.081 0 0.005" size="0.005" condim="1"
            priority="1" friction="0 0 0" mass="0.005"/>
      <!-- LDS-01 head, visual only: rays exclude this body anyway. -->
      <geom name="lidar_head" type="cylinder" pos="-0.032 0 0.160" size="0.035 0.011"
            contype="0" conaffinity="0" group="1" mass="0.131" rgba="0.1 0.1 0.1 1"/>
      <site name="lidar" pos="-0.032 0 0.171" size="0.005"/>

      <body name="wheel_left" pos="0 0.080 0.033">
        <inertial pos="0 0 0" mass="0.028498940"
                  diaginertia="1.1175580e-05 2.0712558e-05 1.1192413e-05"/>
        <joint name="wheel_left_joint" class="wheel"/>
        <geom name="wheel_left" class="wheel"/>
      </body>
      <body name="wheel_right" pos="0 -0.080 0.033">
        <inertial pos="0 0 0" mass="0.028498940"
                  diaginertia="1.1175580e-05 2.0712558e-05 1.1192413e-05"/>
        <joint name="wheel_right_joint" class="wheel"/>
        <geom name="wheel_right" class="wheel"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- Wheel velocity servos. ctrlrange: the fastest wheel speed the robot's limits ask
         for, (0.22 + 2.84 * 0.080) / 0.033 = 13.6 rad/s. forcerange: the XL430-W250's stall
         torque, 1.5 N m at 12 V. kv: stiff enough that the wheel follows the accel-limited
         set point within 1 % (implicitfast integrates it stably). -->
    <velocity name="wheel_left_velocity" joint="wheel_left_joint" kv="1.0"
              ctrlrange="-13.6 13.6" forcerange="-1.5 1.5"/>
    <velocity name="wheel_right_velocity" joint="wheel_right_joint" kv="1.0"
              ctrlrange="-13.6 13.6" forcerange="-1.5 1.5"/>
  </actuator>
</mujoco>
