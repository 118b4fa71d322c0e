"""Trial-to-trial variation, as a named level of the task: ``none``, ``sim`` or ``real``.

Each level sets the spread of every source of variation; a trial's seed draws one sample of them.
The levels were fixed from their physical reasoning before any re-walk was measured (docs/fitness.md
gives the reasoning and bench/gait_quality.py the measured spread of F at each level).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from sim_worker.simulation.robot import NAO
from sim_worker.simulation.servo import DAMPING_RATIO_RANGE, TIME_CONSTANT_RANGE_S, JointResponse
from sim_worker.simulation.tasks import NoiseLevel

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class NoiseSpread:
    """The spread of each source of variation at one level."""

    servo_offset_sd_rad: float  # constant calibration offset of each joint's target
    initial_heading_sd_rad: float  # the robot's placement at the start
    initial_position_sd_m: float
    friction_range: tuple[float, float] | None  # uniform draw of the sliding friction (None: fixed)
    floor_tilt_sd_rad: float  # the floor's slope, about each horizontal axis
    servo_range: bool = False  # each leg joint's response drawn inside the evidence's range


NOISE_LEVELS: dict[NoiseLevel, NoiseSpread] = {
    # deterministic: every seed walks the same walk
    "none": NoiseSpread(0.0, 0.0, 0.0, None, 0.0),
    # the paper's simulator: an exact robot placed by hand to within a millimetre and 0.1 degree
    "sim": NoiseSpread(0.0, math.radians(0.1), 0.001, None, 0.0),
    # a lab robot: joint calibration to 0.5 degree, placement to 1 degree and 5 mm, a floor whose
    # friction lies anywhere from smooth lino to carpet and that slopes by about 0.3 degree, and
    # each leg servo's response anywhere in the range of B-Human's fits of a real NAO's joints
    "real": NoiseSpread(
        math.radians(0.5), math.radians(1.0), 0.005, (0.6, 1.0), math.radians(0.3), True
    ),
}


@dataclass(frozen=True)
class Variation:
    """One trial's draw of every source of variation."""

    target_offsets_rad: FloatArray  # per actuator
    initial_heading_rad: float
    initial_position_m: tuple[float, float]
    friction: float | None  # None: the model's own
    gravity_m_per_s2: tuple[float, float, float] | None  # None: a level floor
    servo_responses: dict[str, JointResponse] | None = None  # by leg joint; None: the fit's
    body_mass_scale: dict[str, float] | None = None  # by body; None: the model's masses

    @property
    def changes_model(self) -> bool:
        return any(
            x is not None
            for x in (
                self.friction,
                self.gravity_m_per_s2,
                self.servo_responses,
                self.body_mass_scale,
            )
        )


@dataclass(frozen=True)
class Unit:
    """One robot's own values of the unit-to-unit quantities (a twin: simulation/twin.py). They
    replace a walk's draws of the same quantities; placement and floor slope stay the walk's."""

    target_offsets_rad: FloatArray  # per actuator, in control order
    friction: float
    servo_responses: dict[str, JointResponse]  # by leg joint
    body_mass_scale: dict[str, float]  # by body

    def applied_to(self, variation: Variation) -> Variation:
        """``variation`` with this unit's offsets, friction, leg servos and masses."""
        return dataclasses.replace(
            variation,
            target_offsets_rad=self.target_offsets_rad,
            friction=self.friction,
            servo_responses=self.servo_responses,
            body_mass_scale=self.body_mass_scale,
        )


def draw_variation(level: NoiseLevel, seed: int, n_actuators: int) -> Variation:
    """The variation of the trial with ``seed`` at ``level`` (the same seed, the same draw)."""
    spread = NOISE_LEVELS[level]
    rng = np.random.default_rng(np.random.SeedSequence(seed))
    offsets = rng.normal(0.0, 1.0, n_actuators) * spread.servo_offset_sd_rad
    heading = float(rng.normal(0.0, 1.0)) * spread.initial_heading_sd_rad
    position = rng.normal(0.0, 1.0, 2) * spread.initial_position_sd_m
    uniform = float(rng.uniform())
    tilt = rng.normal(0.0, 1.0, 2) * spread.floor_tilt_sd_rad
    friction = None
    if spread.friction_range is not None:
        low, high = spread.friction_range
        friction = low + (high - low) * uniform
    gravity = None
    if spread.floor_tilt_sd_rad > 0.0:
        g = 9.81
        gx, gy = g * math.sin(tilt[0]), g * math.sin(tilt[1])
        gravity = (gx, gy, -math.sqrt(g * g - gx * gx - gy * gy))
    responses = None
    if spread.servo_range:  # drawn last: the other sources keep their draws
        draws = rng.uniform(size=(len(NAO.leg_joints), 2))
        responses = {
            joint: JointResponse(_within(TIME_CONSTANT_RANGE_S, t), _within(DAMPING_RATIO_RANGE, d))
            for joint, (t, d) in zip(NAO.leg_joints, draws, strict=True)
        }
    position_m = (float(position[0]), float(position[1]))
    return Variation(offsets, heading, position_m, friction, gravity, responses)


def _within(bounds: tuple[float, float], share: float) -> float:
    return bounds[0] + (bounds[1] - bounds[0]) * float(share)
