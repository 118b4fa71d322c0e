"""How a walk was walked, beyond its fitness: torques against the drives' limits, joint speeds,
swing-foot clearance, self-contact and torso tilt (bench/gait_quality.py, tests/sim).

The walk is the one ``run_trial`` scores (the same ``simulate`` of the same ``TrialSetup``); the
drives' load is read every physics step from the torque the servo applied
(sim_worker/simulation/walk_load.py), the geometry every recording frame (50 Hz), both up to a fall.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import mujoco
import numpy as np
from pydantic import BaseModel

from sim_worker.simulation.robot import NAO
from sim_worker.simulation.trial import RECORDING_RATE_HZ, TrialSetup, simulate
from sim_worker.simulation.walk_load import load_summary, median_clearance_m, swing_clearances_m


class WalkDiagnostics(BaseModel):
    """Shares are of the time walked (up to a fall), after the ramp-in for the clearance.
    Per-joint lists follow ``NAO.leg_joints``."""

    share_any_leg_joint_at_torque_limit: float  # some leg servo saturated (the torque-speed line)
    share_knee_at_torque_limit: float
    max_share_of_a_leg_joint_over_continuous: float  # the worst leg joint's time over its rating
    max_rms_torque_over_continuous: float  # the leg joint with the highest RMS torque (thermal)
    share_at_torque_limit_by_joint: list[float]
    rms_torque_over_continuous_by_joint: list[float]
    peak_speed_over_no_load_by_joint: list[float]
    median_swing_clearance_m: float  # per step, the swing sole's highest point above the floor
    share_any_self_contact: float
    max_torso_tilt_rad: float


def walk_diagnostics(
    setup: TrialSetup, params: Mapping[str, float], left_first: bool
) -> WalkDiagnostics:
    """Diagnostics of the walk ``setup`` simulates (``params`` resolved, ``left_first`` as the
    gait's first swing)."""
    model = setup.model
    walk = simulate(model, setup.start, setup.ctrl)
    stride = round(1.0 / (RECORDING_RATE_HZ * model.opt.timestep))
    last = walk.fall_frame if walk.fall_frame is not None else len(walk.qpos) - 1
    load = load_summary(walk.leg, last * stride)
    knees = [i for i, j in enumerate(NAO.leg_joints) if j.endswith("KneePitch")]

    frames = walk.qpos[1 : last + 1]
    time_s = np.arange(1, last + 1) / RECORDING_RATE_HZ
    clearances = swing_clearances_m(model, frames, time_s, params["ss_ratio"], left_first)
    data = mujoco.MjData(model)
    pairs = {
        frozenset((int(a), int(b))) for a, b in zip(model.pair_geom1, model.pair_geom2, strict=True)
    }
    contact = np.zeros(len(frames), bool)
    tilt = np.empty(len(frames))
    base = model.body(NAO.base_body).id
    for k, frame in enumerate(frames):
        data.qpos[:] = frame
        mujoco.mj_fwdPosition(model, data)
        contact[k] = any(
            frozenset((int(c.geom1), int(c.geom2))) in pairs and c.dist < 0.0
            for c in data.contact[: data.ncon]
        )
        tilt[k] = math.acos(float(np.clip(data.xmat[base][8], -1.0, 1.0)))
    return WalkDiagnostics(
        share_any_leg_joint_at_torque_limit=load.share_any_at_limit,
        share_knee_at_torque_limit=float(load.share_at_limit[knees].mean()),
        max_share_of_a_leg_joint_over_continuous=float(load.share_over_rating.max()),
        max_rms_torque_over_continuous=float(load.rms_over_rating.max()),
        share_at_torque_limit_by_joint=load.share_at_limit.tolist(),
        rms_torque_over_continuous_by_joint=load.rms_over_rating.tolist(),
        peak_speed_over_no_load_by_joint=load.peak_speed_over_no_load.tolist(),
        median_swing_clearance_m=median_clearance_m(clearances),
        share_any_self_contact=float(contact.mean()),
        max_torso_tilt_rad=float(tilt.max()),
    )
