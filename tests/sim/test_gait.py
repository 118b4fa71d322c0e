"""The gait of section 3: parameter boxes, continuity, the HipYawPitch law, joint limits."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sim_worker.simulation.gait import (
    DEFAULT_PARAMETERS,
    GAIT_PARAMETERS,
    PARAMETER_NAMES,
    STAND_S,
    T_TOT_S,
    ParameterError,
    hip_yaw_pitch_amplitude,
    joint_targets,
    resolve_parameters,
)
from sim_worker.simulation.model import load_model

COMMANDS = [(0.12, 0.0), (0.12, 0.12), (0.12, -0.12), (0.0, 0.3), (0.0, -0.3)]


def test_parameters_are_the_eleven_of_eq5_in_order() -> None:
    assert PARAMETER_NAMES == (
        "ss_ratio", "X_tot", "X_sw0", "X_ds", "Z_st", "Z_sw", "Y_ft", "Y_ss", "Y_ds", "K_R", "K_S",
    )  # fmt: skip
    for parameter in GAIT_PARAMETERS:
        assert parameter.lower <= parameter.default <= parameter.upper
        assert parameter.box_size > 0


def test_resolve_fills_defaults_and_keeps_both_sides_of_a_per_leg_pair() -> None:
    resolved = resolve_parameters({"Z_sw": 0.03, "Y_ss_left": 0.02, "Y_ss_right": 0.04})
    assert resolved["Z_sw"] == 0.03
    assert resolved["Y_ss"] == pytest.approx(0.03)  # the mean (the command's step, a summary)
    assert (resolved["Y_ss_left"], resolved["Y_ss_right"]) == (0.02, 0.04)  # each leg's own
    assert resolved["K_S"] == DEFAULT_PARAMETERS["K_S"]
    assert set(resolved) == set(PARAMETER_NAMES) | {"Y_ss_left", "Y_ss_right"}
    assert set(resolve_parameters({"Z_sw": 0.03})) == set(PARAMETER_NAMES)


@pytest.mark.parametrize(
    ("values", "named", "rule"),
    [
        ({"Z_sw": 0.3}, "Z_sw", "outside its box"),
        ({"ss_ratio": -0.1}, "ss_ratio", "outside its box"),
        ({"X_tot_left": 0.5, "X_tot_right": 0.05}, "X_tot_left", "outside its box"),
        ({"K_R": math.nan}, "K_R", "finite"),
        ({"step_height": 0.02}, "step_height", "unknown"),
        ({"Y_ft_left": 0.1}, "Y_ft", "both sides"),
        ({"Y_ft": 0.1, "Y_ft_left": 0.1, "Y_ft_right": 0.1}, "Y_ft", "not both"),
    ],
)
def test_bad_parameters_are_refused_naming_the_parameter(
    values: dict[str, float], named: str, rule: str
) -> None:
    with pytest.raises(ParameterError, match=rule) as caught:
        resolve_parameters(values)
    assert caught.value.parameter == named
    assert str(caught.value).startswith(f"{named}:")


def phase_boundaries(ss_ratio: float, n_steps: int) -> np.ndarray:
    starts = STAND_S + T_TOT_S * np.arange(n_steps)
    return np.sort(np.concatenate([starts, starts + ss_ratio * T_TOT_S]))


@pytest.mark.parametrize(("v", "omega"), COMMANDS)
def test_every_joint_target_is_continuous_across_phase_changes(v: float, omega: float) -> None:
    params = resolve_parameters({})
    boundaries = phase_boundaries(params["ss_ratio"], 12)
    before = joint_targets(params, v, omega, boundaries - 1e-9)
    after = joint_targets(params, v, omega, boundaries + 1e-9)
    for name in before:
        jump = np.abs(after[name] - before[name]).max()
        assert jump < 1e-6, f"{name} jumps by {jump} rad at a phase change"


@pytest.mark.parametrize(("v", "omega"), COMMANDS)
def test_targets_stay_inside_joint_ranges(v: float, omega: float) -> None:
    model = load_model()
    targets = joint_targets(resolve_parameters({}), v, omega, np.linspace(1e-3, 8.0, 8000))
    for name, angle in targets.items():
        low, high = model.joint(name).range
        assert low <= angle.min() and angle.max() <= high, name


def foot_rotation_in_torso(
    model: mujoco.MjModel, targets: dict[str, float], foot: str
) -> np.ndarray:
    """Rotation vector (rad) of ``foot`` relative to the torso at the given joint angles."""
    data = mujoco.MjData(model)
    for name, value in targets.items():
        data.joint(name).qpos[0] = value
    data.joint("RHipYawPitch").qpos[0] = targets["LHipYawPitch"]
    mujoco.mj_kinematics(model, data)
    relative = data.body("torso").xmat.reshape(3, 3).T @ data.body(foot).xmat.reshape(3, 3)
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, relative.ravel())
    rotation = np.empty(3)
    mujoco.mju_quat2Vel(rotation, quat, 1.0)
    return rotation


@pytest.mark.parametrize("omega", [0.05, -0.05])
def test_hip_yaw_pitch_turns_a_double_step_by_2_omega_t_tot(omega: float) -> None:
    """H_YP rises to H_YPM in the first swing and back in the second; through the 45-degree axes,
    with the H_YP / sqrt(2) hip-pitch compensation, the trunk turns on its stance foot by
    H_YPM / sqrt(2) and the swing foot by as much again relative to the trunk, so the double step
    turns the robot by sqrt(2) |H_YPM| = 2 |omega| T_tot; the feet are parallel again at its end."""
    model = load_model()
    params = resolve_parameters({})
    h_ypm = hip_yaw_pitch_amplitude(omega)
    assert h_ypm == pytest.approx(-math.sqrt(2) * abs(omega) * T_TOT_S)
    double_step_start = STAND_S + 4 * T_TOT_S  # after the ramp-in
    first_swing_end = double_step_start + params["ss_ratio"] * T_TOT_S
    double_step_end = double_step_start + 2 * T_TOT_S
    times = np.array([double_step_start, first_swing_end, double_step_end])
    targets = joint_targets(params, 0.0, omega, times)
    np.testing.assert_allclose(targets["LHipYawPitch"], [0.0, h_ypm, 0.0], atol=1e-12)
    # omega > 0: the left foot swings first, so the right one is the stance foot (and vice versa)
    stance_foot, swing_foot = ("r_foot", "l_foot") if omega > 0 else ("l_foot", "r_foot")
    for index, expected_yaw in ((1, math.copysign(abs(h_ypm) / math.sqrt(2), omega)), (2, 0.0)):
        hyp = float(targets["LHipYawPitch"][index])
        compensated = {"LHipYawPitch": hyp, "LHipPitch": -hyp / math.sqrt(2)}
        compensated["RHipPitch"] = compensated["LHipPitch"]
        stance = foot_rotation_in_torso(model, compensated, stance_foot)
        swing = foot_rotation_in_torso(model, compensated, swing_foot)
        assert -stance[2] == pytest.approx(expected_yaw, rel=0.01, abs=1e-12)
        assert abs(stance[1]) <= 0.05 * abs(hyp)  # the pitch part is compensated
        # the swing foot lands turned by the whole double step's turn from the stance foot
        assert swing[2] - stance[2] == pytest.approx(2 * expected_yaw, rel=0.01, abs=1e-12)
    assert math.sqrt(2) * abs(h_ypm) == pytest.approx(2 * abs(omega) * T_TOT_S)
