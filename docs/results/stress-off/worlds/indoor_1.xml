<!-- Indoor world 1, written by worlds/generate.py (python -m worlds.generate):
  5.54 x 5.85 m, 2 rooms, 1 doorways 0.62-0.62 m wide, boxes 6, cylinders 5, tables 3.
  Spawn (-1.943, -0.851), at least 0.3 m from every obstacle whatever the yaw. -->
<mujoco model="indoor_1">
  <custom>
    <numeric name="spawn" data="-1.9430 -0.8510 2.6060"/>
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
    <geom name="floor" type="plane" size="3.7675 3.9255 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 2.8760 0.2500" size="2.7680 0.0500 0.2500"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -2.8760 0.2500" size="2.7680 0.0500 0.2500"/>
    <geom name="wall_east" class="wall" type="box" pos="2.7180 0.0000 0.2500" size="0.0500 2.8760 0.2500"/>
    <geom name="wall_west" class="wall" type="box" pos="-2.7180 0.0000 0.2500" size="0.0500 2.8760 0.2500"/>
    <geom name="door_frame_0_a" class="door_frame" type="box" pos="-0.1220 1.0980 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="door_frame_0_b" class="door_frame" type="box" pos="0.5410 1.0980 0.2600" size="0.0200 0.0700 0.2600"/>
    <geom name="wall_0_0" class="wall" type="box" pos="-1.4300 1.0980 0.2500" size="1.2880 0.0500 0.2500"/>
    <geom name="wall_0_1" class="wall" type="box" pos="1.6395 1.0980 0.2500" size="1.0785 0.0500 0.2500"/>
    <geom name="box_0" class="box" type="box" pos="-0.7830 -0.7210 0.3955" size="0.2925 0.2305 0.3955" quat="0.9815 0.0000 0.0000 0.1913"/>
    <geom name="box_1" class="box" type="box" pos="2.3740 0.3210 0.2505" size="0.1195 0.1825 0.2505"/>
    <geom name="cylinder_0" class="cylinder" type="cylinder" pos="-1.3330 -2.4370 0.4955" size="0.1270 0.4955"/>
    <geom name="box_2" class="box" type="box" pos="-1.0680 0.3270 0.4375" size="0.1395 0.2880 0.4375" quat="0.9094 0.0000 0.0000 0.4160"/>
    <geom name="cylinder_1" class="cylinder" type="cylinder" pos="-1.1800 -0.0700 0.2905" size="0.1580 0.2905"/>
    <geom name="box_3" class="box" type="box" pos="2.5300 -2.1670 0.1930" size="0.0835 0.0955 0.1930"/>
    <geom name="table_0_top" class="table_top" type="box" pos="0.1780 -2.2140 0.7350" size="0.5000 0.3000 0.0150" quat="0.7897 0.0000 0.0000 0.6135"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="0.3090 -2.7120 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-0.1750 -2.5880 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="0.5310 -1.8400 0.3600" size="0.0200 0.3600"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="0.0470 -1.7160 0.3600" size="0.0200 0.3600"/>
    <geom name="cylinder_2" class="cylinder" type="cylinder" pos="1.6010 -0.3350 0.2190" size="0.2240 0.2190"/>
    <geom name="box_4" class="box" type="box" pos="-0.5670 -2.2950 0.3575" size="0.2040 0.1045 0.3575"/>
    <geom name="cylinder_3" class="cylinder" type="cylinder" pos="-0.4100 0.7280 0.2085" size="0.0940 0.2085"/>
    <geom name="box_5" class="box" type="box" pos="1.3720 1.6720 0.1775" size="0.2835 0.0755 0.1775" quat="0.6448 0.0000 0.0000 0.7643"/>
    <geom name="cylinder_4" class="cylinder" type="cylinder" pos="-0.5630 1.6310 0.4000" size="0.1030 0.4000"/>
    <geom name="table_1_top" class="table_top" type="box" pos="1.4020 2.3380 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="0.9520 2.0880 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="0.9520 2.5880 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="1.8520 2.0880 0.3600" size="0.0200 0.3600"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="1.8520 2.5880 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_top" class="table_top" type="box" pos="-1.2210 2.2000 0.7350" size="0.5000 0.3000 0.0150"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="-1.6710 1.9500 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="-1.6710 2.4500 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="-0.7710 1.9500 0.3600" size="0.0200 0.3600"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="-0.7710 2.4500 0.3600" size="0.0200 0.3600"/>
  </worldbody>
</mujoco>
