<!-- Held-out judge world 'thin' (worlds/README.md, "Held-out judge"): never
  used for training, tuning, calibration or any design choice; only for reporting.
  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this.
  A room of 9 x 7 m with thin things the LiDAR barely sees: twenty poles of radius
  0.010-0.020 m, a cafe table on 0.012 m legs with chairs on 0.008 m legs, a loose chair,
  two wire racks on 0.006 m posts with wire shelves from 0.30 m up (one free-standing, one
  on the north wall), a half wall. Spawn in the south-west facing east. -->
<mujoco model="judge_thin">
  <custom>
    <numeric name="spawn" data="-3.8000 -2.8000 0.0000"/>
  </custom>
  <default>
    <default class="wall"><geom rgba="0.85 0.83 0.78 1"/></default>
    <default class="block"><geom rgba="0.75 0.73 0.68 1"/></default>
    <default class="door_frame"><geom rgba="0.55 0.4 0.25 1"/></default>
    <default class="door_leaf"><geom rgba="0.65 0.5 0.3 1"/></default>
    <default class="partition"><geom rgba="0.45 0.55 0.6 1"/></default>
    <default class="table_top"><geom rgba="0.6 0.45 0.3 1"/></default>
    <default class="table_leg"><geom rgba="0.35 0.25 0.15 1"/></default>
    <default class="chair_seat"><geom rgba="0.3 0.35 0.5 1"/></default>
    <default class="chair_leg"><geom rgba="0.2 0.2 0.2 1"/></default>
    <default class="furniture"><geom rgba="0.4 0.45 0.6 1"/></default>
    <default class="counter"><geom rgba="0.7 0.7 0.72 1"/></default>
    <default class="rack_post"><geom rgba="0.25 0.35 0.7 1"/></default>
    <default class="shelf"><geom rgba="0.8 0.6 0.2 1"/></default>
    <default class="goods"><geom rgba="0.7 0.55 0.35 1"/></default>
    <default class="pole"><geom rgba="0.6 0.6 0.6 1"/></default>
    <default class="plant"><geom rgba="0.3 0.55 0.3 1"/></default>
  </default>
  <worldbody>
    <light pos="0 0 6" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="5.5000 4.5000 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 3.4250 0.5000" size="4.5000 0.0750 0.5000"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -3.4250 0.5000" size="4.5000 0.0750 0.5000"/>
    <geom name="wall_east" class="wall" type="box" pos="4.4250 0.0000 0.5000" size="0.0750 3.5000 0.5000"/>
    <geom name="wall_west" class="wall" type="box" pos="-4.4250 0.0000 0.5000" size="0.0750 3.5000 0.5000"/>
    <geom name="wall_half" class="wall" type="box" pos="-2.7750 0.8000 0.5000" size="1.5750 0.0500 0.5000"/>
    <geom name="pole_0" class="pole" type="cylinder" pos="-3.2000 -2.2000 0.6000" size="0.0100 0.6000"/>
    <geom name="pole_1" class="pole" type="cylinder" pos="-2.0000 -1.3000 0.6500" size="0.0150 0.6500"/>
    <geom name="pole_2" class="pole" type="cylinder" pos="-0.8000 -2.4000 0.7000" size="0.0200 0.7000"/>
    <geom name="pole_3" class="pole" type="cylinder" pos="0.4000 -1.4000 0.7500" size="0.0100 0.7500"/>
    <geom name="pole_4" class="pole" type="cylinder" pos="1.6000 -2.3000 0.8000" size="0.0120 0.8000"/>
    <geom name="pole_5" class="pole" type="cylinder" pos="2.9000 -1.5000 0.8500" size="0.0180 0.8500"/>
    <geom name="pole_6" class="pole" type="cylinder" pos="3.6000 -2.6000 0.9000" size="0.0100 0.9000"/>
    <geom name="pole_7" class="pole" type="cylinder" pos="-3.4000 -0.4000 0.6000" size="0.0200 0.6000"/>
    <geom name="pole_8" class="pole" type="cylinder" pos="-1.9000 0.1000 0.6500" size="0.0100 0.6500"/>
    <geom name="pole_9" class="pole" type="cylinder" pos="2.2000 -0.2000 0.7000" size="0.0150 0.7000"/>
    <geom name="pole_10" class="pole" type="cylinder" pos="3.5000 0.5000 0.7500" size="0.0100 0.7500"/>
    <geom name="pole_11" class="pole" type="cylinder" pos="0.0000 2.0000 0.8000" size="0.0200 0.8000"/>
    <geom name="pole_12" class="pole" type="cylinder" pos="1.6000 2.6000 0.8500" size="0.0100 0.8500"/>
    <geom name="pole_13" class="pole" type="cylinder" pos="3.4000 2.5000 0.9000" size="0.0150 0.9000"/>
    <geom name="pole_14" class="pole" type="cylinder" pos="-3.6000 2.5000 0.6000" size="0.0120 0.6000"/>
    <geom name="pole_15" class="pole" type="cylinder" pos="-0.6000 0.4000 0.6500" size="0.0100 0.6500"/>
    <geom name="pole_16" class="pole" type="cylinder" pos="1.3000 1.3000 0.7000" size="0.0150 0.7000"/>
    <geom name="pole_17" class="pole" type="cylinder" pos="-1.3000 -0.8000 0.7500" size="0.0100 0.7500"/>
    <geom name="pole_18" class="pole" type="cylinder" pos="2.4000 1.0000 0.8000" size="0.0200 0.8000"/>
    <geom name="pole_19" class="pole" type="cylinder" pos="0.2000 -0.5000 0.8500" size="0.0120 0.8500"/>
    <geom name="cafe_table_top" class="table_top" type="box" pos="-2.0000 2.2000 0.7550" size="0.3500 0.3500 0.0150"/>
    <geom name="cafe_table_leg_0" class="table_leg" type="cylinder" pos="-2.3000 1.9000 0.3700" size="0.0120 0.3700"/>
    <geom name="cafe_table_leg_1" class="table_leg" type="cylinder" pos="-2.3000 2.5000 0.3700" size="0.0120 0.3700"/>
    <geom name="cafe_table_leg_2" class="table_leg" type="cylinder" pos="-1.7000 1.9000 0.3700" size="0.0120 0.3700"/>
    <geom name="cafe_table_leg_3" class="table_leg" type="cylinder" pos="-1.7000 2.5000 0.3700" size="0.0120 0.3700"/>
    <geom name="cafe_chair_0_seat" class="chair_seat" type="box" pos="-2.0000 1.7500 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cafe_chair_0_back" class="chair_seat" type="box" pos="-2.0000 1.5600 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cafe_chair_0_leg_0" class="chair_leg" type="cylinder" pos="-1.8100 1.5600 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_0_leg_1" class="chair_leg" type="cylinder" pos="-2.1900 1.5600 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_0_leg_2" class="chair_leg" type="cylinder" pos="-1.8100 1.9400 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_0_leg_3" class="chair_leg" type="cylinder" pos="-2.1900 1.9400 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_1_seat" class="chair_seat" type="box" pos="-2.0000 2.6500 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cafe_chair_1_back" class="chair_seat" type="box" pos="-2.0000 2.8400 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cafe_chair_1_leg_0" class="chair_leg" type="cylinder" pos="-2.1900 2.8400 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_1_leg_1" class="chair_leg" type="cylinder" pos="-1.8100 2.8400 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_1_leg_2" class="chair_leg" type="cylinder" pos="-2.1900 2.4600 0.2100" size="0.0080 0.2100"/>
    <geom name="cafe_chair_1_leg_3" class="chair_leg" type="cylinder" pos="-1.8100 2.4600 0.2100" size="0.0080 0.2100"/>
    <geom name="loose_chair_seat" class="chair_seat" type="box" pos="0.9000 0.6000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="loose_chair_back" class="chair_seat" type="box" pos="0.9000 0.7900 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="loose_chair_leg_0" class="chair_leg" type="cylinder" pos="0.7100 0.7900 0.2100" size="0.0080 0.2100"/>
    <geom name="loose_chair_leg_1" class="chair_leg" type="cylinder" pos="1.0900 0.7900 0.2100" size="0.0080 0.2100"/>
    <geom name="loose_chair_leg_2" class="chair_leg" type="cylinder" pos="0.7100 0.4100 0.2100" size="0.0080 0.2100"/>
    <geom name="loose_chair_leg_3" class="chair_leg" type="cylinder" pos="1.0900 0.4100 0.2100" size="0.0080 0.2100"/>
    <geom name="wire_rack_free_post_0" class="pole" type="cylinder" pos="1.0000 -0.5000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_post_1" class="pole" type="cylinder" pos="2.2000 -0.5000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_post_2" class="pole" type="cylinder" pos="1.0000 -0.0500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_post_3" class="pole" type="cylinder" pos="2.2000 -0.0500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_post_4" class="pole" type="cylinder" pos="1.6000 -0.5000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_post_5" class="pole" type="cylinder" pos="1.6000 -0.0500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_free_shelf_0" class="shelf" type="box" pos="1.6000 -0.2750 0.3020" size="0.6000 0.2250 0.0030"/>
    <geom name="wire_rack_free_shelf_1" class="shelf" type="box" pos="1.6000 -0.2750 0.8020" size="0.6000 0.2250 0.0030"/>
    <geom name="wire_rack_free_shelf_2" class="shelf" type="box" pos="1.6000 -0.2750 1.3020" size="0.6000 0.2250 0.0020"/>
    <geom name="wire_rack_wall_post_0" class="pole" type="cylinder" pos="-0.2000 2.9000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_post_1" class="pole" type="cylinder" pos="1.0000 2.9000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_post_2" class="pole" type="cylinder" pos="-0.2000 3.3500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_post_3" class="pole" type="cylinder" pos="1.0000 3.3500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_post_4" class="pole" type="cylinder" pos="0.4000 2.9000 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_post_5" class="pole" type="cylinder" pos="0.4000 3.3500 0.8000" size="0.0060 0.8000"/>
    <geom name="wire_rack_wall_shelf_0" class="shelf" type="box" pos="0.4000 3.1250 0.3020" size="0.6000 0.2250 0.0030"/>
    <geom name="wire_rack_wall_shelf_1" class="shelf" type="box" pos="0.4000 3.1250 0.8020" size="0.6000 0.2250 0.0030"/>
    <geom name="wire_rack_wall_shelf_2" class="shelf" type="box" pos="0.4000 3.1250 1.3020" size="0.6000 0.2250 0.0020"/>
  </worldbody>
</mujoco>
