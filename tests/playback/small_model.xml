<mujoco model="playback-test">
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1" rgba="0.9 0.9 0.9 1"/>
    <body name="torso" pos="0 0 0.5">
      <freejoint name="root"/>
      <geom name="chest" type="box" size="0.05 0.1 0.15" rgba="0.8 0.2 0.2 1"/>
      <geom name="collider" type="sphere" size="0.2" rgba="0 0 0 0"/>
      <body name="head" pos="0 0 0.2">
        <joint name="neck_yaw" type="hinge" axis="0 0 1"/>
        <geom name="skull" type="sphere" size="0.06" rgba="0.9 0.9 0.2 1"/>
      </body>
      <body name="thigh" pos="0 0.05 -0.15">
        <joint name="hip_pitch" type="hinge" axis="0 1 0"/>
        <geom name="femur" type="capsule" fromto="0 0 0 0 0 -0.2" size="0.03" rgba="0.2 0.2 0.8 1"/>
        <body name="shin" pos="0 0 -0.2">
          <joint name="knee_pitch" type="hinge" axis="0 1 0"/>
          <geom name="tibia" type="cylinder" size="0.025 0.1" pos="0 0 -0.1" rgba="0.2 0.8 0.2 1"/>
          <geom name="pad" type="ellipsoid" size="0.04 0.03 0.02" pos="0 0 -0.2" rgba="0.5 0.5 0.5 0.5"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
