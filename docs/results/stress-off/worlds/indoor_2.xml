<!-- Indoor world 2, written by worlds/generate.py (python -m worlds.generate):
  4.79 x 3.90 m, 3 rooms along a corridor, 3 doorways 0.55-0.70 m wide, boxes 5, cylinders 1, tables 3.
  Spawn (1.382, 1.328), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_2">
  <custom>
    <numeric name="spawn" data="1.3820 1.3280 1.1870"/>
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
    <geom name="floor" type="plane" size="3.3925 2.9475 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 1.8970 0.2500" size="2.3930 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -1.8970 0.2500" size="2.3930 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="2.3430 0.0000 0.2500" size="0.0500 1.8970 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-2.3430 0.0000 0.2500" size="0.0500 1.8970 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-2.0380 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="-1.3800 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_a" class="door_frame" type="box" pos="-0.6770 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_b" class="door_frame" type="box" pos="-0.0920 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_a" class="door_frame" type="box" pos="0.9240 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_b" class="door_frame" type="box" pos="1.6650 0.7170 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-2.2005 0.7170 0.2500" size="0.1425 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="-1.0285 0.7170 0.2500" size="0.3315 0.0500 0.2500"/>
    <geom name="wall_0_2" class="wall" type="box" pos="0.4160 0.7170 0.2500" size="0.4880 0.0500 0.2500"/>
    <geom name="wall_0_3" class="wall" type="box" pos="2.0140 0.7170 0.2500" size="0.3290 0.0500 0.2500"/>
    <geom name="wall_1" class="wall" type="box" pos="-1.0830 -0.5900 0.2500" size="0.0500 1.3070 0.2500"/>
    <geom name="wall_2" class="wall" type="box" pos="0.3560 -0.5900 0.2500" size="0.0500 1.3070 0.2500"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-1.7760 -1.0470 0.7350" size="0.5000 0.3000 0.0150" quat="0.8185 0.0000 0.0000 0.5745"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-1.6940 -1.5550 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-2.1640 -1.3850 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-1.3880 -0.7090 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-1.8580 -0.5390 0.3600" size="0.0200 0.3600"/>
    <geom name="box_0" class="box" type="box" pos="-1.3720 -1.7140 0.2080" size="0.2135 0.0945 0.2080"/>
    <geom name="box_1" class="box" type="box" pos="-0.0770 -1.3630 0.1260" size="0.1400 0.0985 0.1260"/>
    <geom name="table_1_top" class="table_top" type="box" pos="-0.2450 -0.2720 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="-0.6950 -0.5220 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="-0.6950 -0.0220 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="0.2050 -0.5220 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="0.2050 -0.0220 0.3600" size="0.0200 0.3600"/>
    <geom name="box_2" class="box" type="box" pos="0.6960 -0.5450 0.3645" size="0.1860 0.2805 0.3645"/>
    <geom name="table_2_top" class="table_top" type="box" pos="1.5660 -1.1350 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="1.1160 -1.3850 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="1.1160 -0.8850 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="2.0160 -1.3850 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="2.0160 -0.8850 0.3600" size="0.0200 0.3600"/>
    <geom name="box_3" class="box" type="box" pos="1.2070 -0.1900 0.1960" size="0.1545 0.2200 0.1960"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="-0.9670 1.1160 0.2550" size="0.0860 0.2550"/>
    <geom name="box_4" class="box" type="box" pos="-0.8670 1.5500 0.1645" size="0.1285 0.1120 0.1645" quat="0.7475 0.0000 0.0000 0.6643"/>
  </worldbody>
</mujoco>
