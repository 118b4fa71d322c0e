"""Robot twins: one simulated NAO unit, a seeded perturbation of the model that stays fixed for a
registered robot (docs/nao-model.md, "Robot twins"; docs/real-robot.md).

A twin is what a `real` walk draws afresh each time, drawn once and kept: each leg joint's servo
response inside the range of B-Human's fits of a real NAO's joints [BH], each actuator's calibration
offset at the `real` level's spread, one sole friction inside the `real` level's range; and what no
walk draws: each link's mass inside the model's own rounding of the datasheet's masses [DS]. A
symmetric twin is its own mirror image (its two legs share one draw per leg joint, its right
offsets and links mirror its left ones); an asymmetric twin draws each side apart (B-Human's one
robot shows its left and right fits of the same joint anywhere in the range).
A walk on a twin keeps its own placement and floor slope (``task.noise`` and ``seed``).
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import cache
from typing import Self

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from sim_worker.simulation.metrics import DEFAULT_WEIGHTS, FitnessWeights
from sim_worker.simulation.model import actuator_names, load_model
from sim_worker.simulation.noise import NOISE_LEVELS, Unit
from sim_worker.simulation.robot import NAO
from sim_worker.simulation.servo import (
    DAMPING_RATIO_RANGE,
    TIME_CONSTANT_RANGE_S,
    JointResponse,
)
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import TrialOutcome, run_trial

# [BH] the eleven leg joints' fits of one real NAO (servo.py): each twin joint's response is
# drawn uniformly inside their spread, as the `real` level draws it per walk (noise.py)
TWIN_TIME_CONSTANT_RANGE_S = TIME_CONSTANT_RANGE_S
TWIN_DAMPING_RATIO_RANGE = DAMPING_RATIO_RANGE
# the `real` level's joint calibration spread (normal, sd per actuator) and sole friction range
# (uniform): docs/fitness.md, "Noise levels"
TWIN_OFFSET_SD_RAD = NOISE_LEVELS["real"].servo_offset_sd_rad
_FRICTION = NOISE_LEVELS["real"].friction_range
assert _FRICTION is not None
TWIN_FRICTION_RANGE: tuple[float, float] = _FRICTION
# [DS] the model's link masses are the datasheet's rounded to 10 g (model/README.md, "Bodies"):
# each twin link's mass is drawn uniformly within half that step of the model's figure
MASS_ROUNDING_KG = 0.010
# a calibration offset further out than this many sd is refused in a hand-made profile
OFFSET_SD_LIMIT = 6.0


@cache
def link_masses_kg() -> dict[str, float]:
    """Each massive body of the robot and its mass in the model (kg), in model order."""
    model = load_model()
    return {
        model.body(i).name: float(model.body_mass[i])
        for i in range(1, model.nbody)
        if model.body_mass[i] > 0.0
    }


def mass_scale_range(body: str) -> tuple[float, float]:
    """The scales of ``body``'s mass that keep it within half the rounding step of the model's."""
    share = 0.5 * MASS_ROUNDING_KG / link_masses_kg()[body]
    return (1.0 - share, 1.0 + share)


def twin_actuators() -> tuple[str, ...]:
    """Every actuator, in control order (each takes one fixed calibration offset)."""
    return actuator_names(load_model())


def _mirror(joint: str) -> str:
    side = {"L": "R", "R": "L"}[joint[0]]
    return side + joint[1:]


def _partner(actuator: str) -> str:
    """The actuator whose mirror image ``actuator`` is (itself on the sagittal plane)."""
    return _mirror(actuator) if actuator[0] in "LR" else actuator


def _mirror_body(body: str) -> str | None:
    """The body's mirror image across the sagittal plane (None: a body on the plane)."""
    side = {"l_": "r_", "r_": "l_"}.get(body[:2])
    return None if side is None else side + body[2:]


@cache
def mirror_offset_sign() -> dict[str, float]:
    """Per right-side actuator with a left partner, and per actuator on the sagittal plane (the
    head's), the sign that maps its partner's angle (its own, on the plane) to its mirror image:
    +1 about y (pitch), -1 about x or z (roll, yaw; on the plane only 0 is its own mirror). A
    reflection across the x-z plane M turns a rotation about a into one about -M a (an axial
    vector); every joint frame of the model is aligned with the torso's at the zero pose, so the
    local axes compare. (LHipYawPitch drives both hips through the model's coupling.)"""
    model = load_model()
    reflect = np.diag([1.0, -1.0, 1.0])
    signs: dict[str, float] = {}
    for name in twin_actuators():
        partner = _partner(name)
        if name[0] == "L" or partner not in twin_actuators():
            continue
        left_axis, right_axis = model.joint(partner).axis, model.joint(name).axis
        signs[name] = float(np.round(-(reflect @ left_axis) @ right_axis))
    return signs


def mirror_offsets(offsets: Mapping[str, float]) -> dict[str, float]:
    """``offsets`` with each right-side actuator's the mirror image of its left partner's, and
    each one on the sagittal plane its own mirror image (0 about x or z)."""
    mirrored = dict(offsets)
    for name, sign in mirror_offset_sign().items():
        partner = _partner(name)
        mirrored[name] = 0.0 if partner == name and sign < 0 else sign * offsets[partner]
    return mirrored


def mirror_masses(masses: Mapping[str, float]) -> dict[str, float]:
    """``masses`` (per body) with each right body's its left mirror's."""
    mirrored = dict(masses)
    for body in masses:
        twin_body = _mirror_body(body)
        if body.startswith("r_") and twin_body is not None:
            mirrored[body] = masses[twin_body]
    return mirrored


class TwinProfile(BaseModel):
    """One twin: its seed, whether its legs are drawn apart, and the drawn unit.

    ``servo_time_constant_s`` / ``servo_damping_ratio``: per leg joint (``NAO.leg_joints``: left
    and right separately; LHipYawPitch is the one motor of both hips) the servo's response.
    ``joint_offset_rad``: per actuator, its fixed calibration offset (added to every target).
    ``sole_friction``: the sliding friction of the soles on the floor. ``link_mass_scale``: per
    massive body, its mass (and inertia) as a multiple of the model's.
    """

    model_config = ConfigDict(frozen=True, extra="forbid")

    seed: int = Field(ge=0, lt=2**63)
    asymmetric: bool
    servo_time_constant_s: dict[str, float]
    servo_damping_ratio: dict[str, float]
    joint_offset_rad: dict[str, float]
    sole_friction: float
    link_mass_scale: dict[str, float]

    @model_validator(mode="after")
    def _check_unit(self) -> Self:
        _check_keys("servo_time_constant_s", self.servo_time_constant_s, NAO.leg_joints)
        _check_keys("servo_damping_ratio", self.servo_damping_ratio, NAO.leg_joints)
        _check_keys("joint_offset_rad", self.joint_offset_rad, twin_actuators())
        _check_keys("link_mass_scale", self.link_mass_scale, tuple(link_masses_kg()))
        for joint in NAO.leg_joints:
            _check_within(
                f"servo_time_constant_s.{joint}",
                self.servo_time_constant_s[joint],
                TWIN_TIME_CONSTANT_RANGE_S,
            )
            _check_within(
                f"servo_damping_ratio.{joint}",
                self.servo_damping_ratio[joint],
                TWIN_DAMPING_RATIO_RANGE,
            )
        limit = OFFSET_SD_LIMIT * TWIN_OFFSET_SD_RAD
        for name, offset in self.joint_offset_rad.items():
            _check_within(f"joint_offset_rad.{name}", offset, (-limit, limit))
        _check_within("sole_friction", self.sole_friction, TWIN_FRICTION_RANGE)
        for body, scale in self.link_mass_scale.items():
            _check_within(f"link_mass_scale.{body}", scale, mass_scale_range(body))
        if not self.asymmetric:
            self._check_mirrored()
        return self

    def _check_mirrored(self) -> None:
        """A symmetric twin is its own mirror image: each right joint's response, calibration
        offset (mirrored) and each right link's mass equal its left partner's."""
        for name, mirrored in mirror_offsets(self.joint_offset_rad).items():
            if self.joint_offset_rad[name] != mirrored:
                raise ValueError(
                    f"joint_offset_rad.{name}: a symmetric twin's offset mirrors "
                    f"{_partner(name)}'s ({mirrored:g}), not {self.joint_offset_rad[name]:g}"
                )
        for body, mirrored in mirror_masses(self.link_mass_scale).items():
            if self.link_mass_scale[body] != mirrored:
                raise ValueError(
                    f"link_mass_scale.{body}: a symmetric twin's links weigh as their "
                    f"mirror's ({mirrored:g}), not {self.link_mass_scale[body]:g}"
                )
        for joint in (j for j in NAO.leg_joints if j.startswith("R")):
            mirror = _mirror(joint)  # (LHipYawPitch: one motor for both hips)
            for field in ("servo_time_constant_s", "servo_damping_ratio"):
                values = getattr(self, field)
                if values[joint] != values[mirror]:
                    raise ValueError(
                        f"{field}.{joint}: a symmetric twin's legs share one response "
                        f"({values[joint]:g} against {mirror}'s {values[mirror]:g})"
                    )

    def responses(self) -> dict[str, JointResponse]:
        """Each leg joint's response (time constant and damping ratio; no speed limit)."""
        return {
            joint: JointResponse(self.servo_time_constant_s[joint], self.servo_damping_ratio[joint])
            for joint in NAO.leg_joints
        }

    def unit(self) -> Unit:
        """The twin's values as the trial runner takes them."""
        return Unit(
            target_offsets_rad=np.array(
                [self.joint_offset_rad[name] for name in twin_actuators()], dtype=np.float64
            ),
            friction=self.sole_friction,
            servo_responses=self.responses(),
            body_mass_scale=dict(self.link_mass_scale),
        )


def _check_keys(field: str, values: Mapping[str, float], expected: tuple[str, ...]) -> None:
    missing, unknown = set(expected) - set(values), set(values) - set(expected)
    if missing or unknown:
        raise ValueError(
            f"{field}: needs exactly {', '.join(expected)}"
            + (f"; missing {', '.join(sorted(missing))}" if missing else "")
            + (f"; unknown {', '.join(sorted(unknown))}" if unknown else "")
        )


def _check_within(field: str, value: float, bounds: tuple[float, float]) -> None:
    if not bounds[0] <= value <= bounds[1]:
        raise ValueError(f"{field}: {value:g} is outside [{bounds[0]:g}, {bounds[1]:g}]")


def _within(bounds: tuple[float, float], share: float) -> float:
    return bounds[0] + (bounds[1] - bounds[0]) * float(share)


def draw_twin(seed: int, *, asymmetric: bool) -> TwinProfile:
    """The twin of ``seed`` (the same seed, the same profile; ``asymmetric`` draws each leg apart).

    Draw order (fixed): the servo responses (one (T, D) per joint of the left leg, then, for an
    asymmetric twin, one per joint of the right leg), the calibration offsets (one per actuator),
    the sole friction, the link masses. A symmetric and an asymmetric twin of one seed share
    their left leg.
    """
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7714]))
    left = [j for j in NAO.leg_joints if j.startswith("L")]
    right = [j for j in NAO.leg_joints if j.startswith("R")]
    drawn = {joint: rng.uniform(size=2) for joint in left}
    for joint in right:
        drawn[joint] = rng.uniform(size=2) if asymmetric else drawn[_mirror(joint)]
    actuators = twin_actuators()
    offsets = dict(
        zip(actuators, rng.normal(0.0, 1.0, len(actuators)) * TWIN_OFFSET_SD_RAD, strict=True)
    )
    friction = _within(TWIN_FRICTION_RANGE, float(rng.uniform()))
    masses = dict(zip(link_masses_kg(), rng.uniform(size=len(link_masses_kg())), strict=True))
    if not asymmetric:  # the right side is the left's mirror image (its own draws unused)
        offsets, masses = mirror_offsets(offsets), mirror_masses(masses)
    return TwinProfile(
        seed=seed,
        asymmetric=asymmetric,
        servo_time_constant_s={
            j: _within(TWIN_TIME_CONSTANT_RANGE_S, drawn[j][0]) for j in NAO.leg_joints
        },
        servo_damping_ratio={
            j: _within(TWIN_DAMPING_RATIO_RANGE, drawn[j][1]) for j in NAO.leg_joints
        },
        joint_offset_rad={name: float(x) for name, x in offsets.items()},
        sole_friction=friction,
        link_mass_scale={
            body: _within(mass_scale_range(body), share) for body, share in masses.items()
        },
    )


def walk_on_twin(
    params: Mapping[str, float],
    task: Task,
    profile: TwinProfile,
    *,
    seed: int,
    weights: FitnessWeights = DEFAULT_WEIGHTS,
) -> TrialOutcome:
    """One walk of the twin: its unit values in place of the walk's draws of the same quantities
    (servo responses, calibration offsets, friction; masses on top), the walk's placement and
    floor slope from ``task.noise`` and ``seed``. The same inputs walk bit-identically."""
    return run_trial(
        params,
        task,
        seed=seed,
        weights=weights,
        unit=profile.unit(),
        meta={"twin_seed": profile.seed, "twin_asymmetric": int(profile.asymmetric)},
    )
