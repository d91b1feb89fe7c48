<!--
  A furnished house in the spirit of ROBOTIS turtlebot3_house (turtlebot3_gazebo), static
  obstacles only; the sim attaches the robot. About 15 x 10.5 m outside, five rooms:
  living room (north-west, the spawn), bedroom (south-west), a hall with kitchen table
  through the middle, a second bedroom (north-east) and an office (south-east).
  - walls 0.15 m thick, 1.0 m tall (the LiDAR plane is at 0.171 m; height only matters for
    drawing), named wall_<which>[_<piece>]; every doorway is 1.0 m wide, so the 0.18 m wide
    robot passes with room to spare even when not centred;
  - bookshelves 0.9 x 0.4 x 1.8 m and cabinets 0.45 x 0.45 x 0.8 m (the sizes of the
    Gazebo models the house uses), beds 2.0 x 1.6 x 0.5 m, a sofa 2.0 x 0.8 x 0.45 m;
  - tables 0.75 m tall with 0.04 m legs: the top is far above the LiDAR plane, so a scan
    sees only the four legs, which is what makes tables hard in the real house too.
  Default spawn (-3.0, 1.0) facing +x, in the living room, 1.5 m from the nearest wall.
-->
<mujoco model="house">
  <custom>
    <numeric name="spawn" data="-3.0 1.0 0"/>
  </custom>
  <default>
    <default class="wall">
      <geom type="box" rgba="0.85 0.83 0.78 1"/>
    </default>
    <default class="bookshelf">
      <geom type="box" rgba="0.55 0.35 0.2 1"/>
    </default>
    <default class="cabinet">
      <geom type="box" size="0.225 0.225 0.4" rgba="0.7 0.55 0.35 1"/>
    </default>
    <default class="furniture">
      <geom type="box" rgba="0.4 0.45 0.6 1"/>
    </default>
    <default class="table_top">
      <geom type="box" rgba="0.6 0.45 0.3 1"/>
    </default>
    <default class="table_leg">
      <geom type="cylinder" size="0.02 0.355" rgba="0.35 0.25 0.15 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="9 7 0.1" rgba="0.9 0.9 0.9 1"/>

    <!-- Outer walls; corners overlap so they close. Interior walls with doorways. -->
    <geom name="wall_n" class="wall" pos="0.000 5.250 0.5" size="7.575 0.075 0.5"/>
    <geom name="wall_s" class="wall" pos="0.000 -5.250 0.5" size="7.575 0.075 0.5"/>
    <geom name="wall_w" class="wall" pos="-7.500 0.000 0.5" size="0.075 5.175 0.5"/>
    <geom name="wall_e" class="wall" pos="7.500 0.000 0.5" size="0.075 5.175 0.5"/>
    <geom name="wall_hall_w_1" class="wall" pos="-1.500 -4.338 0.5" size="0.075 0.837 0.5"/>
    <geom name="wall_hall_w_2" class="wall" pos="-1.500 -1.000 0.5" size="0.075 1.500 0.5"/>
    <geom name="wall_hall_w_3" class="wall" pos="-1.500 3.337 0.5" size="0.075 1.837 0.5"/>
    <geom name="wall_hall_e_1" class="wall" pos="3.000 -3.087 0.5" size="0.075 2.087 0.5"/>
    <geom name="wall_hall_e_2" class="wall" pos="3.000 1.250 0.5" size="0.075 1.250 0.5"/>
    <geom name="wall_hall_e_3" class="wall" pos="3.000 4.338 0.5" size="0.075 0.837 0.5"/>
    <geom name="wall_bedroom_1" class="wall" pos="-6.213 -1.000 0.5" size="1.212 0.075 0.5"/>
    <geom name="wall_bedroom_2" class="wall" pos="-2.788 -1.000 0.5" size="1.212 0.075 0.5"/>
    <geom name="wall_office_1" class="wall" pos="4.037 1.000 0.5" size="0.962 0.075 0.5"/>
    <geom name="wall_office_2" class="wall" pos="6.713 1.000 0.5" size="0.712 0.075 0.5"/>

    <!-- Against the walls: centres one half-depth in from the walls' inner faces. -->
    <geom name="bookshelf_1" class="bookshelf" pos="-7.225 3.0 0.9" size="0.2 0.45 0.9"/>
    <geom name="bookshelf_2" class="bookshelf" pos="-6.0 4.975 0.9" size="0.45 0.2 0.9"/>
    <geom name="bookshelf_3" class="bookshelf" pos="7.225 3.0 0.9" size="0.2 0.45 0.9"/>
    <geom name="bookshelf_4" class="bookshelf" pos="0.75 -4.975 0.9" size="0.45 0.2 0.9"/>
    <geom name="cabinet_1" class="cabinet" pos="-7.2 -4.95 0.4"/>
    <geom name="cabinet_2" class="cabinet" pos="2.7 4.95 0.4"/>
    <geom name="cabinet_3" class="cabinet" pos="7.2 -4.95 0.4"/>
    <geom name="cabinet_4" class="cabinet" pos="-1.8 -4.95 0.4"/>
    <geom name="bed_1" class="furniture" pos="-6.4 -3.5 0.25" size="1.0 0.8 0.25"/>
    <geom name="bed_2" class="furniture" pos="5.0 4.375 0.25" size="1.0 0.8 0.25"/>
    <geom name="sofa_1" class="furniture" pos="-3.5 4.775 0.225" size="1.0 0.4 0.225"/>

    <!-- Tables: leg centres 0.05 m in from the top's corners. -->
    <body name="table_1" pos="-4.5 2.5 0">
      <geom name="table_1_top" class="table_top" pos="0 0 0.73" size="0.6 0.4 0.02"/>
      <geom name="table_1_leg_1" class="table_leg" pos="-0.550 -0.350 0.355"/>
      <geom name="table_1_leg_2" class="table_leg" pos="-0.550 0.350 0.355"/>
      <geom name="table_1_leg_3" class="table_leg" pos="0.550 -0.350 0.355"/>
      <geom name="table_1_leg_4" class="table_leg" pos="0.550 0.350 0.355"/>
    </body>
    <body name="table_2" pos="0.75 2.0 0">
      <geom name="table_2_top" class="table_top" pos="0 0 0.73" size="0.7 0.45 0.02"/>
      <geom name="table_2_leg_1" class="table_leg" pos="-0.650 -0.400 0.355"/>
      <geom name="table_2_leg_2" class="table_leg" pos="-0.650 0.400 0.355"/>
      <geom name="table_2_leg_3" class="table_leg" pos="0.650 -0.400 0.355"/>
      <geom name="table_2_leg_4" class="table_leg" pos="0.650 0.400 0.355"/>
    </body>
    <body name="table_3" pos="5.5 -3.0 0">
      <geom name="table_3_top" class="table_top" pos="0 0 0.73" size="0.5 0.3 0.02"/>
      <geom name="table_3_leg_1" class="table_leg" pos="-0.450 -0.250 0.355"/>
      <geom name="table_3_leg_2" class="table_leg" pos="-0.450 0.250 0.355"/>
      <geom name="table_3_leg_3" class="table_leg" pos="0.450 -0.250 0.355"/>
      <geom name="table_3_leg_4" class="table_leg" pos="0.450 0.250 0.355"/>
    </body>
  </worldbody>
</mujoco>
