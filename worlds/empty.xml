<!-- A floor and nothing else: every LiDAR beam reads +inf. Default spawn at the origin. -->
<mujoco model="empty">
  <custom>
    <numeric name="spawn" data="0 0 0"/>
  </custom>
  <worldbody>
    <light pos="0 0 5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="20 20 0.1" rgba="0.9 0.9 0.9 1"/>
  </worldbody>
</mujoco>
