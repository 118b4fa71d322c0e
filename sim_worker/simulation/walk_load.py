"""What a walk asks of the leg drives and how high it lifts its feet, from the simulated states.

The torque a servo applies in a physics step is computed from the state *before* that step (MuJoCo
evaluates the actuators in ``mj_forward`` on the pre-step state, then integrates): pairing the
step's command with the state after it is off by one step. tests/sim/test_quality.py holds this
to a plain ``mj_step`` loop's ``actuator_force``.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from sim_worker.simulation.gait import RAMP_S, STAND_S, step_phase
from sim_worker.simulation.model import actuator_names
from sim_worker.simulation.robot import NAO

FloatArray = npt.NDArray[np.float64]
_CORNERS = np.array([[a, b, c] for a in (-1, 1) for b in (-1, 1) for c in (-1, 1)], float)


@dataclass(frozen=True)
class LegLoad:
    """Per physics step and leg joint (NAO.leg_joints order)."""

    drive_n_m: FloatArray  # the servo's torque: clip(kp (target - q) - kv qdot, +-stall)
    at_limit: npt.NDArray[np.bool_]  # the servo's command reached the stall torque
    torque_n_m: FloatArray  # the joint torque: the servo's less the back-EMF damping
    speed_rad_per_s: FloatArray


def leg_load(model: mujoco.MjModel, pre_states: FloatArray, ctrl: FloatArray) -> LegLoad:
    """The leg drives' load in each step; ``pre_states`` (n, state) are the full-physics states
    before the steps whose commands are ``ctrl`` (n, nu)."""
    names = actuator_names(model)
    legs = [names.index(j) for j in NAO.leg_joints]
    joints = model.actuator_trnid[legs, 0]
    qpos = pre_states[:, 1 + model.jnt_qposadr[joints]]
    qvel = pre_states[:, 1 + model.nq + model.jnt_dofadr[joints]]
    kp = model.actuator_gainprm[legs, 0]
    command = kp * ctrl[:, legs] + model.actuator_biasprm[legs, 1] * qpos
    command = command + model.actuator_biasprm[legs, 2] * qvel
    limit = model.actuator_forcerange[legs, 1]
    drive = np.clip(command, -limit, limit)
    torque = drive - model.dof_damping[model.jnt_dofadr[joints]] * qvel
    return LegLoad(drive, np.abs(command) >= limit, torque, qvel)


def continuous_ratings_n_m() -> FloatArray:
    return np.array([NAO.drives[j].continuous_torque_n_m for j in NAO.leg_joints])


def no_load_speeds_rad_per_s() -> FloatArray:
    return np.array([NAO.drives[j].no_load_speed_rad_per_s for j in NAO.leg_joints])


def sole_heights(model: mujoco.MjModel, frames: FloatArray) -> FloatArray:
    """Per frame (qpos rows), the lowest corner of each sole above the floor (n, 2)."""
    data = mujoco.MjData(model)
    soles = [model.geom(g).id for g in NAO.sole_geoms]
    heights = np.empty((len(frames), 2))
    for k, frame in enumerate(frames):
        data.qpos[:] = frame
        mujoco.mj_kinematics(model, data)
        for side, geom in enumerate(soles):
            corners = _CORNERS * model.geom_size[geom]
            rotation = data.geom_xmat[geom].reshape(3, 3)
            heights[k, side] = float((data.geom_xpos[geom] + corners @ rotation.T)[:, 2].min())
    return heights


def swing_clearances_m(
    model: mujoco.MjModel, frames: FloatArray, time_s: FloatArray, ss_ratio: float, left_first: bool
) -> list[float]:
    """Per step after the ramp-in, the swing sole's highest point above the floor (frames at
    ``time_s``; steps with fewer than three frames of swing are left out)."""
    heights = sole_heights(model, frames)
    phase = step_phase(time_s, ss_ratio, left_first)
    ramped = time_s > STAND_S + RAMP_S
    clearances = []
    for step in np.unique(phase.step_index[ramped]):
        swing = (phase.step_index == step) & phase.single_support & ramped
        if swing.sum() >= 3:
            side = 0 if phase.left_swings[swing][0] else 1
            clearances.append(float(heights[swing, side].max()))
    return clearances


@dataclass(frozen=True)
class LoadSummary:
    """A walk's drive load over its first ``steps`` physics steps, per leg joint."""

    share_any_at_limit: float
    share_at_limit: FloatArray
    rms_over_rating: FloatArray
    peak_speed_over_no_load: FloatArray
    share_over_rating: FloatArray


def load_summary(leg: LegLoad, steps: int) -> LoadSummary:
    at_limit, torque = leg.at_limit[:steps], leg.torque_n_m[:steps]
    continuous = continuous_ratings_n_m()
    return LoadSummary(
        float(at_limit.any(axis=1).mean()),
        at_limit.mean(axis=0),
        np.sqrt(np.mean(torque**2, axis=0)) / continuous,
        np.max(np.abs(leg.speed_rad_per_s[:steps]), axis=0) / no_load_speeds_rad_per_s(),
        (np.abs(torque) > continuous).mean(axis=0),
    )


def median_clearance_m(clearances: list[float]) -> float:
    return float(np.median(clearances)) if clearances else 0.0


def footprints_x_m(
    model: mujoco.MjModel, frames: FloatArray, time_s: FloatArray, ss_ratio: float, left_first: bool
) -> FloatArray:
    """Per step after the ramp-in, the world x of the swing sole's centre where it landed (the
    last frame of its single support)."""
    data = mujoco.MjData(model)
    soles = [model.geom(g).id for g in NAO.sole_geoms]
    phase = step_phase(time_s, ss_ratio, left_first)
    ramped = time_s > STAND_S + RAMP_S
    landings = []
    for step in np.unique(phase.step_index[ramped]):
        swing = np.flatnonzero((phase.step_index == step) & phase.single_support & ramped)
        if swing.size:
            data.qpos[:] = frames[swing[-1]]
            mujoco.mj_kinematics(model, data)
            side = 0 if phase.left_swings[swing[-1]] else 1
            landings.append(float(data.geom_xpos[soles[side]][0]))
    return np.array(landings)
