<mujoco model="mj_arm">
  <!-- A small 3-DOF MJCF arm (metres, radians): yaw base, shoulder and elbow pitch. -->
  <compiler angle="radian"/>
  <worldbody>
    <body name="base" pos="0 0 0">
      <geom name="base_geom" type="cylinder" size="0.07 0.06" pos="0 0 0.06" mass="3"/>
      <body name="link1" pos="0 0 0.12">
        <joint name="yaw" type="hinge" axis="0 0 1" range="-2.9 2.9" limited="true"/>
        <geom name="link1_geom" type="capsule" fromto="0 0 0 0 0 0.1" size="0.05" mass="1.5"/>
        <body name="link2" pos="0 0 0.1">
          <joint name="shoulder" type="hinge" axis="0 1 0" range="-1.7 1.7" limited="true"/>
          <geom name="link2_geom" type="capsule" fromto="0 0 0 0 0 0.35" size="0.04" mass="1.2"/>
          <body name="link3" pos="0 0 0.35">
            <joint name="elbow" type="hinge" axis="0 1 0" range="-2.4 2.4" limited="true"/>
            <geom name="link3_geom" type="capsule" fromto="0 0 0 0 0 0.3" size="0.035" mass="0.8"/>
            <body name="flange" pos="0 0 0.3"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
