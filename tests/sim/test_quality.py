"""0X walks as a roboticist would accept: the swing foot lifts, the soles never touch, the torso
stays upright and the servos stay off their torque-speed line and inside their thermal rating
(short walks here; the full figures come from bench/gait_quality.py)."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sim_worker.simulation.diagnostics import walk_diagnostics
from sim_worker.simulation.gait import resolve_parameters
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import STATE_SPEC, setup_trial, simulate


@pytest.mark.parametrize(
    "task",
    [
        Task(kind="circle", radius_m=1.0, duration_s=10.0),
        Task(kind="line", duration_s=10.0),
        Task(kind="turn", omega_rad_per_s=-0.3, duration_s=10.0),
    ],
)
def test_default_gait_lifts_its_feet_and_stays_inside_its_drives(task: Task) -> None:
    params = resolve_parameters({})
    found = walk_diagnostics(setup_trial(params, task, seed=0), params, task.omega >= 0.0)
    assert found.median_swing_clearance_m >= 0.7 * params["Z_sw"], found
    assert found.share_any_leg_joint_at_torque_limit <= 0.05, found
    assert found.max_rms_torque_over_continuous <= 1.0, found
    assert found.share_any_self_contact == 0.0, found
    assert found.max_torso_tilt_rad <= math.radians(15.0), found


def test_saturation_is_counted_from_the_torque_the_servo_applied() -> None:
    """The drives' load of a walk is the actuator force of a plain mj_step loop, step by step:
    the command paired with the state before its step (the state after it is one step late)."""
    params = resolve_parameters({"X_tot": 0.08, "X_sw0": -0.0475, "Z_sw": 0.04})
    setup = setup_trial(params, Task(kind="line", duration_s=3.0), seed=0)
    model = setup.model
    walk = simulate(model, setup.start, setup.ctrl)
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, setup.start, STATE_SPEC)
    legs = [model.actuator(j).id for j in NAO.leg_joints]
    applied = np.empty((len(setup.ctrl), len(legs)))
    for k, row in enumerate(setup.ctrl):
        data.ctrl[:] = row
        mujoco.mj_step(model, data)
        applied[k] = data.actuator_force[legs]
    limit = model.actuator_forcerange[legs, 1]
    at_limit = np.abs(applied) >= limit * (1 - 1e-12)
    assert at_limit.any()  # the walk does push its servos onto their limit
    np.testing.assert_allclose(walk.leg.drive_n_m, applied, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(walk.leg.at_limit, at_limit)
