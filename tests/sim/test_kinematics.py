"""Leg kinematics: IK/FK round trip over the reachable workspace, and FK against the MJCF."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim_worker.simulation.kinematics import (
    HIP_OFFSET_Y_M,
    HIP_OFFSET_Z_M,
    MAX_REACH_M,
    LegAngles,
    UnreachableError,
    leg_fk,
    leg_ik,
    within_reach,
)
from sim_worker.simulation.model import load_model


def reachable_targets(n: int, seed: int) -> np.ndarray:
    """Ankle targets spread over the reachable workspace below the hip (knee bent 5 to 150 deg)."""
    rng = np.random.default_rng(seed)
    reach = rng.uniform(0.06, MAX_REACH_M * 0.999, n)
    pitch = rng.uniform(-0.9, 0.9, n)
    roll = rng.uniform(-0.5, 0.5, n)
    x = -reach * np.sin(pitch)
    depth = reach * np.cos(pitch)
    return np.stack([x, depth * np.sin(roll), -depth * np.cos(roll)], axis=-1)


def test_fk_of_ik_returns_the_target_within_a_tenth_of_a_millimetre() -> None:
    targets = reachable_targets(5000, seed=3)
    error_m = np.linalg.norm(leg_fk(leg_ik(targets)) - targets, axis=-1)
    assert error_m.max() < 1e-4


def test_ik_keeps_the_sole_parallel_to_the_trunk() -> None:
    angles = leg_ik(reachable_targets(200, seed=4))
    np.testing.assert_allclose(angles.ankle_pitch, -(angles.hip_pitch + angles.knee_pitch))
    np.testing.assert_allclose(angles.ankle_roll, -angles.hip_roll)


def test_target_beyond_the_straight_leg_is_refused() -> None:
    with pytest.raises(UnreachableError, match="beyond reach"):
        leg_ik(np.array([0.0, 0.0, -0.21]))


@pytest.mark.parametrize("side", ["l", "r"])
def test_fk_matches_the_mjcf_leg(side: str) -> None:
    model = load_model()
    data = mujoco.MjData(model)
    prefix = side.upper()
    rng = np.random.default_rng(5)
    for _ in range(20):
        angles = LegAngles(*(np.array(v) for v in rng.uniform(-0.4, 0.4, 5)))
        angles = LegAngles(
            angles.hip_roll,
            angles.hip_pitch,
            abs(angles.knee_pitch),
            angles.ankle_pitch,
            angles.ankle_roll,
        )
        data.qpos[:] = model.qpos0
        for joint, value in zip(
            ("HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll"),
            (
                angles.hip_roll,
                angles.hip_pitch,
                angles.knee_pitch,
                angles.ankle_pitch,
                angles.ankle_roll,
            ),
            strict=True,
        ):
            data.joint(f"{prefix}{joint}").qpos[0] = value
        mujoco.mj_kinematics(model, data)
        hip_in_torso = np.array(
            [0.0, HIP_OFFSET_Y_M if side == "l" else -HIP_OFFSET_Y_M, -HIP_OFFSET_Z_M]
        )
        torso = data.body("torso")
        ankle_in_torso = torso.xmat.reshape(3, 3).T @ (data.body(f"{side}_ankle").xpos - torso.xpos)
        np.testing.assert_allclose(ankle_in_torso - hip_in_torso, leg_fk(angles), atol=1e-9)


def test_targets_beyond_reach_are_pulled_back_onto_the_straight_leg() -> None:
    targets = np.array([[0.05, 0.02, -0.25], [0.01, 0.0, -0.15]])
    pulled = within_reach(targets)
    assert np.linalg.norm(pulled[0]) == pytest.approx(MAX_REACH_M)
    np.testing.assert_allclose(np.cross(pulled[0], targets[0]), 0.0, atol=1e-15)
    np.testing.assert_array_equal(pulled[1], targets[1])
    assert leg_ik(pulled).knee_pitch[0] < 0.01  # straight, but for the 1 um safety margin
