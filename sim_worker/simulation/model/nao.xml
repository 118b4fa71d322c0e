<!--
  StrideLab NAO: the robot alone (the floor and light are in scene.xml). A datasheet in MJCF, written
  from public figures; no third-party model or mesh is copied. Every number's source is in README.md
  beside this file: [DS] the Aldebaran NAO H25 V3.3 documentation (link offsets, masses, joint ranges,
  motors and gear ratios), [BH] B-Human's measured joint response of the real NAO (the servo law),
  [EST] an estimate
  with its reasoning in README.md. SI units; angles in radians.
  Frames: x forward, y left, z up; at zero angles the legs hang straight and the arms point forward.
-->
<mujoco model="stridelab-nao">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <!-- robot geoms meet the floor only (contype 2 never meets conaffinity 2); self-collision is the
         explicit <contact> pairs below -->
    <geom contype="2" conaffinity="1" condim="3" friction="0.9 0.005 0.0001" rgba="0.85 0.85 0.88 1"/>
    <joint type="hinge"/>
    <default class="trim">
      <geom rgba="0.95 0.55 0.15 1"/>
    </default>
    <!--
      Drives: each joint is a position servo on a brushed DC motor through a gear train.
        forcerange = eta * N * stall torque            (the motor at full voltage, at rest)
        damping    = forcerange / no-load joint speed  (the back-EMF: torque falls to 0 at no-load speed)
        armature   = rotor inertia * N^2               (the rotor as seen at the joint)
        kp, kv     = the boards' position law, fitted to B-Human's measured joint response of the
                     real NAO [BH] on the rig of sim_worker/servo.py (bench/servo_fit.py)
      so that the joint torque is clip(kp (target - q) - kv qdot, +-forcerange) - damping * qdot:
      the motor's torque-speed line once the servo saturates. eta = 0.9^3 = 0.729 [EST: README.md].
      Targets are held for the DCM's 10 ms cycle (sim_worker/trial.py). Derivations of each figure
      in README.md; sim_worker/robot.py holds the same datasheet and tests/sim/test_model.py checks
      that the two agree.
    -->
    <!-- RE-max 24 [DS] (stall 59.5 mN m, 8,000 rpm; rotor 4.0 g cm^2 [EST]), ratio A 201.3 [DS]:
         stall 8.731 N m, no-load 4.162 rad/s, armature 0.01621 kg m^2, continuous 1.805 N m -->
    <default class="leg_a">
      <joint damping="2.098" armature="0.016209"/>
      <position kp="74.82" kv="0.3646" forcerange="-8.731 8.731"/>
    </default>
    <!-- RE-max 24, ratio B 130.85 [DS]: stall 5.676 N m, no-load 6.402 rad/s, armature 0.006849 kg m^2,
         continuous 1.173 N m -->
    <default class="leg_b">
      <joint damping="0.88649" armature="0.0068487"/>
      <position kp="29.14" kv="0.04098" forcerange="-5.676 5.676"/>
    </default>
    <!-- RE-max 17 [DS] (stall 15.1 mN m, 11,900 rpm; rotor 0.86 g cm^2 [EST]), ratio A 150.27 [DS]:
         stall 1.654 N m, no-load 8.293 rad/s, armature 0.001942 kg m^2 -->
    <default class="arm_a">
      <joint damping="0.19947" armature="0.001942"/>
      <position kp="11.334" kv="0.040508" forcerange="-1.654 1.654"/>
    </default>
    <!-- RE-max 17, ratio B 173.22 [DS]: stall 1.907 N m, no-load 7.194 rad/s, armature 0.00258 kg m^2 -->
    <default class="arm_b">
      <joint damping="0.26505" armature="0.0025804"/>
      <position kp="13.065" kv="0.046695" forcerange="-1.907 1.907"/>
    </default>
    <!-- the right HipYawPitch has no motor of its own: it follows the left one (equality below) -->
    <default class="follower">
      <joint damping="0" armature="0"/>
    </default>
  </default>

  <worldbody>
    <!-- torso origin: 85 mm above the hip joints (HipOffsetZ) [DS], 126.5 mm below the neck -->
    <body name="torso" pos="0 0 0.32">
      <freejoint name="root"/>
      <!-- torso 1.04 kg [DS]; the box ends 30 mm above the hip joints, where the shell opens for the
           thighs [EST: outline] -->
      <geom name="torso" type="box" size="0.045 0.065 0.085" pos="-0.005 0 0.03" mass="1.04"/>
      <geom name="chest" class="trim" type="box" size="0.012 0.04 0.03" pos="0.045 0 0.05" mass="0.001"/>

      <!-- neck: NeckOffsetZ 126.5 mm; neck 0.06 kg, head 0.52 kg [DS] -->
      <body name="neck" pos="0 0 0.1265">
        <joint name="HeadYaw" class="arm_a" axis="0 0 1" range="-2.0857 2.0857"/>
        <geom name="neck" type="cylinder" size="0.015 0.012" pos="0 0 0.005" mass="0.06"/>
        <body name="head">
          <joint name="HeadPitch" class="arm_b" axis="0 1 0" range="-0.6720 0.5149"/>
          <geom name="head" type="sphere" size="0.062" pos="0 0 0.06" mass="0.52"/>
          <geom name="visor" class="trim" type="box" size="0.01 0.04 0.015" pos="0.058 0 0.065" mass="0.001"/>
        </body>
      </body>

      <!-- left arm: ShoulderOffsetY 98, ShoulderOffsetZ 100, UpperArmLength 105, ElbowOffsetY 15,
           LowerArmLength 55.95 (+ hand 57.75) mm; shoulder 0.07, upper arm 0.12, elbow 0.06,
           forearm + hand 0.27 kg [DS] -->
      <body name="l_shoulder" pos="0 0.098 0.1">
        <joint name="LShoulderPitch" class="arm_a" axis="0 1 0" range="-2.0857 2.0857"/>
        <geom name="l_shoulder" type="sphere" size="0.022" mass="0.07"/>
        <body name="l_upper_arm">
          <joint name="LShoulderRoll" class="arm_b" axis="0 0 1" range="-0.3142 1.3265"/>
          <geom name="l_upper_arm" type="capsule" fromto="0.02 0 0 0.09 0.01 0" size="0.023" mass="0.12"/>
          <body name="l_elbow" pos="0.105 0.015 0">
            <joint name="LElbowYaw" class="arm_a" axis="1 0 0" range="-2.0857 2.0857"/>
            <geom name="l_elbow" type="sphere" size="0.018" mass="0.06"/>
            <body name="l_forearm">
              <joint name="LElbowRoll" class="arm_b" axis="0 0 1" range="-1.5446 -0.0349"/>
              <geom name="l_forearm" type="capsule" fromto="0.02 0 0 0.1 0 0" size="0.02" mass="0.27"/>
            </body>
          </body>
        </body>
      </body>

      <!-- right arm: mirror of the left -->
      <body name="r_shoulder" pos="0 -0.098 0.1">
        <joint name="RShoulderPitch" class="arm_a" axis="0 1 0" range="-2.0857 2.0857"/>
        <geom name="r_shoulder" type="sphere" size="0.022" mass="0.07"/>
        <body name="r_upper_arm">
          <joint name="RShoulderRoll" class="arm_b" axis="0 0 1" range="-1.3265 0.3142"/>
          <geom name="r_upper_arm" type="capsule" fromto="0.02 0 0 0.09 -0.01 0" size="0.023" mass="0.12"/>
          <body name="r_elbow" pos="0.105 -0.015 0">
            <joint name="RElbowYaw" class="arm_a" axis="1 0 0" range="-2.0857 2.0857"/>
            <geom name="r_elbow" type="sphere" size="0.018" mass="0.06"/>
            <body name="r_forearm">
              <joint name="RElbowRoll" class="arm_b" axis="0 0 1" range="0.0349 1.5446"/>
              <geom name="r_forearm" type="capsule" fromto="0.02 0 0 0.1 0 0" size="0.02" mass="0.27"/>
            </body>
          </body>
        </body>
      </body>

      <!-- left leg: HipOffsetY 50, HipOffsetZ 85, ThighLength 100, TibiaLength 102.9, FootHeight 45.19 mm;
           pelvis 0.07, hip 0.13, thigh 0.40, tibia 0.29, ankle 0.13, foot 0.16 kg [DS].
           HipYawPitch turns about the Y-Z bisectrix (45 degrees), coupled to the right one below. -->
      <body name="l_pelvis" pos="0 0.05 -0.085">
        <joint name="LHipYawPitch" class="leg_a" axis="0 0.70710678 -0.70710678" range="-1.1453 0.7408"/>
        <geom name="l_pelvis" type="sphere" size="0.018" mass="0.07"/>
        <body name="l_hip">
          <joint name="LHipRoll" class="leg_a" axis="1 0 0" range="-0.3794 0.7904"/>
          <geom name="l_hip" type="sphere" size="0.02" mass="0.13"/>
          <body name="l_thigh">
            <joint name="LHipPitch" class="leg_b" axis="0 1 0" range="-1.5359 0.4840"/>
            <geom name="l_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.028" mass="0.40"/>
            <body name="l_tibia" pos="0 0 -0.1">
              <joint name="LKneePitch" class="leg_b" axis="0 1 0" range="-0.0923 2.1125"/>
              <geom name="l_tibia" type="capsule" fromto="0 0 -0.015 0 0 -0.08" size="0.024" mass="0.29"/>
              <body name="l_ankle" pos="0 0 -0.1029">
                <joint name="LAnklePitch" class="leg_b" axis="0 1 0" range="-1.1895 0.9227"/>
                <geom name="l_ankle" type="sphere" size="0.016" mass="0.13"/>
                <body name="l_foot">
                  <joint name="LAnkleRoll" class="leg_a" axis="1 0 0" range="-0.3978 0.7690"/>
                  <!-- sole 160 x 89 mm, 110 mm ahead of and 50 mm behind the ankle, 45.19 mm below it [DS];
                       20 mm thick [EST] -->
                  <geom name="l_sole" type="box" size="0.08 0.0445 0.01" pos="0.03 0 -0.03519" mass="0.16"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- right leg: mirror of the left; the HipYawPitch axis mirrors to (0, 1, 1)/sqrt(2) -->
      <body name="r_pelvis" pos="0 -0.05 -0.085">
        <joint name="RHipYawPitch" class="follower" axis="0 0.70710678 0.70710678" range="-1.1453 0.7408"/>
        <geom name="r_pelvis" type="sphere" size="0.018" mass="0.07"/>
        <body name="r_hip">
          <joint name="RHipRoll" class="leg_a" axis="1 0 0" range="-0.7904 0.3794"/>
          <geom name="r_hip" type="sphere" size="0.02" mass="0.13"/>
          <body name="r_thigh">
            <joint name="RHipPitch" class="leg_b" axis="0 1 0" range="-1.5359 0.4840"/>
            <geom name="r_thigh" type="capsule" fromto="0 0 -0.02 0 0 -0.085" size="0.028" mass="0.40"/>
            <body name="r_tibia" pos="0 0 -0.1">
              <joint name="RKneePitch" class="leg_b" axis="0 1 0" range="-0.0923 2.1125"/>
              <geom name="r_tibia" type="capsule" fromto="0 0 -0.015 0 0 -0.08" size="0.024" mass="0.29"/>
              <body name="r_ankle" pos="0 0 -0.1029">
                <joint name="RAnklePitch" class="leg_b" axis="0 1 0" range="-1.1895 0.9227"/>
                <geom name="r_ankle" type="sphere" size="0.016" mass="0.13"/>
                <body name="r_foot">
                  <joint name="RAnkleRoll" class="leg_a" axis="1 0 0" range="-0.7690 0.3978"/>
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
    <!-- whole-leg self-collision: every leg link against every link of the other leg, thighs against
         the torso (the arms hang clear of the legs and are left out) -->
    <pair name="l_thigh_r_thigh" geom1="l_thigh" geom2="r_thigh"/>
    <pair name="l_thigh_r_tibia" geom1="l_thigh" geom2="r_tibia"/>
    <pair name="l_thigh_r_sole" geom1="l_thigh" geom2="r_sole"/>
    <pair name="l_tibia_r_thigh" geom1="l_tibia" geom2="r_thigh"/>
    <pair name="l_tibia_r_tibia" geom1="l_tibia" geom2="r_tibia"/>
    <pair name="l_tibia_r_sole" geom1="l_tibia" geom2="r_sole"/>
    <pair name="l_sole_r_thigh" geom1="l_sole" geom2="r_thigh"/>
    <pair name="l_sole_r_tibia" geom1="l_sole" geom2="r_tibia"/>
    <pair name="l_sole_r_sole" geom1="l_sole" geom2="r_sole"/>
    <pair name="l_thigh_torso" geom1="l_thigh" geom2="torso"/>
    <pair name="r_thigh_torso" geom1="r_thigh" geom2="torso"/>
  </contact>

  <equality>
    <!-- one motor drives both HipYawPitch joints [DS]: RHipYawPitch = LHipYawPitch -->
    <joint name="hip_yaw_pitch_coupling" joint1="RHipYawPitch" joint2="LHipYawPitch" polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <position name="HeadYaw" class="arm_a" joint="HeadYaw"/>
    <position name="HeadPitch" class="arm_b" joint="HeadPitch"/>
    <position name="LShoulderPitch" class="arm_a" joint="LShoulderPitch"/>
    <position name="LShoulderRoll" class="arm_b" joint="LShoulderRoll"/>
    <position name="LElbowYaw" class="arm_a" joint="LElbowYaw"/>
    <position name="LElbowRoll" class="arm_b" joint="LElbowRoll"/>
    <position name="RShoulderPitch" class="arm_a" joint="RShoulderPitch"/>
    <position name="RShoulderRoll" class="arm_b" joint="RShoulderRoll"/>
    <position name="RElbowYaw" class="arm_a" joint="RElbowYaw"/>
    <position name="RElbowRoll" class="arm_b" joint="RElbowRoll"/>
    <position name="LHipYawPitch" class="leg_a" joint="LHipYawPitch"/>
    <position name="LHipRoll" class="leg_a" joint="LHipRoll"/>
    <position name="LHipPitch" class="leg_b" joint="LHipPitch"/>
    <position name="LKneePitch" class="leg_b" joint="LKneePitch"/>
    <position name="LAnklePitch" class="leg_b" joint="LAnklePitch"/>
    <position name="LAnkleRoll" class="leg_a" joint="LAnkleRoll"/>
    <position name="RHipRoll" class="leg_a" joint="RHipRoll"/>
    <position name="RHipPitch" class="leg_b" joint="RHipPitch"/>
    <position name="RKneePitch" class="leg_b" joint="RKneePitch"/>
    <position name="RAnklePitch" class="leg_b" joint="RAnklePitch"/>
    <position name="RAnkleRoll" class="leg_a" joint="RAnkleRoll"/>
  </actuator>

  <sensor>
    <subtreecom name="com" body="torso"/>
  </sensor>
</mujoco>
