<!-- Indoor world 5, written by worlds/generate.py (python -m worlds.generate):
  6.42 x 5.42 m, 3 rooms along a corridor, 3 doorways 0.51-0.70 m wide, boxes 9, cylinders 3, tables 3.
  Spawn (-0.883, -1.487), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_5">
  <custom>
    <numeric name="spawn" data="-0.8830 -1.4870 2.7620"/>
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
    <geom name="floor" type="plane" size="4.2075 3.7120 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 2.6620 0.2500" size="3.2080 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -2.6620 0.2500" size="3.2080 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="3.1580 0.0000 0.2500" size="0.0500 2.6620 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-3.1580 0.0000 0.2500" size="0.0500 2.6620 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-2.6050 -0.6830 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="-2.0510 -0.6830 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_a" class="door_frame" type="box" pos="-0.6520 -0.6830 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_1_b" class="door_frame" type="box" pos="0.0840 -0.6830 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-2.8915 -0.6830 0.2500" size="0.2665 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="-1.3515 -0.6830 0.2500" size="0.6795 0.0500 0.2500"/>
    <geom name="wall_0_2" class="wall" type="box" pos="1.6310 -0.6830 0.2500" size="1.5270 0.0500 0.2500"/>
    <geom name="wall_1" class="wall" type="box" pos="-1.7810 -1.6725 0.2500" size="0.0500 0.9895 0.2500"/>
    <geom name="door_frame_2_a" class="door_frame" type="box" pos="2.0860 0.3330 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_2_b" class="door_frame" type="box" pos="2.7560 0.3330 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_2_0" class="wall" type="box" pos="-0.5460 0.3330 0.2500" size="2.6120 0.0500 0.2500"/>
    <geom name="wall_2_1" class="wall" type="box" pos="2.9670 0.3330 0.2500" size="0.1910 0.0500 0.2500"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-2.6070 -1.6860 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-3.0570 -1.9360 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-3.0570 -1.4360 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-2.1570 -1.9360 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-2.1570 -1.4360 0.3600" size="0.0200 0.3600"/>
    <geom name="box_0" class="box" type="box" pos="-2.5910 -2.4740 0.2965" size="0.2615 0.1065 0.2965"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="0.9460 -2.4120 0.3065" size="0.1060 0.3065"/>
    <geom name="box_1" class="box" type="box" pos="0.6950 -1.3140 0.1735" size="0.0765 0.0840 0.1735"/>
    <geom name="box_2" class="box" type="box" pos="-0.2010 -1.6830 0.3960" size="0.1940 0.1825 0.3960" quat="0.9977 0.0000 0.0000 0.0674"/>
    <geom name="box_3" class="box" type="box" pos="0.9640 -1.6900 0.3080" size="0.2390 0.1930 0.3080"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-1.5660 1.6150 0.4965" size="0.0880 0.4965"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="2.8300 1.0380 0.1560" size="0.0590 0.1560"/>
    <geom name="box_4" class="box" type="box" pos="1.1060 1.5010 0.2835" size="0.1770 0.1365 0.2835"/>
    <geom name="table_1_top" class="table_top" type="box" pos="-1.8560 2.0160 0.7350" size="0.5000 0.3000 0.0150" quat="0.9541 0.0000 0.0000 0.2993"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="-2.0830 1.5540 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="-2.3680 1.9640 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="-1.3440 2.0680 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="-1.6290 2.4780 0.3600" size="0.0200 0.3600"/>
    <geom name="box_5" class="box" type="box" pos="-2.5310 2.4680 0.1950" size="0.0750 0.0885 0.1950" quat="0.9622 0.0000 0.0000 0.2725"/>
    <geom name="box_6" class="box" type="box" pos="-0.7810 2.3440 0.2150" size="0.1565 0.0885 0.2150" quat="0.8329 0.0000 0.0000 0.5534"/>
    <geom name="box_7" class="box" type="box" pos="-2.7200 1.5900 0.1685" size="0.1100 0.2815 0.1685" quat="0.9992 0.0000 0.0000 0.0395"/>
    <geom name="table_2_top" class="table_top" type="box" pos="0.6600 -0.1130 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="0.2100 -0.3630 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="0.2100 0.1370 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="1.1100 -0.3630 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="1.1100 0.1370 0.3600" size="0.0200 0.3600"/>
    <geom name="box_8" class="box" type="box" pos="2.1040 -0.4090 0.1450" size="0.0765 0.0880 0.1450"/>
  </worldbody>
</mujoco>
