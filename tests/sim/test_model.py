"""The model is the datasheet: the MJCF agrees with the robot descriptor, the robot and the scene
are separate files, the legs collide with each other, and the model's hash keys its playbacks."""

from __future__ import annotations

from pathlib import Path

import mujoco
import pytest

from sim_worker.simulation.model import load_model, mjcf_hash, model_hash, robot_for, scene_path
from sim_worker.simulation.recording import recording_model_name
from sim_worker.simulation.robot import NAO, Servo
from sim_worker.simulation.servo import (
    EVIDENCE,
    TIME_CONSTANT_RANGE_S,
    JointResponse,
    fit_error,
    rig_model,
    servo_for_response,
)
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial

MODEL_DIR = scene_path().parent


def test_every_drive_in_the_mjcf_is_the_descriptor_s_motor_and_gears() -> None:
    model = load_model()
    assert {model.actuator(i).name for i in range(model.nu)} == set(NAO.drives)
    for name, drive in NAO.drives.items():
        actuator, dof = model.actuator(name), model.joint(name).dofadr[0]
        assert actuator.forcerange == pytest.approx(
            [-drive.stall_torque_n_m, drive.stall_torque_n_m], rel=1e-3
        )
        assert model.dof_damping[dof] == pytest.approx(drive.back_emf_damping_n_m_s, rel=1e-3)
        assert model.dof_armature[dof] == pytest.approx(drive.armature_kg_m2, rel=1e-3)
        servo = NAO.servos[name]
        assert actuator.gainprm[0] == pytest.approx(servo.kp_n_m_per_rad, rel=1e-3)
        assert -actuator.biasprm[2] == pytest.approx(servo.kv_n_m_s_per_rad, rel=1e-3)
        # the torque-speed line: zero torque at the no-load speed
        speed = drive.stall_torque_n_m / model.dof_damping[dof]
        assert speed == pytest.approx(drive.no_load_speed_rad_per_s, rel=1e-3)
    for follower, leader in NAO.coupled_joints:
        dof = model.joint(follower).dofadr[0]
        assert model.dof_armature[dof] == model.dof_damping[dof] == 0.0  # driven by the leader
        assert leader in NAO.drives and follower not in NAO.drives


# The pooled RMS residuals bench/servo_fit.py reports for the fitted gains (docs/nao-model.md).
FIT_RESIDUAL_RAD = {"LHipRoll": 0.0079, "LKneePitch": 0.0076}


@pytest.mark.parametrize("joint", sorted(FIT_RESIDUAL_RAD))
def test_the_leg_servos_answer_a_step_and_the_gait_as_the_real_nao_s_joints(joint: str) -> None:
    """The model's own gains reproduce B-Human's measured response of this joint to within the
    fit's residual, and they are the fit: a 20 % softer or stiffer servo, or more or less
    velocity feedback, answers worse."""
    model = rig_model()
    own = NAO.servos[joint]
    error = fit_error(joint, own, model)
    assert error <= FIT_RESIDUAL_RAD[joint] * 1.02
    for kp, kv in ((1.2, 1.0), (0.8, 1.0), (1.0, 2.0), (1.0, 0.5)):
        other = Servo(own.kp_n_m_per_rad * kp, own.kv_n_m_s_per_rad * kv + 0.02 * (kv - 1))
        assert fit_error(joint, other, model) > error


def test_the_servo_range_spans_the_evidence_and_scales_the_fit() -> None:
    """The `real` level's servo range is the evidence's; its middle is near the fit."""
    low, high = TIME_CONSTANT_RANGE_S
    assert low == min(e.time_constant_s for e in EVIDENCE.values()) < high
    fitted = EVIDENCE["LKneePitch"]
    same = servo_for_response("LKneePitch", fitted)
    assert same.kp_n_m_per_rad == pytest.approx(NAO.servos["LKneePitch"].kp_n_m_per_rad)
    assert same.kv_n_m_s_per_rad == pytest.approx(NAO.servos["LKneePitch"].kv_n_m_s_per_rad)
    slower = servo_for_response("LKneePitch", JointResponse(high, fitted.damping_ratio))
    assert slower.kp_n_m_per_rad < NAO.servos["LKneePitch"].kp_n_m_per_rad


def test_robot_and_scene_are_separate_files_with_a_readme_and_changelog() -> None:
    robot = mujoco.MjModel.from_xml_path(str(MODEL_DIR / "nao.xml"))
    assert mujoco.mj_name2id(robot, mujoco.mjtObj.mjOBJ_GEOM, NAO.floor_geom) == -1
    assert load_model().geom(NAO.floor_geom).id >= 0
    for name in ("README.md", "CHANGELOG.md"):
        assert (MODEL_DIR / name).read_text().strip()


def leg_contacts(qpos_by_joint: dict[str, float]) -> set[frozenset[str]]:
    model = load_model()
    data = mujoco.MjData(model)
    data.qpos[2] = 1.0  # in the air: only self-contacts
    for name, value in qpos_by_joint.items():
        data.joint(name).qpos[0] = value
    mujoco.mj_forward(model, data)
    return {
        frozenset((model.geom(c.geom1).name, model.geom(c.geom2).name))
        for c in data.contact[: data.ncon]
        if c.dist < 0.0
    }


def test_the_legs_collide_with_each_other_and_the_thighs_with_the_torso() -> None:
    model = load_model()
    assert leg_contacts({}) == set()  # standing straight: nothing touches
    crossed = leg_contacts({"LHipRoll": -0.35, "RHipRoll": 0.35})  # legs rolled into each other
    for pair in (("l_sole", "r_sole"), ("l_tibia", "r_tibia"), ("l_thigh", "r_thigh")):
        assert frozenset(pair) in crossed
    pairs = {
        frozenset((model.geom(int(a)).name, model.geom(int(b)).name))
        for a, b in zip(model.pair_geom1, model.pair_geom2, strict=True)
    }
    for left in ("l_thigh", "l_tibia", "l_sole"):
        for right in ("r_thigh", "r_tibia", "r_sole"):
            assert frozenset((left, right)) in pairs
    assert {frozenset((f"{side}_thigh", "torso")) for side in "lr"} <= pairs


def test_recordings_name_the_model_and_its_hash_covers_every_file(tmp_path: Path) -> None:
    outcome = run_trial({}, Task(kind="line", duration_s=1.0), seed=0)
    assert recording_model_name(outcome.recording.to_bytes()) == NAO.name
    assert outcome.recording.meta["model_hash"] == model_hash(NAO.name)
    for name in ("scene.xml", "nao.xml"):
        (tmp_path / name).write_text((MODEL_DIR / name).read_text())
    assert mjcf_hash(tmp_path / "scene.xml") == model_hash(NAO.name)
    robot = tmp_path / "nao.xml"  # a change to the included robot file changes the hash
    robot.write_text(robot.read_text().replace('mass="0.29"', 'mass="0.30"'))
    assert mjcf_hash(tmp_path / "scene.xml") != model_hash(NAO.name)
    with pytest.raises(ValueError, match="unknown robot model"):
        robot_for("another-robot")
