"""The NAO-like MJCF model (package data) and its stable names."""

from __future__ import annotations

import copy
from functools import cache
from importlib import resources

import mujoco

MODEL_RESOURCE = "model/nao.xml"
BASE_BODY = "torso"
SOLE_GEOMS = ("l_sole", "r_sole")
FLOOR_GEOM = "floor"


@cache
def model_xml() -> str:
    """The MJCF text of the model."""
    return resources.files("sim_worker").joinpath(MODEL_RESOURCE).read_text()


@cache
def load_model() -> mujoco.MjModel:
    """The compiled model, cached: read-only (``model_with_friction`` gives varied copies)."""
    return mujoco.MjModel.from_xml_string(model_xml())


@cache
def model_with_friction(sliding_friction: float | None) -> mujoco.MjModel:
    """The model with every geom's sliding friction set to ``sliding_friction`` (None: as is)."""
    base = load_model()
    if sliding_friction is None:
        return base
    if not 0.0 < sliding_friction <= 5.0:
        raise ValueError(f"friction must be in ]0, 5], got {sliding_friction}")
    varied = copy.deepcopy(base)
    varied.geom_friction[:, 0] = sliding_friction
    return varied


def actuator_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """Actuator names in control order (each actuator drives the joint of the same name)."""
    return tuple(model.actuator(i).name for i in range(model.nu))


def hinge_joint_names(model: mujoco.MjModel) -> tuple[str, ...]:
    """Hinge joint names in qpos order, after the floating base."""
    return tuple(
        model.joint(i).name
        for i in range(model.njnt)
        if model.jnt_type[i] == mujoco.mjtJoint.mjJNT_HINGE
    )


# Datasheet no-load joint speeds (rad/s), NAO H25 V3.3. Position servos do not enforce them; the
# gait's targets are checked against them in tests/sim/test_gait.py.
JOINT_SPEED_LIMITS_RAD_PER_S: dict[str, float] = {
    "HeadYaw": 8.27,
    "HeadPitch": 7.19,
    **{f"{s}ShoulderPitch": 8.27 for s in "LR"},
    **{f"{s}ShoulderRoll": 7.19 for s in "LR"},
    **{f"{s}ElbowYaw": 8.27 for s in "LR"},
    **{f"{s}ElbowRoll": 7.19 for s in "LR"},
    "LHipYawPitch": 4.16,
    **{f"{s}HipRoll": 4.16 for s in "LR"},
    **{f"{s}HipPitch": 6.40 for s in "LR"},
    **{f"{s}KneePitch": 6.40 for s in "LR"},
    **{f"{s}AnklePitch": 6.40 for s in "LR"},
    **{f"{s}AnkleRoll": 4.16 for s in "LR"},
}
