<!-- Indoor world 3, written by worlds/generate.py (python -m worlds.generate):
  4.26 x 3.71 m, 2 rooms, 1 doorways 0.55-0.55 m wide, boxes 2, cylinders 4, tables 1.
  Spawn (1.146, -0.530), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_3">
  <custom>
    <numeric name="spawn" data="1.1460 -0.5300 -0.6720"/>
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
    <geom name="floor" type="plane" size="3.1285 2.8550 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 1.8050 0.2500" size="2.1290 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -1.8050 0.2500" size="2.1290 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="2.0790 0.0000 0.2500" size="0.0500 1.8050 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-2.0790 0.0000 0.2500" size="0.0500 1.8050 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="0.4170 -0.0250 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="1.0050 -0.0250 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-0.8410 -0.0250 0.2500" size="1.2380 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="1.5520 -0.0250 0.2500" size="0.5270 0.0500 0.2500"/>
    <geom name="box_0" class="box" type="box" pos="0.0680 -1.0320 0.2175" size="0.2410 0.2900 0.2175"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="0.7960 -1.2630 0.2600" size="0.1100 0.2600"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-0.1160 1.3630 0.1820" size="0.1250 0.1820"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="1.7510 0.3830 0.4095" size="0.1100 0.4095"/>
    <geom name="cylinder_3" class="cylinder" type="cylinder" pos="-1.1410 1.4610 0.4370" size="0.1870 0.4370"/>
    <geom name="box_1" class="box" type="box" pos="1.1650 1.3920 0.1945" size="0.0940 0.1185 0.1945" quat="0.8365 0.0000 0.0000 0.5480"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-0.4520 0.6830 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-0.9020 0.4330 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-0.9020 0.9330 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-0.0020 0.4330 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-0.0020 0.9330 0.3600" size="0.0200 0.3600"/>
  </worldbody>
</mujoco>
