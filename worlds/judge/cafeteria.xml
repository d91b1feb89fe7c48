<!-- Held-out judge world 'cafeteria' (worlds/README.md, "Held-out judge"): never
  used for training, tuning, calibration or any design choice; only for reporting.
  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this.
  A cafeteria hall, 10 x 8 m: a free-standing serving counter with a staff aisle behind
  it, four tables for two (four legs, four-legged chairs), two long tables with solid
  benches either side of a column, a window bar with drum stools, a tray return, bins.
  Spawn between the long tables facing north. -->
<mujoco model="judge_cafeteria">
  <custom>
    <numeric name="spawn" data="0.0000 -0.2000 1.5708"/>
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
    <geom name="floor" type="plane" size="6.0000 5.0000 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 3.9250 0.5000" size="5.0000 0.0750 0.5000"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -3.9250 0.5000" size="5.0000 0.0750 0.5000"/>
    <geom name="wall_east" class="wall" type="box" pos="4.9250 0.0000 0.5000" size="0.0750 4.0000 0.5000"/>
    <geom name="wall_west" class="wall" type="box" pos="-4.9250 0.0000 0.5000" size="0.0750 4.0000 0.5000"/>
    <geom name="serving_counter" class="counter" type="box" pos="-0.5000 2.8500 0.4750" size="2.5000 0.2500 0.4750"/>
    <geom name="drinks_fridge" class="furniture" type="box" pos="4.1250 3.5250 0.9500" size="0.7250 0.3250 0.9500"/>
    <geom name="table_0_top" class="table_top" type="box" pos="-3.3000 1.0000 0.7550" size="0.4000 0.4000 0.0150"/>
    <geom name="table_0_leg_0" class="table_leg" type="cylinder" pos="-3.6500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_0_leg_1" class="table_leg" type="cylinder" pos="-3.6500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_0_leg_2" class="table_leg" type="cylinder" pos="-2.9500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_0_leg_3" class="table_leg" type="cylinder" pos="-2.9500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_0_chair_0_seat" class="chair_seat" type="box" pos="-3.8000 1.0000 0.4350" size="0.2100 0.2100 0.0150"/>
    <geom name="table_0_chair_0_back" class="chair_seat" type="box" pos="-3.9900 1.0000 0.6500" size="0.0200 0.2100 0.2000"/>
    <geom name="table_0_chair_0_leg_0" class="chair_leg" type="cylinder" pos="-3.9900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_0_leg_1" class="chair_leg" type="cylinder" pos="-3.9900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_0_leg_2" class="chair_leg" type="cylinder" pos="-3.6100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_0_leg_3" class="chair_leg" type="cylinder" pos="-3.6100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_1_seat" class="chair_seat" type="box" pos="-2.8000 1.0000 0.4350" size="0.2100 0.2100 0.0150" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_0_chair_1_back" class="chair_seat" type="box" pos="-2.6100 1.0000 0.6500" size="0.0200 0.2100 0.2000" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_0_chair_1_leg_0" class="chair_leg" type="cylinder" pos="-2.6100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_1_leg_1" class="chair_leg" type="cylinder" pos="-2.6100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_1_leg_2" class="chair_leg" type="cylinder" pos="-2.9900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_0_chair_1_leg_3" class="chair_leg" type="cylinder" pos="-2.9900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_top" class="table_top" type="box" pos="-0.9000 1.0000 0.7550" size="0.4000 0.4000 0.0150"/>
    <geom name="table_1_leg_0" class="table_leg" type="cylinder" pos="-1.2500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_1_leg_1" class="table_leg" type="cylinder" pos="-1.2500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_1_leg_2" class="table_leg" type="cylinder" pos="-0.5500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_1_leg_3" class="table_leg" type="cylinder" pos="-0.5500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_1_chair_0_seat" class="chair_seat" type="box" pos="-1.4000 1.0000 0.4350" size="0.2100 0.2100 0.0150"/>
    <geom name="table_1_chair_0_back" class="chair_seat" type="box" pos="-1.5900 1.0000 0.6500" size="0.0200 0.2100 0.2000"/>
    <geom name="table_1_chair_0_leg_0" class="chair_leg" type="cylinder" pos="-1.5900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_0_leg_1" class="chair_leg" type="cylinder" pos="-1.5900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_0_leg_2" class="chair_leg" type="cylinder" pos="-1.2100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_0_leg_3" class="chair_leg" type="cylinder" pos="-1.2100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_1_seat" class="chair_seat" type="box" pos="-0.4000 1.0000 0.4350" size="0.2100 0.2100 0.0150" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_1_chair_1_back" class="chair_seat" type="box" pos="-0.2100 1.0000 0.6500" size="0.0200 0.2100 0.2000" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_1_chair_1_leg_0" class="chair_leg" type="cylinder" pos="-0.2100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_1_leg_1" class="chair_leg" type="cylinder" pos="-0.2100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_1_leg_2" class="chair_leg" type="cylinder" pos="-0.5900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_1_chair_1_leg_3" class="chair_leg" type="cylinder" pos="-0.5900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_top" class="table_top" type="box" pos="1.5000 1.0000 0.7550" size="0.4000 0.4000 0.0150"/>
    <geom name="table_2_leg_0" class="table_leg" type="cylinder" pos="1.1500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_2_leg_1" class="table_leg" type="cylinder" pos="1.1500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_2_leg_2" class="table_leg" type="cylinder" pos="1.8500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_2_leg_3" class="table_leg" type="cylinder" pos="1.8500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_2_chair_0_seat" class="chair_seat" type="box" pos="1.0000 1.0000 0.4350" size="0.2100 0.2100 0.0150"/>
    <geom name="table_2_chair_0_back" class="chair_seat" type="box" pos="0.8100 1.0000 0.6500" size="0.0200 0.2100 0.2000"/>
    <geom name="table_2_chair_0_leg_0" class="chair_leg" type="cylinder" pos="0.8100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_0_leg_1" class="chair_leg" type="cylinder" pos="0.8100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_0_leg_2" class="chair_leg" type="cylinder" pos="1.1900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_0_leg_3" class="chair_leg" type="cylinder" pos="1.1900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_1_seat" class="chair_seat" type="box" pos="2.0000 1.0000 0.4350" size="0.2100 0.2100 0.0150" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_2_chair_1_back" class="chair_seat" type="box" pos="2.1900 1.0000 0.6500" size="0.0200 0.2100 0.2000" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_2_chair_1_leg_0" class="chair_leg" type="cylinder" pos="2.1900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_1_leg_1" class="chair_leg" type="cylinder" pos="2.1900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_1_leg_2" class="chair_leg" type="cylinder" pos="1.8100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_2_chair_1_leg_3" class="chair_leg" type="cylinder" pos="1.8100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_top" class="table_top" type="box" pos="3.7000 1.0000 0.7550" size="0.4000 0.4000 0.0150"/>
    <geom name="table_3_leg_0" class="table_leg" type="cylinder" pos="3.3500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_3_leg_1" class="table_leg" type="cylinder" pos="3.3500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_3_leg_2" class="table_leg" type="cylinder" pos="4.0500 0.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_3_leg_3" class="table_leg" type="cylinder" pos="4.0500 1.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="table_3_chair_0_seat" class="chair_seat" type="box" pos="3.2000 1.0000 0.4350" size="0.2100 0.2100 0.0150"/>
    <geom name="table_3_chair_0_back" class="chair_seat" type="box" pos="3.0100 1.0000 0.6500" size="0.0200 0.2100 0.2000"/>
    <geom name="table_3_chair_0_leg_0" class="chair_leg" type="cylinder" pos="3.0100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_0_leg_1" class="chair_leg" type="cylinder" pos="3.0100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_0_leg_2" class="chair_leg" type="cylinder" pos="3.3900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_0_leg_3" class="chair_leg" type="cylinder" pos="3.3900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_1_seat" class="chair_seat" type="box" pos="4.2000 1.0000 0.4350" size="0.2100 0.2100 0.0150" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_3_chair_1_back" class="chair_seat" type="box" pos="4.3900 1.0000 0.6500" size="0.0200 0.2100 0.2000" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="table_3_chair_1_leg_0" class="chair_leg" type="cylinder" pos="4.3900 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_1_leg_1" class="chair_leg" type="cylinder" pos="4.3900 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_1_leg_2" class="chair_leg" type="cylinder" pos="4.0100 1.1900 0.2100" size="0.0120 0.2100"/>
    <geom name="table_3_chair_1_leg_3" class="chair_leg" type="cylinder" pos="4.0100 0.8100 0.2100" size="0.0120 0.2100"/>
    <geom name="long_table_0_top" class="table_top" type="box" pos="-2.3000 -1.0000 0.7550" size="1.2000 0.4000 0.0150"/>
    <geom name="long_table_0_leg_0" class="table_leg" type="cylinder" pos="-3.4500 -1.3500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_0_leg_1" class="table_leg" type="cylinder" pos="-3.4500 -0.6500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_0_leg_2" class="table_leg" type="cylinder" pos="-1.1500 -1.3500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_0_leg_3" class="table_leg" type="cylinder" pos="-1.1500 -0.6500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_0_bench_s" class="furniture" type="box" pos="-2.3000 -1.5750 0.2250" size="1.1000 0.1750 0.2250"/>
    <geom name="long_table_0_bench_n" class="furniture" type="box" pos="-2.3000 -0.4250 0.2250" size="1.1000 0.1750 0.2250"/>
    <geom name="long_table_1_top" class="table_top" type="box" pos="2.3000 -1.0000 0.7550" size="1.2000 0.4000 0.0150"/>
    <geom name="long_table_1_leg_0" class="table_leg" type="cylinder" pos="1.1500 -1.3500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_1_leg_1" class="table_leg" type="cylinder" pos="1.1500 -0.6500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_1_leg_2" class="table_leg" type="cylinder" pos="3.4500 -1.3500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_1_leg_3" class="table_leg" type="cylinder" pos="3.4500 -0.6500 0.3700" size="0.0300 0.3700"/>
    <geom name="long_table_1_bench_s" class="furniture" type="box" pos="2.3000 -1.5750 0.2250" size="1.1000 0.1750 0.2250"/>
    <geom name="long_table_1_bench_n" class="furniture" type="box" pos="2.3000 -0.4250 0.2250" size="1.1000 0.1750 0.2250"/>
    <geom name="column" class="wall" type="box" pos="0.0000 -1.0000 0.5000" size="0.2000 0.2000 0.5000"/>
    <geom name="window_bar" class="counter" type="box" pos="-1.9250 -3.6500 0.5250" size="2.9250 0.2000 0.5250"/>
    <geom name="stool_0" class="chair_seat" type="cylinder" pos="-4.1000 -3.0500 0.3750" size="0.1700 0.3750"/>
    <geom name="stool_1" class="chair_seat" type="cylinder" pos="-3.0000 -3.0500 0.3750" size="0.1700 0.3750"/>
    <geom name="stool_2" class="chair_seat" type="cylinder" pos="-1.9000 -3.0500 0.3750" size="0.1700 0.3750"/>
    <geom name="stool_3" class="chair_seat" type="cylinder" pos="-0.8000 -3.0500 0.3750" size="0.1700 0.3750"/>
    <geom name="stool_4" class="chair_seat" type="cylinder" pos="0.3000 -3.0500 0.3750" size="0.1700 0.3750"/>
    <geom name="tray_return" class="furniture" type="box" pos="4.5750 -2.6000 0.5000" size="0.2750 0.6000 0.5000"/>
    <geom name="bin_0" class="furniture" type="cylinder" pos="2.6000 -3.6000 0.4000" size="0.2200 0.4000"/>
    <geom name="bin_1" class="furniture" type="cylinder" pos="3.0800 -3.6000 0.4000" size="0.2200 0.4000"/>
  </worldbody>
</mujoco>
