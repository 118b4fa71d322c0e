"""Leg inverse and forward kinematics in the pitch-roll chain of the NAO leg (vectorised).

Frame: the hip joint (where HipYawPitch, HipRoll and HipPitch axes meet), x forward, y left, z up,
with HipYawPitch at zero. The target is the ankle joint (AnklePitch and AnkleRoll axes meet there);
the sole is kept parallel to the trunk.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

THIGH_LENGTH_M = 0.100  # datasheet ThighLength
TIBIA_LENGTH_M = 0.1029  # datasheet TibiaLength
FOOT_HEIGHT_M = 0.04519  # datasheet FootHeight: ankle joint to sole
HIP_OFFSET_Y_M = 0.050  # datasheet HipOffsetY
HIP_OFFSET_Z_M = 0.085  # datasheet HipOffsetZ: torso origin to hip joints
MAX_REACH_M = THIGH_LENGTH_M + TIBIA_LENGTH_M - 1e-6


class UnreachableError(ValueError):
    """An ankle target beyond the straight leg."""


@dataclass(frozen=True)
class LegAngles:
    """Joint angles of one leg (rad), arrays of the same shape."""

    hip_roll: FloatArray
    hip_pitch: FloatArray
    knee_pitch: FloatArray
    ankle_pitch: FloatArray
    ankle_roll: FloatArray


def within_reach(ankle_in_hip_m: FloatArray) -> FloatArray:
    """The targets, those beyond the straight leg pulled back along their line to the hip."""
    reach = np.linalg.norm(ankle_in_hip_m, axis=-1, keepdims=True)
    scale: FloatArray = np.minimum(1.0, MAX_REACH_M / np.maximum(reach, 1e-12))
    return ankle_in_hip_m * scale


def leg_ik(ankle_in_hip_m: FloatArray) -> LegAngles:
    """Joint angles that put the ankle at ``ankle_in_hip_m`` (shape (..., 3)) with the sole flat."""
    x, y, z = ankle_in_hip_m[..., 0], ankle_in_hip_m[..., 1], ankle_in_hip_m[..., 2]
    hip_roll = np.arctan2(y, -z)
    z_in_roll_plane = -np.hypot(y, z)
    reach = np.hypot(x, z_in_roll_plane)
    if np.any(reach > MAX_REACH_M + 1e-9):
        raise UnreachableError(
            f"ankle target {float(np.max(reach)):.4f} m from the hip is beyond reach"
        )
    cos_knee = (reach**2 - THIGH_LENGTH_M**2 - TIBIA_LENGTH_M**2) / (
        2.0 * THIGH_LENGTH_M * TIBIA_LENGTH_M
    )
    knee = np.arccos(np.clip(cos_knee, -1.0, 1.0))
    direction = np.arctan2(-x, -z_in_roll_plane)
    hip_pitch = direction - np.arctan2(
        TIBIA_LENGTH_M * np.sin(knee), THIGH_LENGTH_M + TIBIA_LENGTH_M * np.cos(knee)
    )
    return LegAngles(
        hip_roll=hip_roll,
        hip_pitch=hip_pitch,
        knee_pitch=knee,
        ankle_pitch=-(hip_pitch + knee),
        ankle_roll=-hip_roll,
    )


def leg_fk(angles: LegAngles) -> FloatArray:
    """Ankle position in the hip frame (shape (..., 3)) for the given roll and pitch angles."""
    thigh = angles.hip_pitch
    shank = angles.hip_pitch + angles.knee_pitch
    x = -THIGH_LENGTH_M * np.sin(thigh) - TIBIA_LENGTH_M * np.sin(shank)
    z_in_roll_plane = -THIGH_LENGTH_M * np.cos(thigh) - TIBIA_LENGTH_M * np.cos(shank)
    y = -np.sin(angles.hip_roll) * z_in_roll_plane
    z = np.cos(angles.hip_roll) * z_in_roll_plane
    return np.stack([x, y, z], axis=-1)
