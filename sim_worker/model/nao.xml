<!--
  StrideLab NAO-like model, written from public figures (no third-party model or mesh is copied).
  Lengths: Aldebaran NAO H25 V3.3 datasheet link offsets (mm, quoted in comments); masses: the datasheet's
  per-link masses, rounded; shapes: primitives only. Joint ranges: datasheet, in radians.
  Servo, damping, armature, friction and timestep: chosen and measured in docs/nao-model.md.
  Frames: x forward, y left, z up; at zero angles the legs hang straight and the arms point forward.
-->
<mujoco model="stridelab-nao">
  <compiler angle="radian" autolimits="true"/>
  <!-- dt 2 ms, implicitfast: stable with the position servos; see docs/nao-model.md -->
  <option timestep="0.002" integrator="implicitfast" cone="pyramidal"/>
  <size memory="2M"/>

  <default>
    <!-- reference servo: damping 1.1 N m s/rad, rotor armature 0.045 kg m^2 (reflected, estimated) -->
    <joint type="hinge" damping="1.1" armature="0.045"/>
    <!-- robot geoms collide with the floor only (contype 2 never meets conaffinity 2) -->
    <geom contype="2" conaffinity="1" condim="3" friction="0.9 0.005 0.0001" rgba="0.85 0.85 0.88 1"/>
    <!-- position servo kp 21 N m/rad; torque limit 3.3 N m: the datasheet's leg joint torque -->
    <position kp="21" forcerange="-3.3 3.3"/>
    <default class="trim">
      <geom rgba="0.95 0.55 0.15 1"/>
    </default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.3 0.45 0.3" rgb2="0.25 0.4 0.25" width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 4" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" material="grid" contype="1" conaffinity="1"/>

    <!-- torso origin: 85 mm above the hip joints (HipOffsetZ), 126.5 mm below the neck (NeckOffsetZ) -->
    <body name="torso" pos="0 0 0.32">
      <freejoint name="root"/>
      <!-- torso 1.04 kg -->
      <geom name="torso" type="box" size="0.045 0.065 0.095" pos="-0.005 0 0.02" mass="1.04"/>
      <geom name="chest" class="trim" type="box" size="0.012 0.04 0.03" pos="0.045 0 0.05" mass="0.001"/>

      <!-- neck: NeckOffsetZ 126.5 mm; neck 0.06 kg, head 0.52 kg -->
      <body name="neck" pos="0 0 0.1265">
        <joint name="HeadYaw" axis="0 0 1" range="-2.0857 2.0857"/>
        <geom name="neck" type="cylinder" size="0.015 0.012" pos="0 0 0.005" mass="0.06"/>
        <body name="head">
          <joint name="HeadPitch" axis="0 1 0" range="-0.6720 0.5149"/>
          <geom name="head" type="sphere" size="0.062" pos="0 0 0.06" mass="0.52"/>
          <geom name="visor" class="trim" type="box" size="0.01 0.04 0.015" pos="0.058 0 0.065" mass="0.001"/>
        </body>
      </body>

      <!-- left arm: ShoulderOffsetY 98, ShoulderOffsetZ 100, UpperArmLength 105, ElbowOffsetY 15,
           LowerArmLength 55.95 (+ hand 57.75) mm; shoulder 0.07, upper arm 0.12, elbow 0.06, forearm+hand 0.27 kg -->
      <body name="l_shoulder" pos="0 0.098 0.1">
        <joint name="LShoulderPitch" axis="0 1 0" range="-2.0857 2.0857"/>
        <geom name="l_shoulder" type="sphere" size="0.022" mass="0.07"/>
        <body name="l_upper_arm">
          <joint name="LShoulderRoll" axis="0 0 1" range="-0.3142 1.3265"/>
          <geom name="l_upper_arm" type="capsule" fromto="0.02 0 0 0.09 0.01 0" size="0.023" mass="0.12"/>
          <body name="l_elbow" pos="0.105 0.015 0">
            <joint name="LElbowYaw" axis="1 0 0" range="-2.0857 2.0857"/>
            <geom name="l_elbow" type="sphere" size="0.018" mass="0.06"/>
            <body name="l_forearm">
              <joint name="LElbowRoll" axis="0 0 1" range="-1.5446 -0.0349"/>
              <geom name="l_forearm" type="capsule" fromto="0.02 0 0 0.1 0 0" size="0.02" mass="0.27"/>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm: mirror of the left -->
      <body name="r_shoulder" pos="0 -0.098 0.1">
        <joint name="RShoulderPitch" axis="0 1 0" range="-2.0857 2.0857"/>
        <geom name="r_shoulder" type="sphere" size="0.022" mass="0.07"/>
        <body name="r_upper_arm">
          <joint name="RShoulderRoll" axis="0 0 1" range="-1.3265 0.3142"/>
          <geom name="r_upper_arm" type="capsule" fromto="0.02 0 0 0.09 -0.01 0" size="0.023" mass="0.12"/>
          <body name="r_elbow" pos="0.105 -0.015 0">
            <joint name="RElbowYaw" axis="1 0 0" range="-2.0857 2.0857"/>
            <geom name="r_elbow" type="sphere" size="0.018" mass="0.06"/>
            <body name="r_forearm">
              <joint name="RElbowRoll" axis="0 0 1" range="0.0349 1.5446"/>
              <geom name="r_forearm" type="capsule" fromto="0.02 0 0 0.1 0 0" size="0.02" mass="0.27"/>
            </body>
          </body>
        </body>
      </body>

      <!-- left leg: HipOffsetY 50, HipOffsetZ 85, ThighLength 100, TibiaLength 102.9, FootHeight 45.19 mm;
           pelvis 0.07, hip 0.13, thigh 0.40, tibia 0.29, ankle 0.13, foot 0.16 kg.
           HipYawPitch turns about the Y-Z bisectrix (45 degrees), coupled to the right one below. -->
      <body name="l_pelvis" pos="0 0.05 -0.085">
        <joint name="LHipYawPitch" axis="0 0.70710678 -0.70710678" range="-1.1453 0.7408"/>
        <geom name="l_pelvis" type="sphere" size="0.018" mass="0.07"/>
        <body name="l_hip">
          <joint name="LHipRoll" axis="1 0 0" range="-0.3794 0.7904"/>
          <geom name="l_hip" type="sphere" size="0.02" mass="0.13"/>
          <body name="l_thigh">
            <joint name="LHipPitch" axis="0 1 0" range="-1.5359 0.4840"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.028" mass="0.40"/>
            <body name="l_tibia" pos="0 0 -0.1">
              <joint name="LKneePitch" axis="0 1 0" range="-0.0923 2.1125"/>
              <geom name="l_tibia" type="capsule" fromto="0 0 -0.015 0 0 -0.08" size="0.024" mass="0.29"/>
              <body name="l_ankle" pos="0 0 -0.1029">
                <joint name="LAnklePitch" axis="0 1 0" range="-1.1895 0.9227"/>
                <geom name="l_ankle" type="sphere" size="0.016" mass="0.13"/>
                <body name="l_foot">
                  <joint name="LAnkleRoll" axis="1 0 0" range="-0.3978 0.7690"/>
                  <!-- sole 160 x 89 mm, 110 mm ahead of and 50 mm behind the ankle, 45.19 mm below it -->
                  <geom name="l_sole" type="box" size="0.08 0.0445 0.01" pos="0.03 0 -0.03519" mass="0.16"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right leg: mirror of the left; the HipYawPitch axis mirrors to (0, 1, 1)/sqrt(2) -->
      <body name="r_pelvis" pos="0 -0.05 -0.085">
        <joint name="RHipYawPitch" axis="0 0.70710678 0.70710678" range="-1.1453 0.7408"/>
        <geom name="r_pelvis" type="sphere" size="0.018" mass="0.07"/>
        <body name="r_hip">
          <joint name="RHipRoll" axis="1 0 0" range="-0.7904 0.3794"/>
          <geom name="r_hip" type="sphere" size="0.02" mass="0.13"/>
          <body name="r_thigh">
            <joint name="RHipPitch" axis="0 1 0" range="-1.5359 0.4840"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.028" mass="0.40"/>
            <body name="r_tibia" pos="0 0 -0.1">
              <joint name="RKneePitch" axis="0 1 0" range="-0.0923 2.1125"/>
              <geom name="r_tibia" type="capsule" fromto="0 0 -0.015 0 0 -0.08" size="0.024" mass="0.29"/>
              <body name="r_ankle" pos="0 0 -0.1029">
                <joint name="RAnklePitch" axis="0 1 0" range="-1.1895 0.9227"/>
                <geom name="r_ankle" type="sphere" size="0.016" mass="0.13"/>
                <body name="r_foot">
                  <joint name="RAnkleRoll" axis="1 0 0" range="-0.7690 0.3978"/>
                  <geom name="r_sole" type="box" size="0.08 0.0445 0.01" pos="0.03 0 -0.03519" mass="0.16"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- the soles may not pass through each other (the only self-collision kept) -->
    <pair name="sole_sole" geom1="l_sole" geom2="r_sole"/>
  </contact>

  <equality>
    <!-- one motor drives both HipYawPitch joints: RHipYawPitch = LHipYawPitch -->
    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <position name="HeadYaw" joint="HeadYaw"/>
    <position name="HeadPitch" joint="HeadPitch"/>
    <position name="LShoulderPitch" joint="LShoulderPitch"/>
    <position name="LShoulderRoll" joint="LShoulderRoll"/>
    <position name="LElbowYaw" joint="LElbowYaw"/>
    <position name="LElbowRoll" joint="LElbowRoll"/>
    <position name="RShoulderPitch" joint="RShoulderPitch"/>
    <position name="RShoulderRoll" joint="RShoulderRoll"/>
    <position name="RElbowYaw" joint="RElbowYaw"/>
    <position name="RElbowRoll" joint="RElbowRoll"/>
    <position name="LHipYawPitch" joint="LHipYawPitch"/>
    <position name="LHipRoll" joint="LHipRoll"/>
    <position name="LHipPitch" joint="LHipPitch"/>
    <position name="LKneePitch" joint="LKneePitch"/>
    <position name="LAnklePitch" joint="LAnklePitch"/>
    <position name="LAnkleRoll" joint="LAnkleRoll"/>
    <position name="RHipRoll" joint="RHipRoll"/>
    <position name="RHipPitch" joint="RHipPitch"/>
    <position name="RKneePitch" joint="RKneePitch"/>
    <position name="RAnklePitch" joint="RAnklePitch"/>
    <position name="RAnkleRoll" joint="RAnkleRoll"/>
  </actuator>

  <sensor>
    <subtreecom name="com" body="torso"/>
  </sensor>
</mujoco>
