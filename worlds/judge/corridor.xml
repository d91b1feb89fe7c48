<!-- Held-out judge world 'corridor' (worlds/README.md, "Held-out judge"): never
  used for training, tuning, calibration or any design choice; only for reporting.
  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this.
  A corridor 1.4 m wide: 14 m west to east, then a turn north for 5.4 m (about 19 m
  along its centre line). Three rooms south of it through 0.9 m doorways (doors open
  against the rooms' walls), three alcoves 0.7-0.8 m deep cut into the north side, a
  lounge off the second leg, radiators and a bin narrowing it. Rooms the robot never
  enters are solid blocks. Spawn at the west end facing east. -->
<mujoco model="judge_corridor">
  <custom>
    <numeric name="spawn" data="-6.6000 -1.0000 0.0000"/>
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
    <geom name="floor" type="plane" size="8.5000 5.5000 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 4.4250 0.5000" size="7.5000 0.0750 0.5000"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -4.4250 0.5000" size="7.5000 0.0750 0.5000"/>
    <geom name="wall_east" class="wall" type="box" pos="7.4250 0.0000 0.5000" size="0.0750 4.5000 0.5000"/>
    <geom name="wall_west" class="wall" type="box" pos="-7.4250 0.0000 0.5000" size="0.0750 4.5000 0.5000"/>
    <geom name="wall_corridor_south_door_0_a" class="door_frame" type="box" pos="-5.9250 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_door_0_b" class="door_frame" type="box" pos="-4.9750 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_door_1_a" class="door_frame" type="box" pos="-2.6250 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_door_1_b" class="door_frame" type="box" pos="-1.6750 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_door_2_a" class="door_frame" type="box" pos="0.7750 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_door_2_b" class="door_frame" type="box" pos="1.7250 -1.7750 0.5100" size="0.0250 0.0950 0.5100"/>
    <geom name="wall_corridor_south_0" class="wall" type="box" pos="-6.6500 -1.7750 0.5000" size="0.7000 0.0750 0.5000"/>
    <geom name="wall_corridor_south_1" class="wall" type="box" pos="-3.8000 -1.7750 0.5000" size="1.1500 0.0750 0.5000"/>
    <geom name="wall_corridor_south_2" class="wall" type="box" pos="-0.4500 -1.7750 0.5000" size="1.2000 0.0750 0.5000"/>
    <geom name="wall_corridor_south_3" class="wall" type="box" pos="2.3750 -1.7750 0.5000" size="0.6250 0.0750 0.5000"/>
    <geom name="wall_rooms_0" class="wall" type="box" pos="-3.9250 -3.1000 0.5000" size="0.0750 1.2500 0.5000"/>
    <geom name="wall_rooms_1" class="wall" type="box" pos="-0.4250 -3.1000 0.5000" size="0.0750 1.2500 0.5000"/>
    <geom name="door_leaf_0" class="door_leaf" type="box" pos="-5.9200 -2.3050 1.0000" size="0.0200 0.4350 1.0000"/>
    <geom name="door_leaf_1" class="door_leaf" type="box" pos="-2.6200 -2.3050 1.0000" size="0.0200 0.4350 1.0000"/>
    <geom name="door_leaf_2" class="door_leaf" type="box" pos="0.7800 -2.3050 1.0000" size="0.0200 0.4350 1.0000"/>
    <geom name="office_desk_top" class="table_top" type="box" pos="-6.5000 -4.0000 0.7550" size="0.6000 0.3000 0.0150"/>
    <geom name="office_desk_leg_0" class="table_leg" type="cylinder" pos="-7.0500 -4.2500 0.3700" size="0.0250 0.3700"/>
    <geom name="office_desk_leg_1" class="table_leg" type="cylinder" pos="-7.0500 -3.7500 0.3700" size="0.0250 0.3700"/>
    <geom name="office_desk_leg_2" class="table_leg" type="cylinder" pos="-5.9500 -4.2500 0.3700" size="0.0250 0.3700"/>
    <geom name="office_desk_leg_3" class="table_leg" type="cylinder" pos="-5.9500 -3.7500 0.3700" size="0.0250 0.3700"/>
    <geom name="office_chair_seat" class="chair_seat" type="box" pos="-6.5000 -3.5000 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="office_chair_back" class="chair_seat" type="box" pos="-6.5000 -3.3100 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="office_chair_leg_0" class="chair_leg" type="cylinder" pos="-6.6900 -3.3100 0.2100" size="0.0150 0.2100"/>
    <geom name="office_chair_leg_1" class="chair_leg" type="cylinder" pos="-6.3100 -3.3100 0.2100" size="0.0150 0.2100"/>
    <geom name="office_chair_leg_2" class="chair_leg" type="cylinder" pos="-6.6900 -3.6900 0.2100" size="0.0150 0.2100"/>
    <geom name="office_chair_leg_3" class="chair_leg" type="cylinder" pos="-6.3100 -3.6900 0.2100" size="0.0150 0.2100"/>
    <geom name="office_bookshelf" class="furniture" type="box" pos="-4.2000 -3.9000 0.9000" size="0.2000 0.4500 0.9000"/>
    <geom name="storage_box_0" class="furniture" type="box" pos="-3.4250 -4.0500 0.3000" size="0.4250 0.3000 0.3000"/>
    <geom name="storage_box_1" class="furniture" type="box" pos="-2.6000 -4.1500 0.4500" size="0.3000 0.2000 0.4500"/>
    <geom name="storage_box_2" class="furniture" type="box" pos="-0.8500 -3.8750 0.6000" size="0.3500 0.4750 0.6000"/>
    <geom name="meeting_table_top" class="table_top" type="box" pos="1.3500 -3.4500 0.7550" size="0.7000 0.4000 0.0150"/>
    <geom name="meeting_table_leg_0" class="table_leg" type="cylinder" pos="0.7000 -3.8000 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_table_leg_1" class="table_leg" type="cylinder" pos="0.7000 -3.1000 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_table_leg_2" class="table_leg" type="cylinder" pos="2.0000 -3.8000 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_table_leg_3" class="table_leg" type="cylinder" pos="2.0000 -3.1000 0.3700" size="0.0250 0.3700"/>
    <geom name="meeting_chair_0_seat" class="chair_seat" type="box" pos="1.3500 -3.9500 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_chair_0_back" class="chair_seat" type="box" pos="1.3500 -4.1400 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 0.7072"/>
    <geom name="meeting_chair_0_leg_0" class="chair_leg" type="cylinder" pos="1.5400 -4.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_0_leg_1" class="chair_leg" type="cylinder" pos="1.1600 -4.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_0_leg_2" class="chair_leg" type="cylinder" pos="1.5400 -3.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_0_leg_3" class="chair_leg" type="cylinder" pos="1.1600 -3.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_1_seat" class="chair_seat" type="box" pos="1.3500 -2.9500 0.4350" size="0.2100 0.2100 0.0150" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_chair_1_back" class="chair_seat" type="box" pos="1.3500 -2.7600 0.6500" size="0.0200 0.2100 0.2000" quat="0.7070 0.0000 0.0000 -0.7072"/>
    <geom name="meeting_chair_1_leg_0" class="chair_leg" type="cylinder" pos="1.1600 -2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_1_leg_1" class="chair_leg" type="cylinder" pos="1.5400 -2.7600 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_1_leg_2" class="chair_leg" type="cylinder" pos="1.1600 -3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="meeting_chair_1_leg_3" class="chair_leg" type="cylinder" pos="1.5400 -3.1400 0.2100" size="0.0120 0.2100"/>
    <geom name="block_south_east" class="block" type="box" pos="5.2500 -3.1000 0.5000" size="2.2500 1.4000 0.5000"/>
    <geom name="block_north_0" class="block" type="box" pos="-6.7500 0.4500 0.5000" size="0.7500 0.7500 0.5000"/>
    <geom name="block_north_1" class="block" type="box" pos="-3.4000 0.4500 0.5000" size="1.4000 0.7500 0.5000"/>
    <geom name="block_north_2" class="block" type="box" pos="0.6000 0.4500 0.5000" size="1.4000 0.7500 0.5000"/>
    <geom name="block_north_3" class="block" type="box" pos="4.7750 0.4500 0.5000" size="1.1750 0.7500 0.5000"/>
    <geom name="block_alcove_0" class="block" type="box" pos="-5.4000 0.8000 0.5000" size="0.6000 0.4000 0.5000"/>
    <geom name="block_alcove_1" class="block" type="box" pos="-1.4000 0.8000 0.5000" size="0.6000 0.4000 0.5000"/>
    <geom name="block_alcove_2" class="block" type="box" pos="2.8000 0.8500 0.5000" size="0.8000 0.3500 0.5000"/>
    <geom name="water_fountain" class="furniture" type="box" pos="-1.4250 0.2500 0.4500" size="0.2250 0.1500 0.4500"/>
    <geom name="alcove_bench" class="furniture" type="box" pos="2.8000 0.3000 0.2250" size="0.6000 0.2000 0.2250"/>
    <geom name="block_north_far" class="block" type="box" pos="-2.3500 2.8500 0.5000" size="5.1500 1.6500 0.5000"/>
    <geom name="wall_lounge_east_door_0_a" class="door_frame" type="box" pos="5.8750 2.3750 0.5100" size="0.0950 0.0250 0.5100"/>
    <geom name="wall_lounge_east_door_0_b" class="door_frame" type="box" pos="5.8750 3.3250 0.5100" size="0.0950 0.0250 0.5100"/>
    <geom name="wall_lounge_east_0" class="wall" type="box" pos="5.8750 1.7750 0.5000" size="0.0750 0.5750 0.5000"/>
    <geom name="wall_lounge_east_1" class="wall" type="box" pos="5.8750 3.8500 0.5000" size="0.0750 0.5000 0.5000"/>
    <geom name="lounge_sofa" class="furniture" type="box" pos="3.9000 3.8750 0.4000" size="0.9000 0.4250 0.4000"/>
    <geom name="lounge_coffee_table_top" class="table_top" type="box" pos="3.9000 2.6000 0.4350" size="0.5000 0.2500 0.0150"/>
    <geom name="lounge_coffee_table_leg_0" class="table_leg" type="cylinder" pos="3.4500 2.4000 0.2100" size="0.0250 0.2100"/>
    <geom name="lounge_coffee_table_leg_1" class="table_leg" type="cylinder" pos="3.4500 2.8000 0.2100" size="0.0250 0.2100"/>
    <geom name="lounge_coffee_table_leg_2" class="table_leg" type="cylinder" pos="4.3500 2.4000 0.2100" size="0.0250 0.2100"/>
    <geom name="lounge_coffee_table_leg_3" class="table_leg" type="cylinder" pos="4.3500 2.8000 0.2100" size="0.0250 0.2100"/>
    <geom name="lounge_plant" class="plant" type="cylinder" pos="3.0500 1.4500 0.5000" size="0.2000 0.5000"/>
    <geom name="radiator_east" class="furniture" type="box" pos="7.3000 1.6000 0.3000" size="0.0500 0.6000 0.3000"/>
    <geom name="radiator_south" class="furniture" type="box" pos="-3.2000 -1.6500 0.3000" size="0.4000 0.0500 0.3000"/>
    <geom name="corridor_bin" class="furniture" type="cylinder" pos="4.6000 -1.5000 0.3500" size="0.1500 0.3500"/>
  </worldbody>
</mujoco>
