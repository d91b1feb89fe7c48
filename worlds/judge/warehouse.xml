<!-- Held-out judge world 'warehouse' (worlds/README.md, "Held-out judge"): never
  used for training, tuning, calibration or any design choice; only for reporting.
  Written by worlds/judge/build.py (python -m worlds.judge.build); edit that, not this.
  A warehouse, 12 x 10 m: shelving units 0.6 m deep in ten rows (a single unit on the
  west wall, four double rows back to back, a single unit beside the east aisle), bays of
  0.87-1.07 m, posts 0.06 m square, solid backs, the lowest shelf at 0.30 m so the robot
  can drive under it into a bay; bins on the floor under two bays of three. Aisles
  0.80-1.00 m clear between the posts; a 1.2 m cross aisle, a staging area with pallets
  south, a 1.05 m aisle north. Spawn at the south end of the 1.0 m aisle facing north. -->
<mujoco model="judge_warehouse">
  <custom>
    <numeric name="spawn" data="-0.6000 -2.6000 1.5708"/>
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
    <geom name="floor" type="plane" size="7.0000 6.0000 0.1000" rgba="0.9 0.9 0.9 1"/>
    <geom name="wall_north" class="wall" type="box" pos="0.0000 4.9250 0.5000" size="6.0000 0.0750 0.5000"/>
    <geom name="wall_south" class="wall" type="box" pos="0.0000 -4.9250 0.5000" size="6.0000 0.0750 0.5000"/>
    <geom name="wall_east" class="wall" type="box" pos="5.9250 0.0000 0.5000" size="0.0750 5.0000 0.5000"/>
    <geom name="wall_west" class="wall" type="box" pos="-5.9250 0.0000 0.5000" size="0.0750 5.0000 0.5000"/>
    <geom name="rack_0_0_post_0a" class="rack_post" type="box" pos="-5.8200 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_0b" class="rack_post" type="box" pos="-5.2800 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_1a" class="rack_post" type="box" pos="-5.8200 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_1b" class="rack_post" type="box" pos="-5.2800 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_2a" class="rack_post" type="box" pos="-5.8200 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_2b" class="rack_post" type="box" pos="-5.2800 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_3a" class="rack_post" type="box" pos="-5.8200 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_post_3b" class="rack_post" type="box" pos="-5.2800 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_0_back" class="rack_post" type="box" pos="-5.8400 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_0_0_shelf_0" class="shelf" type="box" pos="-5.5500 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_0_0_shelf_1" class="shelf" type="box" pos="-5.5500 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_0_0_shelf_2" class="shelf" type="box" pos="-5.5500 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_0_0_goods_0" class="goods" type="box" pos="-5.6300 -1.9000 0.1150" size="0.2000 0.3530 0.1150"/>
    <geom name="rack_0_0_goods_1" class="goods" type="box" pos="-5.6050 -1.0330 0.1200" size="0.2250 0.3530 0.1200"/>
    <geom name="rack_0_1_post_0a" class="rack_post" type="box" pos="-5.8200 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_0b" class="rack_post" type="box" pos="-5.2800 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_1a" class="rack_post" type="box" pos="-5.8200 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_1b" class="rack_post" type="box" pos="-5.2800 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_2a" class="rack_post" type="box" pos="-5.8200 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_2b" class="rack_post" type="box" pos="-5.2800 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_3a" class="rack_post" type="box" pos="-5.8200 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_post_3b" class="rack_post" type="box" pos="-5.2800 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_0_1_back" class="rack_post" type="box" pos="-5.8400 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_0_1_shelf_0" class="shelf" type="box" pos="-5.5500 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_0_1_shelf_1" class="shelf" type="box" pos="-5.5500 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_0_1_shelf_2" class="shelf" type="box" pos="-5.5500 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_0_1_goods_0" class="goods" type="box" pos="-5.6300 1.1330 0.1250" size="0.2000 0.4530 0.1250"/>
    <geom name="rack_0_1_goods_1" class="goods" type="box" pos="-5.6050 2.2000 0.1300" size="0.2250 0.4530 0.1300"/>
    <geom name="rack_1_0_post_0a" class="rack_post" type="box" pos="-4.3200 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_0b" class="rack_post" type="box" pos="-3.7800 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_1a" class="rack_post" type="box" pos="-4.3200 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_1b" class="rack_post" type="box" pos="-3.7800 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_2a" class="rack_post" type="box" pos="-4.3200 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_2b" class="rack_post" type="box" pos="-3.7800 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_3a" class="rack_post" type="box" pos="-4.3200 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_post_3b" class="rack_post" type="box" pos="-3.7800 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_0_back" class="rack_post" type="box" pos="-3.7600 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_1_0_shelf_0" class="shelf" type="box" pos="-4.0500 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_1_0_shelf_1" class="shelf" type="box" pos="-4.0500 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_1_0_shelf_2" class="shelf" type="box" pos="-4.0500 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_1_0_goods_0" class="goods" type="box" pos="-3.9950 -2.7670 0.1100" size="0.2250 0.3530 0.1100"/>
    <geom name="rack_1_0_goods_1" class="goods" type="box" pos="-3.9450 -1.0330 0.1200" size="0.1750 0.3530 0.1200"/>
    <geom name="rack_1_1_post_0a" class="rack_post" type="box" pos="-4.3200 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_0b" class="rack_post" type="box" pos="-3.7800 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_1a" class="rack_post" type="box" pos="-4.3200 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_1b" class="rack_post" type="box" pos="-3.7800 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_2a" class="rack_post" type="box" pos="-4.3200 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_2b" class="rack_post" type="box" pos="-3.7800 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_3a" class="rack_post" type="box" pos="-4.3200 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_post_3b" class="rack_post" type="box" pos="-3.7800 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_1_1_back" class="rack_post" type="box" pos="-3.7600 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_1_1_shelf_0" class="shelf" type="box" pos="-4.0500 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_1_1_shelf_1" class="shelf" type="box" pos="-4.0500 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_1_1_shelf_2" class="shelf" type="box" pos="-4.0500 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_1_1_goods_0" class="goods" type="box" pos="-3.9450 2.2000 0.1300" size="0.1750 0.4530 0.1300"/>
    <geom name="rack_1_1_goods_1" class="goods" type="box" pos="-3.9700 3.2670 0.1350" size="0.2000 0.4530 0.1350"/>
    <geom name="rack_2_0_post_0a" class="rack_post" type="box" pos="-3.7200 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_0b" class="rack_post" type="box" pos="-3.1800 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_1a" class="rack_post" type="box" pos="-3.7200 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_1b" class="rack_post" type="box" pos="-3.1800 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_2a" class="rack_post" type="box" pos="-3.7200 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_2b" class="rack_post" type="box" pos="-3.1800 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_3a" class="rack_post" type="box" pos="-3.7200 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_post_3b" class="rack_post" type="box" pos="-3.1800 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_0_back" class="rack_post" type="box" pos="-3.7400 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_2_0_shelf_0" class="shelf" type="box" pos="-3.4500 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_2_0_shelf_1" class="shelf" type="box" pos="-3.4500 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_2_0_shelf_2" class="shelf" type="box" pos="-3.4500 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_2_0_goods_0" class="goods" type="box" pos="-3.5550 -2.7670 0.1100" size="0.1750 0.3530 0.1100"/>
    <geom name="rack_2_0_goods_1" class="goods" type="box" pos="-3.5300 -1.9000 0.1150" size="0.2000 0.3530 0.1150"/>
    <geom name="rack_2_1_post_0a" class="rack_post" type="box" pos="-3.7200 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_0b" class="rack_post" type="box" pos="-3.1800 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_1a" class="rack_post" type="box" pos="-3.7200 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_1b" class="rack_post" type="box" pos="-3.1800 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_2a" class="rack_post" type="box" pos="-3.7200 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_2b" class="rack_post" type="box" pos="-3.1800 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_3a" class="rack_post" type="box" pos="-3.7200 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_post_3b" class="rack_post" type="box" pos="-3.1800 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_2_1_back" class="rack_post" type="box" pos="-3.7400 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_2_1_shelf_0" class="shelf" type="box" pos="-3.4500 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_2_1_shelf_1" class="shelf" type="box" pos="-3.4500 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_2_1_shelf_2" class="shelf" type="box" pos="-3.4500 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_2_1_goods_0" class="goods" type="box" pos="-3.5300 1.1330 0.1250" size="0.2000 0.4530 0.1250"/>
    <geom name="rack_2_1_goods_1" class="goods" type="box" pos="-3.4800 3.2670 0.1350" size="0.2500 0.4530 0.1350"/>
    <geom name="rack_3_0_post_0a" class="rack_post" type="box" pos="-2.2700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_0b" class="rack_post" type="box" pos="-1.7300 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_1a" class="rack_post" type="box" pos="-2.2700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_1b" class="rack_post" type="box" pos="-1.7300 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_2a" class="rack_post" type="box" pos="-2.2700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_2b" class="rack_post" type="box" pos="-1.7300 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_3a" class="rack_post" type="box" pos="-2.2700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_post_3b" class="rack_post" type="box" pos="-1.7300 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_0_back" class="rack_post" type="box" pos="-1.7100 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_3_0_shelf_0" class="shelf" type="box" pos="-2.0000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_3_0_shelf_1" class="shelf" type="box" pos="-2.0000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_3_0_shelf_2" class="shelf" type="box" pos="-2.0000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_3_0_goods_0" class="goods" type="box" pos="-1.9700 -1.9000 0.1150" size="0.2500 0.3530 0.1150"/>
    <geom name="rack_3_0_goods_1" class="goods" type="box" pos="-1.8950 -1.0330 0.1200" size="0.1750 0.3530 0.1200"/>
    <geom name="rack_3_1_post_0a" class="rack_post" type="box" pos="-2.2700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_0b" class="rack_post" type="box" pos="-1.7300 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_1a" class="rack_post" type="box" pos="-2.2700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_1b" class="rack_post" type="box" pos="-1.7300 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_2a" class="rack_post" type="box" pos="-2.2700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_2b" class="rack_post" type="box" pos="-1.7300 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_3a" class="rack_post" type="box" pos="-2.2700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_post_3b" class="rack_post" type="box" pos="-1.7300 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_3_1_back" class="rack_post" type="box" pos="-1.7100 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_3_1_shelf_0" class="shelf" type="box" pos="-2.0000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_3_1_shelf_1" class="shelf" type="box" pos="-2.0000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_3_1_shelf_2" class="shelf" type="box" pos="-2.0000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_3_1_goods_0" class="goods" type="box" pos="-1.9700 1.1330 0.1250" size="0.2500 0.4530 0.1250"/>
    <geom name="rack_3_1_goods_1" class="goods" type="box" pos="-1.8950 2.2000 0.1300" size="0.1750 0.4530 0.1300"/>
    <geom name="rack_4_0_post_0a" class="rack_post" type="box" pos="-1.6700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_0b" class="rack_post" type="box" pos="-1.1300 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_1a" class="rack_post" type="box" pos="-1.6700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_1b" class="rack_post" type="box" pos="-1.1300 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_2a" class="rack_post" type="box" pos="-1.6700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_2b" class="rack_post" type="box" pos="-1.1300 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_3a" class="rack_post" type="box" pos="-1.6700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_post_3b" class="rack_post" type="box" pos="-1.1300 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_0_back" class="rack_post" type="box" pos="-1.6900 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_4_0_shelf_0" class="shelf" type="box" pos="-1.4000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_4_0_shelf_1" class="shelf" type="box" pos="-1.4000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_4_0_shelf_2" class="shelf" type="box" pos="-1.4000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_4_0_goods_0" class="goods" type="box" pos="-1.5050 -2.7670 0.1100" size="0.1750 0.3530 0.1100"/>
    <geom name="rack_4_0_goods_1" class="goods" type="box" pos="-1.4550 -1.0330 0.1200" size="0.2250 0.3530 0.1200"/>
    <geom name="rack_4_1_post_0a" class="rack_post" type="box" pos="-1.6700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_0b" class="rack_post" type="box" pos="-1.1300 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_1a" class="rack_post" type="box" pos="-1.6700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_1b" class="rack_post" type="box" pos="-1.1300 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_2a" class="rack_post" type="box" pos="-1.6700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_2b" class="rack_post" type="box" pos="-1.1300 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_3a" class="rack_post" type="box" pos="-1.6700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_post_3b" class="rack_post" type="box" pos="-1.1300 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_4_1_back" class="rack_post" type="box" pos="-1.6900 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_4_1_shelf_0" class="shelf" type="box" pos="-1.4000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_4_1_shelf_1" class="shelf" type="box" pos="-1.4000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_4_1_shelf_2" class="shelf" type="box" pos="-1.4000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_4_1_goods_0" class="goods" type="box" pos="-1.4550 2.2000 0.1300" size="0.2250 0.4530 0.1300"/>
    <geom name="rack_4_1_goods_1" class="goods" type="box" pos="-1.4300 3.2670 0.1350" size="0.2500 0.4530 0.1350"/>
    <geom name="rack_5_0_post_0a" class="rack_post" type="box" pos="-0.0700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_0b" class="rack_post" type="box" pos="0.4700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_1a" class="rack_post" type="box" pos="-0.0700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_1b" class="rack_post" type="box" pos="0.4700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_2a" class="rack_post" type="box" pos="-0.0700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_2b" class="rack_post" type="box" pos="0.4700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_3a" class="rack_post" type="box" pos="-0.0700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_post_3b" class="rack_post" type="box" pos="0.4700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_0_back" class="rack_post" type="box" pos="0.4900 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_5_0_shelf_0" class="shelf" type="box" pos="0.2000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_5_0_shelf_1" class="shelf" type="box" pos="0.2000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_5_0_shelf_2" class="shelf" type="box" pos="0.2000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_5_0_goods_0" class="goods" type="box" pos="0.2550 -2.7670 0.1100" size="0.2250 0.3530 0.1100"/>
    <geom name="rack_5_0_goods_1" class="goods" type="box" pos="0.2300 -1.9000 0.1150" size="0.2500 0.3530 0.1150"/>
    <geom name="rack_5_1_post_0a" class="rack_post" type="box" pos="-0.0700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_0b" class="rack_post" type="box" pos="0.4700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_1a" class="rack_post" type="box" pos="-0.0700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_1b" class="rack_post" type="box" pos="0.4700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_2a" class="rack_post" type="box" pos="-0.0700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_2b" class="rack_post" type="box" pos="0.4700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_3a" class="rack_post" type="box" pos="-0.0700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_post_3b" class="rack_post" type="box" pos="0.4700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_5_1_back" class="rack_post" type="box" pos="0.4900 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_5_1_shelf_0" class="shelf" type="box" pos="0.2000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_5_1_shelf_1" class="shelf" type="box" pos="0.2000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_5_1_shelf_2" class="shelf" type="box" pos="0.2000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_5_1_goods_0" class="goods" type="box" pos="0.2300 1.1330 0.1250" size="0.2500 0.4530 0.1250"/>
    <geom name="rack_5_1_goods_1" class="goods" type="box" pos="0.2800 3.2670 0.1350" size="0.2000 0.4530 0.1350"/>
    <geom name="rack_6_0_post_0a" class="rack_post" type="box" pos="0.5300 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_0b" class="rack_post" type="box" pos="1.0700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_1a" class="rack_post" type="box" pos="0.5300 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_1b" class="rack_post" type="box" pos="1.0700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_2a" class="rack_post" type="box" pos="0.5300 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_2b" class="rack_post" type="box" pos="1.0700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_3a" class="rack_post" type="box" pos="0.5300 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_post_3b" class="rack_post" type="box" pos="1.0700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_0_back" class="rack_post" type="box" pos="0.5100 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_6_0_shelf_0" class="shelf" type="box" pos="0.8000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_6_0_shelf_1" class="shelf" type="box" pos="0.8000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_6_0_shelf_2" class="shelf" type="box" pos="0.8000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_6_0_goods_0" class="goods" type="box" pos="0.7200 -1.9000 0.1150" size="0.2000 0.3530 0.1150"/>
    <geom name="rack_6_0_goods_1" class="goods" type="box" pos="0.7450 -1.0330 0.1200" size="0.2250 0.3530 0.1200"/>
    <geom name="rack_6_1_post_0a" class="rack_post" type="box" pos="0.5300 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_0b" class="rack_post" type="box" pos="1.0700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_1a" class="rack_post" type="box" pos="0.5300 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_1b" class="rack_post" type="box" pos="1.0700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_2a" class="rack_post" type="box" pos="0.5300 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_2b" class="rack_post" type="box" pos="1.0700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_3a" class="rack_post" type="box" pos="0.5300 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_post_3b" class="rack_post" type="box" pos="1.0700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_6_1_back" class="rack_post" type="box" pos="0.5100 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_6_1_shelf_0" class="shelf" type="box" pos="0.8000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_6_1_shelf_1" class="shelf" type="box" pos="0.8000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_6_1_shelf_2" class="shelf" type="box" pos="0.8000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_6_1_goods_0" class="goods" type="box" pos="0.7200 1.1330 0.1250" size="0.2000 0.4530 0.1250"/>
    <geom name="rack_6_1_goods_1" class="goods" type="box" pos="0.7450 2.2000 0.1300" size="0.2250 0.4530 0.1300"/>
    <geom name="rack_7_0_post_0a" class="rack_post" type="box" pos="1.9300 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_0b" class="rack_post" type="box" pos="2.4700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_1a" class="rack_post" type="box" pos="1.9300 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_1b" class="rack_post" type="box" pos="2.4700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_2a" class="rack_post" type="box" pos="1.9300 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_2b" class="rack_post" type="box" pos="2.4700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_3a" class="rack_post" type="box" pos="1.9300 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_post_3b" class="rack_post" type="box" pos="2.4700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_0_back" class="rack_post" type="box" pos="2.4900 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_7_0_shelf_0" class="shelf" type="box" pos="2.2000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_7_0_shelf_1" class="shelf" type="box" pos="2.2000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_7_0_shelf_2" class="shelf" type="box" pos="2.2000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_7_0_goods_0" class="goods" type="box" pos="2.2550 -2.7670 0.1100" size="0.2250 0.3530 0.1100"/>
    <geom name="rack_7_0_goods_1" class="goods" type="box" pos="2.3050 -1.0330 0.1200" size="0.1750 0.3530 0.1200"/>
    <geom name="rack_7_1_post_0a" class="rack_post" type="box" pos="1.9300 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_0b" class="rack_post" type="box" pos="2.4700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_1a" class="rack_post" type="box" pos="1.9300 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_1b" class="rack_post" type="box" pos="2.4700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_2a" class="rack_post" type="box" pos="1.9300 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_2b" class="rack_post" type="box" pos="2.4700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_3a" class="rack_post" type="box" pos="1.9300 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_post_3b" class="rack_post" type="box" pos="2.4700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_7_1_back" class="rack_post" type="box" pos="2.4900 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_7_1_shelf_0" class="shelf" type="box" pos="2.2000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_7_1_shelf_1" class="shelf" type="box" pos="2.2000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_7_1_shelf_2" class="shelf" type="box" pos="2.2000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_7_1_goods_0" class="goods" type="box" pos="2.3050 2.2000 0.1300" size="0.1750 0.4530 0.1300"/>
    <geom name="rack_7_1_goods_1" class="goods" type="box" pos="2.2800 3.2670 0.1350" size="0.2000 0.4530 0.1350"/>
    <geom name="rack_8_0_post_0a" class="rack_post" type="box" pos="2.5300 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_0b" class="rack_post" type="box" pos="3.0700 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_1a" class="rack_post" type="box" pos="2.5300 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_1b" class="rack_post" type="box" pos="3.0700 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_2a" class="rack_post" type="box" pos="2.5300 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_2b" class="rack_post" type="box" pos="3.0700 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_3a" class="rack_post" type="box" pos="2.5300 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_post_3b" class="rack_post" type="box" pos="3.0700 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_0_back" class="rack_post" type="box" pos="2.5100 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_8_0_shelf_0" class="shelf" type="box" pos="2.8000 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_8_0_shelf_1" class="shelf" type="box" pos="2.8000 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_8_0_shelf_2" class="shelf" type="box" pos="2.8000 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_8_0_goods_0" class="goods" type="box" pos="2.6950 -2.7670 0.1100" size="0.1750 0.3530 0.1100"/>
    <geom name="rack_8_0_goods_1" class="goods" type="box" pos="2.7200 -1.9000 0.1150" size="0.2000 0.3530 0.1150"/>
    <geom name="rack_8_1_post_0a" class="rack_post" type="box" pos="2.5300 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_0b" class="rack_post" type="box" pos="3.0700 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_1a" class="rack_post" type="box" pos="2.5300 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_1b" class="rack_post" type="box" pos="3.0700 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_2a" class="rack_post" type="box" pos="2.5300 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_2b" class="rack_post" type="box" pos="3.0700 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_3a" class="rack_post" type="box" pos="2.5300 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_post_3b" class="rack_post" type="box" pos="3.0700 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_8_1_back" class="rack_post" type="box" pos="2.5100 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_8_1_shelf_0" class="shelf" type="box" pos="2.8000 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_8_1_shelf_1" class="shelf" type="box" pos="2.8000 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_8_1_shelf_2" class="shelf" type="box" pos="2.8000 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_8_1_goods_0" class="goods" type="box" pos="2.7200 1.1330 0.1250" size="0.2000 0.4530 0.1250"/>
    <geom name="rack_8_1_goods_1" class="goods" type="box" pos="2.7700 3.2670 0.1350" size="0.2500 0.4530 0.1350"/>
    <geom name="rack_9_0_post_0a" class="rack_post" type="box" pos="4.0800 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_0b" class="rack_post" type="box" pos="4.6200 -3.1700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_1a" class="rack_post" type="box" pos="4.0800 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_1b" class="rack_post" type="box" pos="4.6200 -2.3330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_2a" class="rack_post" type="box" pos="4.0800 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_2b" class="rack_post" type="box" pos="4.6200 -1.4670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_3a" class="rack_post" type="box" pos="4.0800 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_post_3b" class="rack_post" type="box" pos="4.6200 -0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_0_back" class="rack_post" type="box" pos="4.6400 -1.9000 1.0000" size="0.0100 1.3000 1.0000"/>
    <geom name="rack_9_0_shelf_0" class="shelf" type="box" pos="4.3500 -1.9000 0.3150" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_9_0_shelf_1" class="shelf" type="box" pos="4.3500 -1.9000 1.1650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_9_0_shelf_2" class="shelf" type="box" pos="4.3500 -1.9000 1.9650" size="0.3000 1.3000 0.0150"/>
    <geom name="rack_9_0_goods_0" class="goods" type="box" pos="4.3800 -1.9000 0.1150" size="0.2500 0.3530 0.1150"/>
    <geom name="rack_9_0_goods_1" class="goods" type="box" pos="4.4550 -1.0330 0.1200" size="0.1750 0.3530 0.1200"/>
    <geom name="rack_9_1_post_0a" class="rack_post" type="box" pos="4.0800 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_0b" class="rack_post" type="box" pos="4.6200 0.6300 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_1a" class="rack_post" type="box" pos="4.0800 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_1b" class="rack_post" type="box" pos="4.6200 1.6670 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_2a" class="rack_post" type="box" pos="4.0800 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_2b" class="rack_post" type="box" pos="4.6200 2.7330 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_3a" class="rack_post" type="box" pos="4.0800 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_post_3b" class="rack_post" type="box" pos="4.6200 3.7700 1.0000" size="0.0300 0.0300 1.0000"/>
    <geom name="rack_9_1_back" class="rack_post" type="box" pos="4.6400 2.2000 1.0000" size="0.0100 1.6000 1.0000"/>
    <geom name="rack_9_1_shelf_0" class="shelf" type="box" pos="4.3500 2.2000 0.3150" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_9_1_shelf_1" class="shelf" type="box" pos="4.3500 2.2000 1.1650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_9_1_shelf_2" class="shelf" type="box" pos="4.3500 2.2000 1.9650" size="0.3000 1.6000 0.0150"/>
    <geom name="rack_9_1_goods_0" class="goods" type="box" pos="4.3800 1.1330 0.1250" size="0.2500 0.4530 0.1250"/>
    <geom name="rack_9_1_goods_1" class="goods" type="box" pos="4.4550 2.2000 0.1300" size="0.1750 0.4530 0.1300"/>
    <geom name="pallet_0" class="goods" type="box" pos="-3.6000 -4.4500 0.5500" size="0.6000 0.4000 0.5500"/>
    <geom name="pallet_1" class="goods" type="box" pos="1.0000 -4.4500 0.4000" size="0.6000 0.4000 0.4000"/>
    <geom name="charging_station" class="furniture" type="box" pos="5.6000 4.5500 0.6000" size="0.2500 0.3000 0.6000"/>
  </worldbody>
</mujoco>
