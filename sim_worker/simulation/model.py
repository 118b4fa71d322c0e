"""Loading the robot's MJCF scene (package data), its identity hash, and its stable names."""

from __future__ import annotations

import copy
import hashlib
import re
from functools import cache
from importlib import resources
from pathlib import Path

import mujoco

from sim_worker.simulation.robot import NAO, ROBOTS, Robot

_INCLUDE = re.compile(r'<include\s+file="([^"]+)"')


def scene_path(robot: Robot = NAO) -> Path:
    """The scene MJCF file of ``robot`` (it includes the robot's own file)."""
    return Path(str(resources.files("sim_worker.simulation").joinpath(robot.scene_resource)))


@cache
def model_hash(robot_name: str = NAO.name) -> str:
    """The hash of a robot's MJCF files (``mjcf_hash``): it keys cached playbacks."""
    return mjcf_hash(scene_path(robot_for(robot_name)))


def mjcf_hash(scene: Path) -> str:
    """SHA-256 over the MJCF file ``scene`` and every file it includes."""
    digest = hashlib.sha256()
    pending = [scene]
    while pending:
        path = pending.pop(0)
        text = path.read_text()
        digest.update(path.name.encode() + b"\0" + text.encode() + b"\0")
        pending.extend(path.parent / name for name in _INCLUDE.findall(text))
    return digest.hexdigest()


def robot_for(model_name: str) -> Robot:
    """The robot whose MJCF model is named ``model_name`` (as a recording names it)."""
    try:
        return ROBOTS[model_name]
    except KeyError:
        raise ValueError(
            f"unknown robot model {model_name!r} (known: {', '.join(ROBOTS)})"
        ) from None


@cache
def load_model(model_name: str = NAO.name) -> mujoco.MjModel:
    """The compiled scene, cached: read-only (``model_with_friction`` gives varied copies)."""
    return mujoco.MjModel.from_xml_path(str(scene_path(robot_for(model_name))))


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
