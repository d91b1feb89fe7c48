<!-- Indoor world 4, written by worlds/generate.py (python -m worlds.generate):
  6.83 x 4.53 m, 5 rooms along a corridor, 5 doorways 0.55-0.79 m wide, boxes 3, cylinders 7, tables 4.
  Spawn (2.810, -0.842), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_4">
  <custom>
    <numeric name="spawn" data="2.8100 -0.8420 -1.5060"/>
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
    <geom name="floor" type="plane" size="4.4145 3.2670 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 2.2170 0.2500" size="3.4150 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -2.2170 0.2500" size="3.4150 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="3.3650 0.0000 0.2500" size="0.0500 2.2170 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-3.3650 0.0000 0.2500" size="0.0500 2.2170 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-3.0060 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="-2.1950 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_a" class="door_frame" type="box" pos="-1.0030 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_b" class="door_frame" type="box" pos="-0.3340 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_a" class="door_frame" type="box" pos="0.5240 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_b" class="door_frame" type="box" pos="1.3590 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_3_a" class="door_frame" type="box" pos="2.2590 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_3_b" class="door_frame" type="box" pos="3.0900 -0.3340 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-3.1955 -0.3340 0.2500" size="0.1695 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="-1.5990 -0.3340 0.2500" size="0.5760 0.0500 0.2500"/>
    <geom name="wall_0_2" class="wall" type="box" pos="0.0950 -0.3340 0.2500" size="0.4090 0.0500 0.2500"/>
    <geom name="wall_0_3" class="wall" type="box" pos="1.8090 -0.3340 0.2500" size="0.4300 0.0500 0.2500"/>
    <geom name="wall_0_4" class="wall" type="box" pos="3.2375 -0.3340 0.2500" size="0.1275 0.0500 0.2500"/>
    <geom name="wall_1" class="wall" type="box" pos="-1.8280 -1.2755 0.2500" size="0.0500 0.9415 0.2500"/>
    <geom name="wall_2" class="wall" type="box" pos="0.0850 -1.2755 0.2500" size="0.0500 0.9415 0.2500"/>
    <geom name="wall_3" class="wall" type="box" pos="1.9170 -1.2755 0.2500" size="0.0500 0.9415 0.2500"/>
    <geom name="door_frame_4_a" class="door_frame" type="box" pos="0.3130 0.8480 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_4_b" class="door_frame" type="box" pos="0.9060 0.8480 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_4_0" class="wall" type="box" pos="-1.5360 0.8480 0.2500" size="1.8290 0.0500 0.2500"/>
    <geom name="wall_4_1" class="wall" type="box" pos="2.1455 0.8480 0.2500" size="1.2195 0.0500 0.2500"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-2.4790 -1.6890 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-2.9290 -1.9390 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-2.9290 -1.4390 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-2.0290 -1.9390 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-2.0290 -1.4390 0.3600" size="0.0200 0.3600"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="-0.9150 -1.7800 0.2170" size="0.2040 0.2170"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-1.2780 -1.4960 0.3250" size="0.1360 0.3250"/>
    <geom name="table_1_top" class="table_top" type="box" pos="0.8190 -1.6190 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="0.3690 -1.8690 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="0.3690 -1.3690 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="1.2690 -1.8690 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="1.2690 -1.3690 0.3600" size="0.0200 0.3600"/>
    <geom name="box_0" class="box" type="box" pos="1.5810 -1.4680 0.3765" size="0.1615 0.2840 0.3765"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="2.4670 -1.6650 0.3715" size="0.2250 0.3715"/>
    <geom name="table_2_top" class="table_top" type="box" pos="2.5840 1.5810 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="2.1340 1.3310 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="2.1340 1.8310 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="3.0340 1.3310 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="3.0340 1.8310 0.3600" size="0.0200 0.3600"/>
    <geom name="table_3_top" class="table_top" type="box" pos="-2.1860 1.2160 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_3_leg_0" class="table_leg" type="cylinder" pos="-2.6360 0.9660 0.3600" size="0.0200 0.3600"/>
    <geom name="table_3_leg_1" class="table_leg" type="cylinder" pos="-2.6360 1.4660 0.3600" size="0.0200 0.3600"/>
    <geom name="table_3_leg_2" class="table_leg" type="cylinder" pos="-1.7360 0.9660 0.3600" size="0.0200 0.3600"/>
    <geom name="table_3_leg_3" class="table_leg" type="cylinder" pos="-1.7360 1.4660 0.3600" size="0.0200 0.3600"/>
    <geom name="box_1" class="box" type="box" pos="1.2250 1.8220 0.3745" size="0.1285 0.1500 0.3745" quat="0.9882 0.0000 0.0000 0.1529"/>
    <geom name="cylinder_3" class="cylinder" type="cylinder" pos="-1.1530 1.8590 0.4440" size="0.1740 0.4440"/>
    <geom name="cylinder_4" class="cylinder" type="cylinder" pos="-0.4400 1.8850 0.3920" size="0.0500 0.3920"/>
    <geom name="cylinder_5" class="cylinder" type="cylinder" pos="1.5400 0.3010 0.2655" size="0.0780 0.2655"/>
    <geom name="cylinder_6" class="cylinder" type="cylinder" pos="-1.6680 -0.1270 0.3835" size="0.0800 0.3835"/>
    <geom name="box_2" class="box" type="box" pos="0.0080 0.3650 0.1395" size="0.1920 0.1040 0.1395" quat="0.9955 0.0000 0.0000 0.0949"/>
  </worldbody>
</mujoco>
