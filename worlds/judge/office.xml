<!-- Held-out judge world 'office' (worlds/README.md, "Held-out judge"): never
  used for training, tuning, calibration or any design choice; only for reporting.
  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this.
  An open-plan office, 10 x 8 m: two clusters of four cubicles (partitions 0.06 m thick,
  1.2 m tall; desks seen by their legs, drawer pedestals, four-legged chairs), aisles
  1.0-1.15 m; two meeting rooms behind 0.9 m doorways, tables and chairs; a kitchenette.
  Spawn in the west meeting room facing east, along its table towards the doorway. -->
<mujoco model="judge_office">
  <custom>
    <numeric name="spawn" data="-4.3000 2.0000 0.0000"/>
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
    <geom name="wall_meeting_door_0_a" class="door_frame" type="box" pos="-2.6250 1.5000 0.5100" size="0.0250 0.0700 0.5100"/>
    <geom name="wall_meeting_door_0_b" class="door_frame" type="box" pos="-1.6750 1.5000 0.5100" size="0.0250 0.0700 0.5100"/>
    <geom name="wall_meeting_door_1_a" class="door_frame" type="box" pos="0.0750 1.5000 0.5100" size="0.0250 0.0700 0.5100"/>
    <geom name="wall_meeting_door_1_b" class="door_frame" type="box" pos="1.0250 1.5000 0.5100" size="0.0250 0.0700 0.5100"/>
    <geom name="wall_meeting_0" class="wall" type="box" pos="-3.7500 1.5000 0.5000" size="1.1000 0.0500 0.5000"/>
    <geom name="wall_meeting_1" class="wall" type="box" pos="-0.8000 1.5000 0.5000" size="0.8500 0.0500 0.5000"/>
    <geom name="wall_meeting_2" class="wall" type="box" pos="1.7750 1.5000 0.5000" size="0.7250 0.0500 0.5000"/>
    <geom name="wall_meeting_divider" class="wall" type="box" pos="-1.0000 2.7000 0.5000" size="0.0500 1.1500 0.5000"/>
    <geom name="wall_meeting_east" class="wall" type="box" pos="2.5000 2.6500 0.5000" size="0.0500 1.2000 0.5000"/>
    <geom name="meeting_a_table_top" class="table_top" type="box" pos="-2.9500 2.9500 0.7550" size="1.0000 0.4500 0.0150"/>
    <geom name="meeting_a_table_leg_0" class="table_leg" type="cylinder" pos="-3.9000 2.5500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_a_table_leg_1" class="table_leg" type="cylinder" pos="-3.9000 3.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_a_table_leg_2" class="table_leg" type="cylinder" pos="-2.0000 2.5500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_a_table_leg_3" class="table_leg" type="cylinder" pos="-2.0000 3.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_a_chair_0_seat" class="chair_seat" type="box" pos="-3.4500 2.4000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_a_chair_0_back" class="chair_seat" type="box" pos="-3.4500 2.2100 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_a_chair_0_leg_0" class="chair_leg" type="cylinder" pos="-3.2600 2.2100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_0_leg_1" class="chair_leg" type="cylinder" pos="-3.6400 2.2100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_0_leg_2" class="chair_leg" type="cylinder" pos="-3.2600 2.5900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_0_leg_3" class="chair_leg" type="cylinder" pos="-3.6400 2.5900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_1_seat" class="chair_seat" type="box" pos="-3.4500 3.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_a_chair_1_back" class="chair_seat" type="box" pos="-3.4500 3.6900 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_a_chair_1_leg_0" class="chair_leg" type="cylinder" pos="-3.6400 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_1_leg_1" class="chair_leg" type="cylinder" pos="-3.2600 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_1_leg_2" class="chair_leg" type="cylinder" pos="-3.6400 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_1_leg_3" class="chair_leg" type="cylinder" pos="-3.2600 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_2_seat" class="chair_seat" type="box" pos="-2.4500 2.4000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_a_chair_2_back" class="chair_seat" type="box" pos="-2.4500 2.2100 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_a_chair_2_leg_0" class="chair_leg" type="cylinder" pos="-2.2600 2.2100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_2_leg_1" class="chair_leg" type="cylinder" pos="-2.6400 2.2100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_2_leg_2" class="chair_leg" type="cylinder" pos="-2.2600 2.5900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_2_leg_3" class="chair_leg" type="cylinder" pos="-2.6400 2.5900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_3_seat" class="chair_seat" type="box" pos="-2.4500 3.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_a_chair_3_back" class="chair_seat" type="box" pos="-2.4500 3.6900 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_a_chair_3_leg_0" class="chair_leg" type="cylinder" pos="-2.6400 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_3_leg_1" class="chair_leg" type="cylinder" pos="-2.2600 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_3_leg_2" class="chair_leg" type="cylinder" pos="-2.6400 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_3_leg_3" class="chair_leg" type="cylinder" pos="-2.2600 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_4_seat" class="chair_seat" type="box" pos="-4.0500 2.9500 0.4350" size="0.2100 0.2100 0.0150"/>
    <geom name="meeting_a_chair_4_back" class="chair_seat" type="box" pos="-4.2400 2.9500 0.6500" size="0.0200 0.2100 0.2000"/>
    <geom name="meeting_a_chair_4_leg_0" class="chair_leg" type="cylinder" pos="-4.2400 2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_4_leg_1" class="chair_leg" type="cylinder" pos="-4.2400 3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_4_leg_2" class="chair_leg" type="cylinder" pos="-3.8600 2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_4_leg_3" class="chair_leg" type="cylinder" pos="-3.8600 3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_5_seat" class="chair_seat" type="box" pos="-1.8500 2.9500 0.4350" size="0.2100 0.2100 0.0150" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="meeting_a_chair_5_back" class="chair_seat" type="box" pos="-1.6600 2.9500 0.6500" size="0.0200 0.2100 0.2000" quat="-0.0002 0.0000 0.0000 1.0000"/>
    <geom name="meeting_a_chair_5_leg_0" class="chair_leg" type="cylinder" pos="-1.6600 3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_5_leg_1" class="chair_leg" type="cylinder" pos="-1.6600 2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_5_leg_2" class="chair_leg" type="cylinder" pos="-2.0400 3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_a_chair_5_leg_3" class="chair_leg" type="cylinder" pos="-2.0400 2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_table_top" class="table_top" type="box" pos="0.9000 3.0000 0.7550" size="0.8000 0.4000 0.0150"/>
    <geom name="meeting_b_table_leg_0" class="table_leg" type="cylinder" pos="0.1500 2.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_b_table_leg_1" class="table_leg" type="cylinder" pos="0.1500 3.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_b_table_leg_2" class="table_leg" type="cylinder" pos="1.6500 2.6500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_b_table_leg_3" class="table_leg" type="cylinder" pos="1.6500 3.3500 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_b_chair_0_seat" class="chair_seat" type="box" pos="0.5000 2.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_b_chair_0_back" class="chair_seat" type="box" pos="0.5000 2.3100 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_b_chair_0_leg_0" class="chair_leg" type="cylinder" pos="0.6900 2.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_0_leg_1" class="chair_leg" type="cylinder" pos="0.3100 2.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_0_leg_2" class="chair_leg" type="cylinder" pos="0.6900 2.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_0_leg_3" class="chair_leg" type="cylinder" pos="0.3100 2.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_1_seat" class="chair_seat" type="box" pos="0.5000 3.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_b_chair_1_back" class="chair_seat" type="box" pos="0.5000 3.6900 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_b_chair_1_leg_0" class="chair_leg" type="cylinder" pos="0.3100 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_1_leg_1" class="chair_leg" type="cylinder" pos="0.6900 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_1_leg_2" class="chair_leg" type="cylinder" pos="0.3100 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_1_leg_3" class="chair_leg" type="cylinder" pos="0.6900 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_2_seat" class="chair_seat" type="box" pos="1.3000 2.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_b_chair_2_back" class="chair_seat" type="box" pos="1.3000 2.3100 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_b_chair_2_leg_0" class="chair_leg" type="cylinder" pos="1.4900 2.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_2_leg_1" class="chair_leg" type="cylinder" pos="1.1100 2.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_2_leg_2" class="chair_leg" type="cylinder" pos="1.4900 2.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_2_leg_3" class="chair_leg" type="cylinder" pos="1.1100 2.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_3_seat" class="chair_seat" type="box" pos="1.3000 3.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_b_chair_3_back" class="chair_seat" type="box" pos="1.3000 3.6900 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_b_chair_3_leg_0" class="chair_leg" type="cylinder" pos="1.1100 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_3_leg_1" class="chair_leg" type="cylinder" pos="1.4900 3.6900 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_3_leg_2" class="chair_leg" type="cylinder" pos="1.1100 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_chair_3_leg_3" class="chair_leg" type="cylinder" pos="1.4900 3.3100 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_b_plant" class="plant" type="cylinder" pos="2.1500 1.8500 0.4500" size="0.1800 0.4500"/>
    <geom name="kitchen_counter" class="counter" type="box" pos="3.9750 3.5500 0.4600" size="0.8750 0.3000 0.4600"/>
    <geom name="kitchen_fridge" class="furniture" type="box" pos="2.8250 3.5000 0.9000" size="0.2750 0.3500 0.9000"/>
    <geom name="kitchen_table_top" class="table_top" type="box" pos="3.7500 2.2000 1.0350" size="0.4000 0.4000 0.0150"/>
    <geom name="kitchen_table_leg_0" class="table_leg" type="cylinder" pos="3.4000 1.8500 0.5100" size="0.0250 0.5100"/>
    <geom name="kitchen_table_leg_1" class="table_leg" type="cylinder" pos="3.4000 2.5500 0.5100" size="0.0250 0.5100"/>
    <geom name="kitchen_table_leg_2" class="table_leg" type="cylinder" pos="4.1000 1.8500 0.5100" size="0.0250 0.5100"/>
    <geom name="kitchen_table_leg_3" class="table_leg" type="cylinder" pos="4.1000 2.5500 0.5100" size="0.0250 0.5100"/>
    <geom name="cubicles_west_spine" class="partition" type="box" pos="-2.2000 -1.2000 0.6000" size="1.6000 0.0300 0.6000"/>
    <geom name="cubicles_west_side_0" class="partition" type="box" pos="-3.8000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_west_side_1" class="partition" type="box" pos="-2.2000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_west_side_2" class="partition" type="box" pos="-0.6000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_west_desk_0n_top" class="table_top" type="box" pos="-3.0000 -0.8200 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_west_desk_0n_leg_0" class="table_leg" type="cylinder" pos="-3.6500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0n_leg_1" class="table_leg" type="cylinder" pos="-3.6500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0n_leg_2" class="table_leg" type="cylinder" pos="-2.3500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0n_leg_3" class="table_leg" type="cylinder" pos="-2.3500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_pedestal_0n" class="furniture" type="box" pos="-3.4500 -0.8200 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_west_chair_0n_seat" class="chair_seat" type="box" pos="-3.1000 -0.3200 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_west_chair_0n_back" class="chair_seat" type="box" pos="-3.1000 -0.1300 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_west_chair_0n_leg_0" class="chair_leg" type="cylinder" pos="-3.2900 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0n_leg_1" class="chair_leg" type="cylinder" pos="-2.9100 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0n_leg_2" class="chair_leg" type="cylinder" pos="-3.2900 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0n_leg_3" class="chair_leg" type="cylinder" pos="-2.9100 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_desk_0s_top" class="table_top" type="box" pos="-3.0000 -1.5800 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_west_desk_0s_leg_0" class="table_leg" type="cylinder" pos="-3.6500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0s_leg_1" class="table_leg" type="cylinder" pos="-3.6500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0s_leg_2" class="table_leg" type="cylinder" pos="-2.3500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_0s_leg_3" class="table_leg" type="cylinder" pos="-2.3500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_pedestal_0s" class="furniture" type="box" pos="-3.4500 -1.5800 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_west_chair_0s_seat" class="chair_seat" type="box" pos="-2.9000 -2.0800 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_west_chair_0s_back" class="chair_seat" type="box" pos="-2.9000 -2.2700 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_west_chair_0s_leg_0" class="chair_leg" type="cylinder" pos="-2.7100 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0s_leg_1" class="chair_leg" type="cylinder" pos="-3.0900 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0s_leg_2" class="chair_leg" type="cylinder" pos="-2.7100 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_0s_leg_3" class="chair_leg" type="cylinder" pos="-3.0900 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_desk_1n_top" class="table_top" type="box" pos="-1.4000 -0.8200 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_west_desk_1n_leg_0" class="table_leg" type="cylinder" pos="-2.0500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1n_leg_1" class="table_leg" type="cylinder" pos="-2.0500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1n_leg_2" class="table_leg" type="cylinder" pos="-0.7500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1n_leg_3" class="table_leg" type="cylinder" pos="-0.7500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_pedestal_1n" class="furniture" type="box" pos="-0.9500 -0.8200 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_west_chair_1n_seat" class="chair_seat" type="box" pos="-1.5000 -0.3200 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_west_chair_1n_back" class="chair_seat" type="box" pos="-1.5000 -0.1300 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_west_chair_1n_leg_0" class="chair_leg" type="cylinder" pos="-1.6900 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1n_leg_1" class="chair_leg" type="cylinder" pos="-1.3100 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1n_leg_2" class="chair_leg" type="cylinder" pos="-1.6900 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1n_leg_3" class="chair_leg" type="cylinder" pos="-1.3100 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_desk_1s_top" class="table_top" type="box" pos="-1.4000 -1.5800 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_west_desk_1s_leg_0" class="table_leg" type="cylinder" pos="-2.0500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1s_leg_1" class="table_leg" type="cylinder" pos="-2.0500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1s_leg_2" class="table_leg" type="cylinder" pos="-0.7500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_desk_1s_leg_3" class="table_leg" type="cylinder" pos="-0.7500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_west_pedestal_1s" class="furniture" type="box" pos="-0.9500 -1.5800 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_west_chair_1s_seat" class="chair_seat" type="box" pos="-1.3000 -2.0800 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_west_chair_1s_back" class="chair_seat" type="box" pos="-1.3000 -2.2700 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_west_chair_1s_leg_0" class="chair_leg" type="cylinder" pos="-1.1100 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1s_leg_1" class="chair_leg" type="cylinder" pos="-1.4900 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1s_leg_2" class="chair_leg" type="cylinder" pos="-1.1100 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_west_chair_1s_leg_3" class="chair_leg" type="cylinder" pos="-1.4900 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_spine" class="partition" type="box" pos="2.2000 -1.2000 0.6000" size="1.6000 0.0300 0.6000"/>
    <geom name="cubicles_east_side_0" class="partition" type="box" pos="0.6000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_east_side_1" class="partition" type="box" pos="2.2000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_east_side_2" class="partition" type="box" pos="3.8000 -1.2000 0.6000" size="0.0300 1.5000 0.6000"/>
    <geom name="cubicles_east_desk_0n_top" class="table_top" type="box" pos="1.4000 -0.8200 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_east_desk_0n_leg_0" class="table_leg" type="cylinder" pos="0.7500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0n_leg_1" class="table_leg" type="cylinder" pos="0.7500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0n_leg_2" class="table_leg" type="cylinder" pos="2.0500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0n_leg_3" class="table_leg" type="cylinder" pos="2.0500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_pedestal_0n" class="furniture" type="box" pos="0.9500 -0.8200 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_east_chair_0n_seat" class="chair_seat" type="box" pos="1.3000 -0.3200 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_east_chair_0n_back" class="chair_seat" type="box" pos="1.3000 -0.1300 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_east_chair_0n_leg_0" class="chair_leg" type="cylinder" pos="1.1100 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0n_leg_1" class="chair_leg" type="cylinder" pos="1.4900 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0n_leg_2" class="chair_leg" type="cylinder" pos="1.1100 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0n_leg_3" class="chair_leg" type="cylinder" pos="1.4900 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_desk_0s_top" class="table_top" type="box" pos="1.4000 -1.5800 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_east_desk_0s_leg_0" class="table_leg" type="cylinder" pos="0.7500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0s_leg_1" class="table_leg" type="cylinder" pos="0.7500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0s_leg_2" class="table_leg" type="cylinder" pos="2.0500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_0s_leg_3" class="table_leg" type="cylinder" pos="2.0500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_pedestal_0s" class="furniture" type="box" pos="0.9500 -1.5800 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_east_chair_0s_seat" class="chair_seat" type="box" pos="1.5000 -2.0800 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_east_chair_0s_back" class="chair_seat" type="box" pos="1.5000 -2.2700 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_east_chair_0s_leg_0" class="chair_leg" type="cylinder" pos="1.6900 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0s_leg_1" class="chair_leg" type="cylinder" pos="1.3100 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0s_leg_2" class="chair_leg" type="cylinder" pos="1.6900 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_0s_leg_3" class="chair_leg" type="cylinder" pos="1.3100 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_desk_1n_top" class="table_top" type="box" pos="3.0000 -0.8200 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_east_desk_1n_leg_0" class="table_leg" type="cylinder" pos="2.3500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1n_leg_1" class="table_leg" type="cylinder" pos="2.3500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1n_leg_2" class="table_leg" type="cylinder" pos="3.6500 -1.1200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1n_leg_3" class="table_leg" type="cylinder" pos="3.6500 -0.5200 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_pedestal_1n" class="furniture" type="box" pos="3.4500 -0.8200 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_east_chair_1n_seat" class="chair_seat" type="box" pos="2.9000 -0.3200 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_east_chair_1n_back" class="chair_seat" type="box" pos="2.9000 -0.1300 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="cubicles_east_chair_1n_leg_0" class="chair_leg" type="cylinder" pos="2.7100 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1n_leg_1" class="chair_leg" type="cylinder" pos="3.0900 -0.1300 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1n_leg_2" class="chair_leg" type="cylinder" pos="2.7100 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1n_leg_3" class="chair_leg" type="cylinder" pos="3.0900 -0.5100 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_desk_1s_top" class="table_top" type="box" pos="3.0000 -1.5800 0.7550" size="0.7000 0.3500 0.0150"/>
    <geom name="cubicles_east_desk_1s_leg_0" class="table_leg" type="cylinder" pos="2.3500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1s_leg_1" class="table_leg" type="cylinder" pos="2.3500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1s_leg_2" class="table_leg" type="cylinder" pos="3.6500 -1.8800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_desk_1s_leg_3" class="table_leg" type="cylinder" pos="3.6500 -1.2800 0.3700" size="0.0250 0.3700"/>
    <geom name="cubicles_east_pedestal_1s" class="furniture" type="box" pos="3.4500 -1.5800 0.3100" size="0.2000 0.2500 0.3100"/>
    <geom name="cubicles_east_chair_1s_seat" class="chair_seat" type="box" pos="3.1000 -2.0800 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_east_chair_1s_back" class="chair_seat" type="box" pos="3.1000 -2.2700 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="cubicles_east_chair_1s_leg_0" class="chair_leg" type="cylinder" pos="3.2900 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1s_leg_1" class="chair_leg" type="cylinder" pos="2.9100 -2.2700 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1s_leg_2" class="chair_leg" type="cylinder" pos="3.2900 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="cubicles_east_chair_1s_leg_3" class="chair_leg" type="cylinder" pos="2.9100 -1.8900 0.2100" size="0.0150 0.2100"/>
    <geom name="printer" class="furniture" type="box" pos="4.2500 -3.6000 0.5500" size="0.3000 0.2500 0.5500"/>
    <geom name="filing_cabinet" class="furniture" type="box" pos="-4.6250 -3.5500 0.6500" size="0.2250 0.3000 0.6500"/>
  </worldbody>
</mujoco>
