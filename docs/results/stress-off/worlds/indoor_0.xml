<!-- Indoor world 0, written by worlds/generate.py (python -m worlds.generate):
  5.91 x 3.81 m, 3 rooms along a corridor, 3 doorways 0.50-0.78 m wide, boxes 2, cylinders 3, tables 3.
  Spawn (-1.881, 1.221), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_0">
  <custom>
    <numeric name="spawn" data="-1.8810 1.2210 -1.3820"/>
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
    <geom name="floor" type="plane" size="3.9555 2.9045 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 1.8550 0.2500" size="2.9550 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -1.8550 0.2500" size="2.9550 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="2.9050 0.0000 0.2500" size="0.0500 1.8550 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-2.9050 0.0000 0.2500" size="0.0500 1.8550 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-1.7870 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="-0.9660 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_a" class="door_frame" type="box" pos="0.2200 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_b" class="door_frame" type="box" pos="0.7610 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_a" class="door_frame" type="box" pos="1.8940 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_b" class="door_frame" type="box" pos="2.4440 -0.6110 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-2.3560 -0.6110 0.2500" size="0.5490 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="-0.3730 -0.6110 0.2500" size="0.5730 0.0500 0.2500"/>
    <geom name="wall_0_2" class="wall" type="box" pos="1.3275 -0.6110 0.2500" size="0.5465 0.0500 0.2500"/>
    <geom name="wall_0_3" class="wall" type="box" pos="2.6845 -0.6110 0.2500" size="0.2205 0.0500 0.2500"/>
    <geom name="wall_1" class="wall" type="box" pos="-0.5040 0.6220 0.2500" size="0.0500 1.2330 0.2500"/>
    <geom name="wall_2" class="wall" type="box" pos="1.1070 0.6220 0.2500" size="0.0500 1.2330 0.2500"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-1.4390 0.3470 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-1.8890 0.0970 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-1.8890 0.5970 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-0.9890 0.0970 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-0.9890 0.5970 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_top" class="table_top" type="box" pos="-1.9010 1.1770 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="-2.3510 0.9270 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="-2.3510 1.4270 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="-1.4510 0.9270 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="-1.4510 1.4270 0.3600" size="0.0200 0.3600"/>
    <geom name="box_0" class="box" type="box" pos="-0.1030 1.3360 0.2690" size="0.1350 0.1965 0.2690"/>
    <geom name="table_2_top" class="table_top" type="box" pos="1.6970 1.1210 0.7350" size="0.5000 0.3000 0.0150" quat="0.6989 0.0000 0.0000 0.7153"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="1.9570 0.6770 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="1.4580 0.6650 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="1.9360 1.5770 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="1.4370 1.5650 0.3600" size="0.0200 0.3600"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="2.1810 0.9890 0.4420" size="0.0630 0.4420"/>
    <geom name="box_1" class="box" type="box" pos="1.6510 -0.8910 0.2605" size="0.1255 0.1565 0.2605" quat="0.3139 0.0000 0.0000 0.9495"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-2.2120 -1.3390 0.1985" size="0.2200 0.1985"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="-0.6190 -0.9440 0.4040" size="0.0750 0.4040"/>
  </worldbody>
</mujoco>
