"""One simulated trial: the open-loop gait in MuJoCo, its metrics (section 5.2), its recording."""

from __future__ import annotations

import copy
import dataclasses
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt
from mujoco import rollout

from sim_worker.simulation.gait import joint_targets, resolve_parameters
from sim_worker.simulation.metrics import (
    DEFAULT_WEIGHTS,
    FitnessWeights,
    TrialMetrics,
    drive_cost,
    score,
)
from sim_worker.simulation.model import (
    actuator_names,
    hinge_joint_names,
    model_hash,
    model_with_friction,
)
from sim_worker.simulation.noise import Unit, Variation, draw_variation
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.servo import held, servo_for_response, set_servo
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.walk_load import (
    LegLoad,
    leg_load,
    load_summary,
    median_clearance_m,
    swing_clearances_m,
)

FloatArray = npt.NDArray[np.float64]

RECORDING_RATE_HZ = 50.0
CHUNK_S = 2.0  # physics runs in chunks of this length; a fall stops it at the next chunk end
FALL_TAIL_S = 1.0  # the recording goes on this long after a fall
FALL_TILT_RAD = math.radians(50.0)  # torso tilted further than this from upright: fallen
FALL_HEIGHT_M = 0.18  # torso origin lower than this: fallen (standing: about 0.31 m)
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
NAO_ACTUATORS = len(NAO.drives)


@dataclass(frozen=True)
class TrialOutcome:
    metrics: TrialMetrics
    recording: Recording


@dataclass(frozen=True)
class Rollout:
    """Physics samples at the recording rate, up to where the simulation stopped."""

    qpos: FloatArray  # (n_frames, nq)
    com_xy_m: FloatArray  # (n_frames, 2)
    fall_frame: int | None
    leg: LegLoad  # per physics step stepped (up to where the simulation stopped)


def control_sequence(
    model: mujoco.MjModel, params: Mapping[str, float], command: tuple[float, float], n_steps: int
) -> FloatArray:
    """Joint targets per physics step for the gait command (v, omega), shape (n_steps, nu): each
    held for the controller's cycle (the DCM updates a target once every ``NAO.dcm_cycle_s``)."""
    time_s = held((np.arange(n_steps) + 1) * model.opt.timestep, NAO.dcm_cycle_s)
    targets = joint_targets(params, command[0], command[1], time_s)
    return np.stack([targets[name] for name in actuator_names(model)], axis=-1)


def initial_state(
    model: mujoco.MjModel,
    first_targets: FloatArray,
    heading_rad: float,
    position_m: tuple[float, float] = (0.0, 0.0),
) -> FloatArray:
    """Standing at the first targets, soles on the floor, centre of mass over ``position_m``."""
    data = mujoco.MjData(model)
    for name, value in zip(actuator_names(model), first_targets, strict=True):
        data.joint(name).qpos[0] = value
    for follower, leader in NAO.coupled_joints:
        data.joint(follower).qpos[0] = data.joint(leader).qpos[0]
    data.qpos[3:7] = [math.cos(heading_rad / 2), 0.0, 0.0, math.sin(heading_rad / 2)]
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    sole_bottom = min(data.geom(g).xpos[2] - model.geom(g).size[2] for g in NAO.sole_geoms)
    data.qpos[0] += position_m[0] - data.subtree_com[0][0]
    data.qpos[1] += position_m[1] - data.subtree_com[0][1]
    data.qpos[2] -= sole_bottom - 1e-4
    mujoco.mj_forward(model, data)
    state = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, state, STATE_SPEC)
    return state


def fallen(qpos: FloatArray) -> npt.NDArray[np.bool_]:
    """Per frame: torso tilted beyond FALL_TILT_RAD or lower than FALL_HEIGHT_M."""
    qx, qy = qpos[:, 4], qpos[:, 5]
    up_z = 1.0 - 2.0 * (qx**2 + qy**2)
    return (up_z < math.cos(FALL_TILT_RAD)) | (qpos[:, 2] < FALL_HEIGHT_M)


def simulate(model: mujoco.MjModel, state: FloatArray, ctrl: FloatArray) -> Rollout:
    """Step the physics through ``ctrl`` in chunks; stop FALL_TAIL_S after a fall."""
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, state, STATE_SPEC)
    stride = round(1.0 / (RECORDING_RATE_HZ * model.opt.timestep))
    chunk = stride * round(CHUNK_S * RECORDING_RATE_HZ)
    qpos_slice = slice(1, 1 + model.nq)
    frames_qpos = [state[qpos_slice][None, :]]
    mujoco.mj_forward(model, data)
    frames_com = [data.subtree_com[0][None, :2].copy()]
    fall_frame: int | None = None
    stop_step = ctrl.shape[0]
    start = 0
    states = np.empty((1, chunk, state.size))
    sensors = np.empty((1, chunk, model.nsensordata))
    loads = []
    while start < stop_step:
        end = min(start + chunk, stop_step)
        if end - start < chunk:
            states, sensors = states[:, : end - start], sensors[:, : end - start]
        rollout.rollout(
            [model],
            [data],
            state[None],
            np.ascontiguousarray(ctrl[None, start:end]),
            initial_warmstart=data.qacc_warmstart[None],
            state=states,
            sensordata=sensors,
            skip_checks=True,
            nstep=end - start,
        )
        pre_states = np.concatenate([state[None], states[0, :-1]])
        loads.append(leg_load(model, pre_states, ctrl[start:end]))
        state = states[0, -1].copy()
        picked = slice(stride - 1, None, stride)
        frames_qpos.append(states[0, picked, qpos_slice].copy())  # the buffers are reused
        frames_com.append(sensors[0, picked, :2].copy())
        if fall_frame is None:
            falls = np.flatnonzero(fallen(frames_qpos[-1]))
            if falls.size:
                fall_frame = sum(len(f) for f in frames_qpos[:-1]) + int(falls[0])
                stop_step = min(
                    stop_step, fall_frame * stride + round(FALL_TAIL_S / model.opt.timestep)
                )
        start = end
    n_frames = stop_step // stride + 1  # the last chunk may have run past the stop
    leg = LegLoad(
        *(
            np.concatenate([getattr(load, f.name) for load in loads])[:stop_step]
            for f in dataclasses.fields(LegLoad)
        )
    )
    return Rollout(
        np.concatenate(frames_qpos)[:n_frames],
        np.concatenate(frames_com)[:n_frames],
        fall_frame,
        leg,
    )


def heading(qpos: FloatArray) -> FloatArray:
    """Unwrapped torso yaw per frame (rad)."""
    w, x, y, z = qpos[:, 3], qpos[:, 4], qpos[:, 5], qpos[:, 6]
    return np.unwrap(np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y**2 + z**2)))


def trial_model(
    friction: float | None, variation: Variation, base: mujoco.MjModel | None = None
) -> mujoco.MjModel:
    """The model one trial walks: ``base`` (else the scene) with the given friction, else the
    variation's friction, and the variation's floor slope and leg servos."""
    model = model_with_friction(friction) if base is None else base
    if not variation.changes_model and (base is None or friction is None):
        return model
    varied = copy.deepcopy(model)
    chosen = friction if friction is not None else variation.friction
    if chosen is not None:
        varied.geom_friction[:, 0] = chosen
    if variation.gravity_m_per_s2 is not None:
        varied.opt.gravity[:] = variation.gravity_m_per_s2
    for joint, response in (variation.servo_responses or {}).items():
        set_servo(varied, [varied.actuator(joint).id], servo_for_response(joint, response))
    for body, scale in (variation.body_mass_scale or {}).items():
        index = varied.body(body).id  # the same shapes, denser or lighter: inertia scales too
        varied.body_mass[index] *= scale
        varied.body_inertia[index] *= scale
    return varied


@dataclass(frozen=True)
class TrialSetup:
    """What one trial simulates: its model, initial state and control sequence."""

    model: mujoco.MjModel
    start: FloatArray
    ctrl: FloatArray  # (n_steps, nu) joint targets, the variation's servo offsets included
    resolved: Mapping[str, float]  # the parameter set walked


def setup_trial(
    resolved: Mapping[str, float],
    task: Task,
    *,
    seed: int,
    friction: float | None = None,
    base: mujoco.MjModel | None = None,
    unit: Unit | None = None,
) -> TrialSetup:
    """The trial of ``task`` under the resolved ``params`` with ``seed``'s variation (a ``unit``'s
    own values in place of the draws of the same quantities)."""
    variation = draw_variation(task.noise, seed, NAO_ACTUATORS)
    if unit is not None:
        variation = unit.applied_to(variation)
    model = trial_model(friction, variation, base)
    n_steps = round(task.duration_s / model.opt.timestep)
    command = task.gait_command(resolved["X_tot"])
    ctrl = control_sequence(model, resolved, command, n_steps) + variation.target_offsets_rad
    start = initial_state(
        model, ctrl[0], variation.initial_heading_rad, variation.initial_position_m
    )
    return TrialSetup(model, start, ctrl, resolved)


def walk_cost(setup: TrialSetup, walk: Rollout, end: int, left_first: bool) -> float:
    """robot-safe's cost of ``walk`` up to recording frame ``end`` (its fall, else its end)."""
    stride = round(1.0 / (RECORDING_RATE_HZ * setup.model.opt.timestep))
    load = load_summary(walk.leg, end * stride)
    time_s = np.arange(1, end + 1) / RECORDING_RATE_HZ
    frames = walk.qpos[1 : end + 1]
    ss_ratio = setup.resolved["ss_ratio"]
    clearances = swing_clearances_m(setup.model, frames, time_s, ss_ratio, left_first)
    return drive_cost(
        load.share_any_at_limit, list(load.rms_over_rating), median_clearance_m(clearances)
    )


def trial_meta(seed: int, task: Task, friction: float | None) -> dict[str, str | float | int]:
    meta: dict[str, str | float | int] = {
        "seed": seed,
        "task": task.kind,
        "noise": task.noise,
        "model_hash": model_hash(NAO.name),
    }
    if friction is not None:
        meta["friction"] = friction
    return meta


def run_trial(
    params: Mapping[str, float],
    task: Task,
    *,
    seed: int,
    weights: FitnessWeights = DEFAULT_WEIGHTS,
    friction: float | None = None,
    base: mujoco.MjModel | None = None,
    unit: Unit | None = None,
    meta: Mapping[str, str | float | int] | None = None,
) -> TrialOutcome:
    """Simulate one walk of ``task`` under ``params`` (filled and box-checked) and score it.

    ``base`` replaces the scene's model (a variant such as bench/gait_quality.py's stall drives);
    ``unit`` is one robot's own unit-to-unit values (a twin, sim_worker/simulation/twin.py), and
    ``meta`` adds to the recording's.
    """
    started = time.perf_counter()
    setup = setup_trial(
        resolve_parameters(params), task, seed=seed, friction=friction, base=base, unit=unit
    )
    model = setup.model
    walk = simulate(model, setup.start, setup.ctrl)
    end = walk.fall_frame if walk.fall_frame is not None else len(walk.qpos) - 1
    fall_time = None if walk.fall_frame is None else walk.fall_frame / RECORDING_RATE_HZ
    yaw = heading(walk.qpos)
    cost = None
    if weights.fitness == "robot-safe":
        cost = walk_cost(setup, walk, end, task.gait_command(setup.resolved["X_tot"])[1] >= 0.0)
    metrics = score(
        task,
        com_xy_m=walk.com_xy_m[: end + 1],
        turned_rad=float(yaw[end] - yaw[0]),
        fall_time_s=fall_time,
        weights=weights,
        wall_time_s=time.perf_counter() - started,
        cost=cost,
    )
    recording = Recording(
        rate_hz=RECORDING_RATE_HZ,
        qpos=walk.qpos,
        joint_names=hinge_joint_names(model),
        com_xy_m=walk.com_xy_m,
        intended_path_xy_m=task.intended_path_xy(),
        kind="simulated",
        model_name=NAO.name,
        fall_time_s=fall_time,
        meta={**trial_meta(seed, task, friction), **(meta or {})},
    )
    return TrialOutcome(metrics=metrics, recording=recording)


def commanded_recording(params: Mapping[str, float], task: Task) -> Recording:
    """A kinematic replay (no physics): the open-loop targets, the base carried along the path."""
    resolved = resolve_parameters(params)
    model = model_with_friction(None)
    n_frames = round(task.duration_s * RECORDING_RATE_HZ) + 1
    time_s = np.arange(n_frames) / RECORDING_RATE_HZ
    v, omega = task.gait_command(resolved["X_tot"])
    targets = joint_targets(resolved, v, omega, time_s)
    names = actuator_names(model)
    start = initial_state(model, np.array([targets[n][0] for n in names]), 0.0)
    qpos = np.tile(start[1 : 1 + model.nq], (n_frames, 1))
    for name in names:
        qpos[:, model.joint(name).qposadr[0]] = targets[name]
    for follower, leader in NAO.coupled_joints:
        qpos[:, model.joint(follower).qposadr[0]] = targets[leader]
    pose = task.intended_pose(time_s)
    offset_xy = qpos[0, :2].copy()
    cos_h, sin_h = np.cos(pose[:, 2]), np.sin(pose[:, 2])
    qpos[:, 0] = pose[:, 0] + cos_h * offset_xy[0] - sin_h * offset_xy[1]
    qpos[:, 1] = pose[:, 1] + sin_h * offset_xy[0] + cos_h * offset_xy[1]
    zeros = np.zeros(n_frames)
    qpos[:, 3:7] = np.stack([np.cos(pose[:, 2] / 2), zeros, zeros, np.sin(pose[:, 2] / 2)], -1)
    return Recording(
        rate_hz=RECORDING_RATE_HZ,
        qpos=qpos,
        joint_names=hinge_joint_names(model),
        com_xy_m=pose[:, :2],
        intended_path_xy_m=task.intended_path_xy(),
        kind="commanded",
        model_name=NAO.name,
        meta={"task": task.kind, "model_hash": model_hash(NAO.name)},
    )


__all__ = [
    "FitnessWeights",
    "TrialMetrics",
    "TrialOutcome",
    "commanded_recording",
    "run_trial",
]
