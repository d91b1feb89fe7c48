<!--
  ROBOTIS turtlebot3_world (turtlebot3_gazebo/models/turtlebot3_world), static obstacles only;
  the sim attaches the robot. Dimensions as the seed paper reproduced them:
  - nine pillars, radius 0.15 m, 0.5 m tall, on the grid x, y in {-1.1, 0, 1.1};
    named pillar_<column>_<row>, column 1..3 from -x to +x, row 1..3 from -y to +y;
  - a hexagonal outer wall, 0.318 m thick, inner circumradius 2.933 m with its vertices on
    the x axis, so its flat inner faces lie at y = +-2.540 (2.933 cos 30 deg). Each side is a
    box as long as the outer side, (2.540 + 0.318) / cos 30 deg = 3.300 m, so the corners
    close; named by the direction the side faces;
  - green hexagonal blocks (prisms, vertices on the x axis like the wall) filling five of the
    six corners: circumradius 1.173 m at (3.5, 0), 0.807 m at (+-1.8, +-2.7). The -x corner
    has none (its wall is closed).
  Default spawn: (-2.0, -0.5), facing +x, as in the seed's runs.
-->
<mujoco model="turtlebot3_world">
  <compiler angle="degree"/>
  <custom>
    <numeric name="spawn" data="-2.0 -0.5 0"/>
  </custom>
  <asset>
    <!-- Vertices relative to the block's centre, half height 0.25 m. -->
    <mesh name="hexagon_large" vertex="1.1730 0 -0.25  0.5865 1.0158 -0.25  -0.5865 1.0158 -0.25
                                       -1.1730 0 -0.25  -0.5865 -1.0158 -0.25  0.5865 -1.0158 -0.25
                                       1.1730 0 0.25  0.5865 1.0158 0.25  -0.5865 1.0158 0.25
                                       -1.1730 0 0.25  -0.5865 -1.0158 0.25  0.5865 -1.0158 0.25"/>
    <mesh name="hexagon_small" vertex="0.8070 0 -0.25  0.4035 0.6989 -0.25  -0.4035 0.6989 -0.25
                                       -0.8070 0 -0.25  -0.4035 -0.6989 -0.25  0.4035 -0.6989 -0.25
                                       0.8070 0 0.25  0.4035 0.6989 0.25  -0.4035 0.6989 0.25
                                       -0.8070 0 0.25  -0.4035 -0.6989 0.25  0.4035 -0.6989 0.25"/>
  </asset>
  <default>
    <default class="pillar">
      <geom type="cylinder" size="0.15 0.25" rgba="0.55 0.55 0.55 1"/>
    </default>
    <default class="wall">
      <geom type="box" size="1.6501 0.159 0.25" rgba="0.8 0.8 0.75 1"/>
    </default>
    <default class="block">
      <geom type="mesh" rgba="0.2 0.6 0.2 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="4 4 0.1" rgba="0.9 0.9 0.9 1"/>

    <geom name="pillar_1_1" class="pillar" pos="-1.1 -1.1 0.25"/>
    <geom name="pillar_1_2" class="pillar" pos="-1.1 0 0.25"/>
    <geom name="pillar_1_3" class="pillar" pos="-1.1 1.1 0.25"/>
    <geom name="pillar_2_1" class="pillar" pos="0 -1.1 0.25"/>
    <geom name="pillar_2_2" class="pillar" pos="0 0 0.25"/>
    <geom name="pillar_2_3" class="pillar" pos="0 1.1 0.25"/>
    <geom name="pillar_3_1" class="pillar" pos="1.1 -1.1 0.25"/>
    <geom name="pillar_3_2" class="pillar" pos="1.1 0 0.25"/>
    <geom name="pillar_3_3" class="pillar" pos="1.1 1.1 0.25"/>

    <!-- Wall centres 2.540 + 0.318 / 2 = 2.699 m out along each side's normal. -->
    <geom name="wall_n" class="wall" pos="0 2.6991 0.25"/>
    <geom name="wall_s" class="wall" pos="0 -2.6991 0.25"/>
    <geom name="wall_ne" class="wall" pos="2.3374 1.3495 0.25" euler="0 0 -60"/>
    <geom name="wall_se" class="wall" pos="2.3374 -1.3495 0.25" euler="0 0 60"/>
    <geom name="wall_sw" class="wall" pos="-2.3374 -1.3495 0.25" euler="0 0 -60"/>
    <geom name="wall_nw" class="wall" pos="-2.3374 1.3495 0.25" euler="0 0 60"/>

    <geom name="block_e" class="block" mesh="hexagon_large" pos="3.5 0 0.25"/>
    <geom name="block_ne" class="block" mesh="hexagon_small" pos="1.8 2.7 0.25"/>
    <geom name="block_se" class="block" mesh="hexagon_small" pos="1.8 -2.7 0.25"/>
    <geom name="block_nw" class="block" mesh="hexagon_small" pos="-1.8 2.7 0.25"/>
    <geom name="block_sw" class="block" mesh="hexagon_small" pos="-1.8 -2.7 0.25"/>
  </worldbody>
</mujoco>
