<!-- Indoor world 6, written by worlds/generate.py (python -m worlds.generate):
  5.61 x 4.03 m, 4 rooms along a corridor, 4 doorways 0.50-0.75 m wide, boxes 2, cylinders 5, tables 0.
  Spawn (0.468, 1.410), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_6">
  <custom>
    <numeric name="spawn" data="0.4680 1.4100 -0.5200"/>
  </custom>
  <default>
    <default class="wall"><geom rgba="0.85 0.83 0.78 1"/></default>
    <default class="door_frame"><geom rgba="0.55 0.4 0.25 1"/></default>
    <default class="box"><geom rgba="0.7 0.55 0.35 1"/></default>
    <default class="cylinder"><geom rgba="0.4 0.45 0.6 1"/></default>
    <default class="table_top"><geom rgba="0.6 0.45 0.3 1"/></default>
    <default class="table_leg"><geom rgba="0.35 0.25 0.15 1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3.8070 3.0150 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 1.9650 0.2500" size="2.8070 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -1.9650 0.2500" size="2.8070 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="2.7570 0.0000 0.2500" size="0.0500 1.9650 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-2.7570 0.0000 0.2500" size="0.0500 1.9650 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-2.3200 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="-1.7690 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_a" class="door_frame" type="box" pos="-0.9390 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_b" class="door_frame" type="box" pos="-0.3970 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_a" class="door_frame" type="box" pos="0.2440 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_b" class="door_frame" type="box" pos="1.0320 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_3_a" class="door_frame" type="box" pos="1.6670 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_3_b" class="door_frame" type="box" pos="2.2210 -0.6690 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-2.5485 -0.6690 0.2500" size="0.2085 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="-1.3540 -0.6690 0.2500" size="0.3950 0.0500 0.2500"/>
    <geom name="wall_0_2" class="wall" type="box" pos="-0.0765 -0.6690 0.2500" size="0.3005 0.0500 0.2500"/>
    <geom name="wall_0_3" class="wall" type="box" pos="1.3495 -0.6690 0.2500" size="0.2975 0.0500 0.2500"/>
    <geom name="wall_0_4" class="wall" type="box" pos="2.4990 -0.6690 0.2500" size="0.2580 0.0500 0.2500"/>
    <geom name="wall_1" class="wall" type="box" pos="-1.4690 0.6480 0.2500" size="0.0500 1.3170 0.2500"/>
    <geom name="wall_2" class="wall" type="box" pos="-0.1210 0.6480 0.2500" size="0.0500 1.3170 0.2500"/>
    <geom name="wall_3" class="wall" type="box" pos="1.3280 0.6480 0.2500" size="0.0500 1.3170 0.2500"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="-2.2370 0.1910 0.1550" size="0.1580 0.1550"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-0.4980 0.6500 0.3965" size="0.1210 0.3965"/>
    <geom name="box_0" class="box" type="box" pos="0.4380 0.3160 0.3645" size="0.1670 0.1085 0.3645" quat="0.6532 0.0000 0.0000 0.7572"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="1.5640 1.2700 0.4580" size="0.0890 0.4580"/>
    <geom name="cylinder_3" class="cylinder" type="cylinder" pos="-0.7810 -1.5340 0.4435" size="0.1240 0.4435"/>
    <geom name="cylinder_4" class="cylinder" type="cylinder" pos="-1.6310 -0.8280 0.1855" size="0.0510 0.1855"/>
    <geom name="box_1" class="box" type="box" pos="-1.8000 -1.6840 0.2405" size="0.1645 0.0910 0.2405" quat="0.1527 0.0000 0.0000 0.9883"/>
  </worldbody>
</mujoco>
