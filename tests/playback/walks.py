"""Short real walks and a small test model for the playback tests (cached per process)."""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from sim_worker.simulation.gait import DEFAULT_PARAMETERS
from sim_worker.simulation.recording import Recording
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import commanded_recording, run_trial

SMALL_MODEL = Path(__file__).with_name("small_model.xml")
WALK_S = 1.5


@cache
def short_walk(seed: int = 1) -> Recording:
    """A real simulated walk of ``WALK_S`` seconds on the NAO model."""
    task = Task(kind="circle", duration_s=WALK_S)
    return run_trial(DEFAULT_PARAMETERS, task, seed=seed).recording


@cache
def short_commanded_walk() -> Recording:
    return commanded_recording(DEFAULT_PARAMETERS, Task(kind="circle", duration_s=WALK_S))


@cache
def small_model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(SMALL_MODEL))


def small_model_walk(n_frames: int = 51, rate_hz: float = 50.0) -> Recording:
    """The small model's base sliding along x while its three hinges swing."""
    model = small_model()
    time_s = np.arange(n_frames) / rate_hz
    qpos = np.tile(model.qpos0, (n_frames, 1))
    qpos[:, 0] = 0.2 * time_s
    qpos[:, 7:10] = np.stack([np.sin(time_s), 0.5 * np.sin(2 * time_s), np.sin(3 * time_s)], -1)
    return Recording(
        rate_hz=rate_hz,
        qpos=qpos,
        joint_names=("neck_yaw", "hip_pitch", "knee_pitch"),
        com_xy_m=qpos[:, :2].copy(),
        intended_path_xy_m=np.array([[0.0, 0.0], [1.0, 0.0]]),
    )


def body_path(model: Any, body_id: int) -> str:
    """The chain of body names from the world down to ``body_id``, e.g. "torso/l_hip"."""
    names = []
    while body_id != 0:
        names.append(model.body(body_id).name)
        body_id = int(model.body_parentid[body_id])
    return "/".join(reversed(names))
