"""The robot descriptor: every model-specific name and limit, in one place.

The trial runner, the metrics, the quality benchmark and the playback read the robot from here: its
scene file, base body, soles, the coupled HipYawPitch joints, and each joint's drive (motor and gear
train) with its stall, continuous and speed limits. The MJCF (sim_worker/simulation/model/nao.xml)
holds the same figures for the physics; tests/sim/test_model.py checks that the two agree. Sources:
sim_worker/simulation/model/README.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Motor:
    """A brushed DC motor's catalogue figures."""

    name: str
    no_load_speed_rpm: float
    stall_torque_n_m: float
    nominal_torque_n_m: float  # the continuous (thermal) rating
    rotor_inertia_kg_m2: float


@dataclass(frozen=True)
class Drive:
    """A motor through a gear train of ratio ``gear_ratio`` and efficiency ``efficiency``."""

    motor: Motor
    gear_ratio: float
    efficiency: float

    @property
    def stall_torque_n_m(self) -> float:
        """Joint torque at full voltage and rest: the top of the torque-speed line."""
        return self.efficiency * self.gear_ratio * self.motor.stall_torque_n_m

    @property
    def continuous_torque_n_m(self) -> float:
        """Joint torque the motor may give continuously (its nominal torque through the gears)."""
        return self.efficiency * self.gear_ratio * self.motor.nominal_torque_n_m

    @property
    def no_load_speed_rad_per_s(self) -> float:
        """Joint speed at which the torque-speed line reaches zero torque."""
        return self.motor.no_load_speed_rpm * 2.0 * math.pi / 60.0 / self.gear_ratio

    @property
    def back_emf_damping_n_m_s(self) -> float:
        """Slope of the torque-speed line (N m s/rad): the joint damping of the model."""
        return self.stall_torque_n_m / self.no_load_speed_rad_per_s

    @property
    def armature_kg_m2(self) -> float:
        """Rotor inertia reflected through the gears."""
        return self.motor.rotor_inertia_kg_m2 * self.gear_ratio**2


@dataclass(frozen=True)
class Servo:
    """The motor board's position law, ``u = kp (target - q) - kv qdot``, clipped at the stall
    torque (full voltage); the back-EMF damping acts on top (the torque-speed line)."""

    kp_n_m_per_rad: float
    kv_n_m_s_per_rad: float


# [DS] Aldebaran NAO H25 V3.3 motors page; rotor inertias [EST]
# (sim_worker/simulation/model/README.md)
RE_MAX_24 = Motor("RE-max 24", 8000.0, 59.5e-3, 12.3e-3, 4.0e-7)
RE_MAX_17 = Motor("RE-max 17", 11900.0, 15.1e-3, 3.4e-3, 0.86e-7)
GEAR_EFFICIENCY = 0.9**3  # [EST] three spur stages at 0.9 each (README.md)
LEG_A = Drive(RE_MAX_24, 201.3, GEAR_EFFICIENCY)
LEG_B = Drive(RE_MAX_24, 130.85, GEAR_EFFICIENCY)
ARM_A = Drive(RE_MAX_17, 150.27, GEAR_EFFICIENCY)
ARM_B = Drive(RE_MAX_17, 173.22, GEAR_EFFICIENCY)
# The boards' position law, fitted on the rig of sim_worker/simulation/servo.py to B-Human's
# measured joint response of the real NAO [BH] (bench/servo_fit.py; docs/nao-model.md): ratio A
# on LHipRoll, ratio B on LKneePitch.
LEG_A_SERVO = Servo(74.82, 0.3646)
LEG_B_SERVO = Servo(29.14, 0.04098)


def board_servo(drive: Drive) -> Servo:
    """[EST] The arm and head drives (no measured response exists): the same boards' law in board
    units, the leg fits' mean gain per unit of stall torque (full duty), times this drive's."""
    fits = ((LEG_A, LEG_A_SERVO), (LEG_B, LEG_B_SERVO))
    kp = sum(s.kp_n_m_per_rad / d.stall_torque_n_m for d, s in fits) / len(fits)
    kv = sum(s.kv_n_m_s_per_rad / d.stall_torque_n_m for d, s in fits) / len(fits)
    return Servo(kp * drive.stall_torque_n_m, kv * drive.stall_torque_n_m)


ARM_A_SERVO = board_servo(ARM_A)
ARM_B_SERVO = board_servo(ARM_B)
# [DCM] the NAO's Device Communication Manager writes joint targets to the boards once a cycle
# (10 ms on NAO V4 and later; B-Human's fit [BH] runs on the same 10 ms frame)
DCM_CYCLE_S = 0.01


@dataclass(frozen=True)
class Robot:
    """A robot model as the simulator uses it."""

    name: str  # the MJCF model name, also written into each recording
    scene_resource: str  # the scene MJCF in sim_worker.simulation (it includes the robot)
    base_body: str
    sole_geoms: tuple[str, str]  # left, right
    floor_geom: str
    coupled_joints: tuple[tuple[str, str], ...]  # (follower, leader): one motor drives both
    drives: dict[str, Drive]  # by actuated joint (= actuator) name
    servos: dict[str, Servo]  # by actuated joint: the board's position law
    leg_joints: tuple[str, ...]
    dcm_cycle_s: float  # a joint target is held this long (the controller's cycle)


_LEG_DRIVES = {"HipYawPitch": LEG_A, "HipRoll": LEG_A, "HipPitch": LEG_B, "KneePitch": LEG_B}
_LEG_DRIVES |= {"AnklePitch": LEG_B, "AnkleRoll": LEG_A}
_ARM_DRIVES = {"ShoulderPitch": ARM_A, "ShoulderRoll": ARM_B, "ElbowYaw": ARM_A, "ElbowRoll": ARM_B}
_SERVOS = {LEG_A: LEG_A_SERVO, LEG_B: LEG_B_SERVO, ARM_A: ARM_A_SERVO, ARM_B: ARM_B_SERVO}

_DRIVES = {
    "HeadYaw": ARM_A,
    "HeadPitch": ARM_B,
    **{f"{s}{j}": d for s in "LR" for j, d in _ARM_DRIVES.items()},
    **{f"{s}{j}": d for s in "LR" for j, d in _LEG_DRIVES.items() if f"{s}{j}" != "RHipYawPitch"},
}

NAO = Robot(
    name="stridelab-nao",
    scene_resource="model/scene.xml",
    base_body="torso",
    sole_geoms=("l_sole", "r_sole"),
    floor_geom="floor",
    coupled_joints=(("RHipYawPitch", "LHipYawPitch"),),
    drives=_DRIVES,
    servos={name: _SERVOS[drive] for name, drive in _DRIVES.items()},
    leg_joints=tuple(f"{s}{j}" for s in "LR" for j in _LEG_DRIVES if f"{s}{j}" != "RHipYawPitch"),
    dcm_cycle_s=DCM_CYCLE_S,
)
ROBOTS: dict[str, Robot] = {NAO.name: NAO}
