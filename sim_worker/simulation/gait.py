"""The parameterised curvilinear gait of Cherubini et al. (2009), section 3: joint targets of time.

The gait is open loop: ``joint_targets`` maps a velocity command and a parameter set to the joint
targets over a whole time grid at once (vectorised). Frame F_R: x forward, y left, z up, fixed to
the trunk; foot positions are the ankle joints relative to the hip joints (see docs/gait.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from sim_worker.simulation.kinematics import HIP_OFFSET_Y_M, leg_ik, within_reach

FloatArray = npt.NDArray[np.float64]

T_TOT_S = 0.4  # step duration T_tot (fixed, as in the paper's experiments)
STAND_S = 0.3  # still stand before the first step
RAMP_S = 1.2  # amplitudes ramp in from 0 to 1 over this time after the stand
NEUTRAL_X_SW0_M = -0.005  # the paper's X_sw0-bar: feet under the centre of mass (zero pitch moment)
ARM_BLEND_LENGTH_M = 0.10  # rotation-law weight |w| b / (|v| + |w| b) of the arm swing on curves
SHOULDER_PITCH_DOWN_RAD = math.pi / 2  # arms hanging vertically
SQRT2 = math.sqrt(2.0)
# The most a single step may turn the robot: the NAO walk's own default MaxStepTheta (0.349 rad,
# Aldebaran NAOqi "Move config" parameters; docs/gait.md). Tighter circles are refused by the task.
MAX_STEP_TURN_RAD = 0.349


@dataclass(frozen=True)
class GaitParameter:
    """One learned parameter of eq. (5): unit, box limits (Delta_j = upper - lower), default 0X,
    and what limits the box (docs/gait.md gives each source in full)."""

    name: str
    unit: str
    lower: float
    upper: float
    default: float
    description: str

    @property
    def box_size(self) -> float:
        return self.upper - self.lower

    @property
    def source(self) -> str:
        """What limits the box (BOX_SOURCES)."""
        return BOX_SOURCES[self.name]

    def bound_kind(self, edge: Literal["lower", "upper"]) -> BoundKind:
        """What kind of limit sets that edge of the box (BOUND_KINDS)."""
        return BOUND_KINDS[self.name][edge == "upper"]


# The stance leg's reach: the straight leg (ThighLength + TibiaLength, kinematics.MAX_REACH_M).
# [NQ] NAOqi's walk (move config, doc.aldebaran.com/2-1/naoqi/motion/control-walk.html; the same
# figures in the ROS nao_driver's footstep clipping): MaxStepX <= 0.08 m, MaxStepY 0.088..0.16 m
# (foot separation), StepHeight 0.005..0.04 m. [DS] joint ranges and the 89 mm sole.
BOX_SOURCES: dict[str, str] = {
    "ss_ratio": "ours: ]0, 1[ by definition; at least 40 ms (4 DCM cycles) of double support",
    "X_tot": "[NQ] MaxStepX 0.08 m, the longest step NAOqi's walk takes; 0: no step",
    "X_sw0": "ours, inside the leg's reach (|x| <= 0.125 m at the shallowest Z_st)",
    "X_ds": "ours: half the longest step (a share of X_tot, the paper); 0: none",
    "Z_st": "upper: the straight leg (0.2029 m) less 3 mm; lower: ours (stance knee ~2x rating)",
    "Z_sw": "[NQ] StepHeight 0.005..0.04 m",
    "Y_ft": "lower: [DS] the 89 mm soles must not touch; upper: [NQ] MaxStepY 0.16 m",
    "Y_ss": "ours: the centre of mass just past the stance ankle (55 mm at 0X's Y_ft)",
    "Y_ds": "ours: below Y_ss's bound (the sway peaks in single support)",
    "K_R": "ours, well inside [DS] HipRoll's range (-0.379..0.790 rad)",
    "K_S": "[DS] ShoulderPitch range: pi/2 + K_S <= 2.0857 rad",
}
# The kind of limit at each edge (lower, upper), as BOX_SOURCES and docs/gait.md give it:
# "NAOqi walk limit" [NQ], "datasheet" [DS], "kinematics" (the leg's reach), "definition" (0: none
# of the motion) or "ours" (no physical limit sets the edge: a search that ends there is stopped
# by our box, not by the robot).
BoundKind = Literal["NAOqi walk limit", "datasheet", "kinematics", "definition", "ours"]
BOUND_KINDS: dict[str, tuple[BoundKind, BoundKind]] = {
    "ss_ratio": ("ours", "ours"),
    "X_tot": ("definition", "NAOqi walk limit"),
    "X_sw0": ("ours", "ours"),
    "X_ds": ("definition", "ours"),
    "Z_st": ("ours", "kinematics"),
    "Z_sw": ("NAOqi walk limit", "NAOqi walk limit"),
    "Y_ft": ("datasheet", "NAOqi walk limit"),
    "Y_ss": ("definition", "ours"),
    "Y_ds": ("definition", "ours"),
    "K_R": ("definition", "ours"),
    "K_S": ("definition", "datasheet"),
}
GAIT_PARAMETERS: tuple[GaitParameter, ...] = (
    GaitParameter("ss_ratio", "1", 0.35, 0.90, 0.60, "single-support share of a step (ss%)"),
    GaitParameter("X_tot", "m", 0.0, 0.08, 0.040, "step length"),
    GaitParameter(
        "X_sw0", "m", -0.10, 0.04, -0.0275, "swing-foot abscissa at single-support start"
    ),
    GaitParameter("X_ds", "m", 0.0, 0.04, 0.005, "share of X_tot covered in double support"),
    GaitParameter("Z_st", "m", 0.160, 0.200, 0.185, "stance ankle depth below the hip joint"),
    GaitParameter("Z_sw", "m", 0.005, 0.040, 0.020, "swing-foot lift"),
    GaitParameter("Y_ft", "m", 0.090, 0.160, 0.110, "lateral distance between the feet"),
    GaitParameter("Y_ss", "m", 0.0, 0.060, 0.030, "peak lateral foot shift in single support"),
    GaitParameter("Y_ds", "m", 0.0, 0.050, 0.020, "lateral foot shift at double-support ends"),
    GaitParameter("K_R", "rad", 0.0, 0.15, 0.050, "trunk-roll amplitude (stance hip roll)"),
    GaitParameter("K_S", "rad", 0.0, 0.5149, 0.150, "shoulder-pitch swing amplitude"),
)  # fmt: skip
PARAMETER_NAMES: tuple[str, ...] = tuple(p.name for p in GAIT_PARAMETERS)
PARAMETERS_BY_NAME: dict[str, GaitParameter] = {p.name: p for p in GAIT_PARAMETERS}
# 0X: hand-tuned from the kinematics (docs/gait.md), the start of every example campaign
DEFAULT_PARAMETERS: dict[str, float] = {p.name: p.default for p in GAIT_PARAMETERS}
# The parameters that each leg (or, K_S, each arm) applies on its own when a set splits them into
# ``<name>_left`` / ``<name>_right`` (docs/gait.md, "Per leg"): a leg's step length, swing start,
# stance depth, lift, lateral placement, the sway towards it as the stance foot, its stance hip's
# roll, its arm's swing. ss_ratio (one timing for both legs) and X_ds (both feet on the floor move
# together) take the mean of a pair.
PER_LEG_PARAMETERS: tuple[str, ...] = (
    "X_tot", "X_sw0", "Z_st", "Z_sw", "Y_ft", "Y_ss", "Y_ds", "K_R", "K_S",
)  # fmt: skip
SIDES = ("left", "right")


class ParameterError(ValueError):
    """A gait parameter that is unknown, not finite or outside its box."""

    def __init__(self, name: str, message: str) -> None:
        super().__init__(f"{name}: {message}")
        self.parameter = name


def resolve_parameters(values: Mapping[str, float]) -> dict[str, float]:
    """The full, checked parameter set: defaults filled in; a ``<name>_left``/``_right`` pair
    gives ``<name>`` its mean and, for a parameter of each leg (``PER_LEG_PARAMETERS``), keeps
    both sides, which ``joint_targets`` applies each to its own leg (docs/gait.md, "Per leg")."""
    pairs: dict[str, dict[str, float]] = {}
    resolved = dict(DEFAULT_PARAMETERS)
    given: set[str] = set()
    for key, raw in values.items():
        base, _, side = key.rpartition("_")
        if side in ("left", "right") and base in PARAMETERS_BY_NAME:
            pairs.setdefault(base, {})[side] = _finite(key, raw)
        elif key in PARAMETERS_BY_NAME:
            resolved[key] = _finite(key, raw)
            given.add(key)
        else:
            raise ParameterError(
                key, f"unknown gait parameter (known: {', '.join(PARAMETER_NAMES)})"
            )
    for base, sides in pairs.items():
        if base in given:
            raise ParameterError(
                base, "give either the parameter or its _left/_right pair, not both"
            )
        if len(sides) != 2:
            raise ParameterError(base, "a _left/_right split needs both sides")
        for side, value in sides.items():
            _check_box(f"{base}_{side}", PARAMETERS_BY_NAME[base], value)
        resolved[base] = 0.5 * (sides["left"] + sides["right"])
        if base in PER_LEG_PARAMETERS:
            resolved[f"{base}_left"], resolved[f"{base}_right"] = sides["left"], sides["right"]
    for parameter in GAIT_PARAMETERS:
        _check_box(parameter.name, parameter, resolved[parameter.name])
    return resolved


def _finite(key: str, raw: float) -> float:
    try:
        value = float(raw)
    except (TypeError, ValueError):
        raise ParameterError(key, f"must be a number, got {raw!r}") from None
    if not math.isfinite(value):
        raise ParameterError(key, f"must be finite, got {value}")
    return value


def _check_box(key: str, parameter: GaitParameter, value: float) -> None:
    if not parameter.lower <= value <= parameter.upper:
        raise ParameterError(
            key,
            f"{value:g} {parameter.unit} is outside its box "
            f"[{parameter.lower:g}, {parameter.upper:g}] {parameter.unit}",
        )


def hip_yaw_pitch_amplitude(omega_rad_per_s: float) -> float:
    """H_YPM for the rate omega, from the gait's geometry (always <= 0).

    A double step must turn the robot by 2 |omega| T_tot. Both legs yaw about their 45-degree axes,
    so with the stance foot fixed a double step turns by sqrt(2) |H_YPM| (docs/gait.md): hence
    H_YPM = -sqrt(2) |omega| T_tot, half of eq. (2), whose figure counts one leg's yaw only.
    """
    return -SQRT2 * abs(omega_rad_per_s) * T_TOT_S


def ramp(time_s: FloatArray) -> FloatArray:
    """Amplitude factor: 0 while standing, a half-cosine rise to 1 over RAMP_S."""
    progress = np.clip((time_s - STAND_S) / RAMP_S, 0.0, 1.0)
    return 0.5 * (1.0 - np.cos(math.pi * progress))


@dataclass(frozen=True)
class StepPhase:
    """Where each time sample is in the step sequence (arrays over the time grid)."""

    step_index: npt.NDArray[np.int64]  # k = 0, 1, ... (negative while standing)
    single_support: npt.NDArray[np.bool_]
    progress: FloatArray  # s in [0, 1] within the current phase
    left_swings: npt.NDArray[np.bool_]  # the foot that swings in step k is the left one


def step_phase(time_s: FloatArray, ss_ratio: float, left_first: bool) -> StepPhase:
    gait_time = np.maximum(time_s - STAND_S, 0.0) / T_TOT_S
    step_index = np.floor(gait_time).astype(np.int64)
    within = gait_time - step_index
    single = within < ss_ratio
    progress = np.where(single, within / ss_ratio, (within - ss_ratio) / (1.0 - ss_ratio))
    even = step_index % 2 == 0
    return StepPhase(step_index, single, progress, even == left_first)


def joint_targets(
    params: Mapping[str, float], v_m_per_s: float, omega_rad_per_s: float, time_s: FloatArray
) -> dict[str, FloatArray]:
    """Joint targets (rad, by joint name) over ``time_s`` for the command (v, omega).

    ``params`` must be resolved (``resolve_parameters``). With v = 0 the gait turns on the spot
    (X_tot = X_ds = 0, X_sw0 = NEUTRAL_X_SW0_M, as in section 5.1).
    """
    p = dict(params)
    if v_m_per_s == 0.0:
        p.update(X_tot=0.0, X_ds=0.0, X_sw0=NEUTRAL_X_SW0_M)
        for name in ("X_tot", "X_sw0"):
            for side_name in SIDES:
                p.pop(f"{name}_{side_name}", None)
    legs = {side_name: leg_parameters(p, side_name) for side_name in SIDES}
    phase = step_phase(time_s, p["ss_ratio"], left_first=omega_rad_per_s >= 0.0)
    amplitude = ramp(time_s)
    sine = np.sin(math.pi * phase.progress)
    rise = 0.5 * (1.0 - np.cos(math.pi * phase.progress))
    single = phase.single_support
    stance_side = np.where(phase.left_swings, -1.0, 1.0)  # +1: left foot is the stance foot

    com_shift = lateral_shift(legs["left"], legs["right"], phase, stance_side, sine)
    hyp = amplitude * hip_yaw_pitch_law(phase, rise, hip_yaw_pitch_amplitude(omega_rad_per_s))
    targets: dict[str, FloatArray] = {}
    for prefix, side in (("L", 1.0), ("R", -1.0)):
        own = legs["left" if side > 0 else "right"]
        swings = phase.left_swings if side > 0 else ~phase.left_swings
        x = foot_x(own, swings, single, phase.progress)
        centre = own["X_sw0"] + 0.5 * (own["X_tot"] + own["X_ds"])
        z = -own["Z_st"] + amplitude * own["Z_sw"] * np.where(single & swings, sine, 0.0)
        y = side * (0.5 * own["Y_ft"] - HIP_OFFSET_Y_M) - amplitude * com_shift
        ankle = np.stack([centre + amplitude * (x - centre), y, z], axis=-1)
        leg = leg_ik(within_reach(ankle))  # a box corner may ask for more than a straight leg
        trunk_roll = np.where(single & ~swings, side * own["K_R"] * sine, 0.0)
        targets[f"{prefix}HipRoll"] = leg.hip_roll + amplitude * trunk_roll
        targets[f"{prefix}HipPitch"] = leg.hip_pitch - hyp / SQRT2
        targets[f"{prefix}KneePitch"] = leg.knee_pitch
        targets[f"{prefix}AnklePitch"] = leg.ankle_pitch
        targets[f"{prefix}AnkleRoll"] = leg.ankle_roll
    targets["LHipYawPitch"] = hyp
    k_s = (legs["left"]["K_S"], legs["right"]["K_S"])
    targets.update(arm_targets(k_s, v_m_per_s, omega_rad_per_s, phase, sine, rise, amplitude))
    zeros = np.zeros_like(time_s)
    targets["HeadYaw"] = zeros
    targets["HeadPitch"] = zeros
    return targets


def leg_parameters(params: Mapping[str, float], side: str) -> dict[str, float]:
    """The set one leg walks: ``params`` with that side's value of each split per-leg parameter."""
    own = {
        name: params[f"{name}_{side}"] for name in PER_LEG_PARAMETERS if f"{name}_{side}" in params
    }
    return {**params, **own}


def lateral_shift(
    left: Mapping[str, float],
    right: Mapping[str, float],
    phase: StepPhase,
    stance_side: FloatArray,
    sine: FloatArray,
) -> FloatArray:
    """The feet's common sideways shift (``com_shift``): towards the stance foot by that foot's
    Y_ds .. Y_ss in single support; in double support a straight line over to the next stance
    foot's Y_ds. Both feet move by it (they are on the floor together)."""
    if left["Y_ss"] == right["Y_ss"] and left["Y_ds"] == right["Y_ds"]:
        y_ss, y_ds = left["Y_ss"], left["Y_ds"]
        return np.where(
            phase.single_support,
            stance_side * (y_ds + (y_ss - y_ds) * sine),
            stance_side * y_ds * (1.0 - 2.0 * phase.progress),
        )
    stance_left = stance_side > 0.0
    ss = np.where(stance_left, left["Y_ss"], right["Y_ss"])
    ds = np.where(stance_left, left["Y_ds"], right["Y_ds"])
    ds_next = np.where(stance_left, right["Y_ds"], left["Y_ds"])
    return np.where(
        phase.single_support,
        stance_side * (ds + (ss - ds) * sine),
        stance_side * (ds * (1.0 - phase.progress) - ds_next * phase.progress),
    )


def foot_x(
    p: Mapping[str, float],
    swings: npt.NDArray[np.bool_],
    single: npt.NDArray[np.bool_],
    progress: FloatArray,
) -> FloatArray:
    """One foot's abscissa: semi-elliptic swing from X_sw0 by X_tot + X_ds, straight stance line."""
    landing = p["X_sw0"] + p["X_tot"] + p["X_ds"]
    swing_x = p["X_sw0"] + (p["X_tot"] + p["X_ds"]) * 0.5 * (1.0 - np.cos(math.pi * progress))
    after_own_swing = landing - p["X_ds"] * progress
    stance_x = landing - p["X_ds"] - (p["X_tot"] - p["X_ds"]) * progress
    after_other_swing = landing - p["X_tot"] - p["X_ds"] * progress
    return np.where(
        swings,
        np.where(single, swing_x, after_own_swing),
        np.where(single, stance_x, after_other_swing),
    )


def hip_yaw_pitch_law(phase: StepPhase, rise: FloatArray, amplitude_rad: float) -> FloatArray:
    """H_YP over a double step: a cosine rise 0 -> H_YPM in the first swing, back in the second."""
    first_step = phase.step_index % 2 == 0
    in_first = np.where(phase.single_support, rise, 1.0)
    in_second = np.where(phase.single_support, 1.0 - rise, 0.0)
    return amplitude_rad * np.where(first_step, in_first, in_second)


def arm_targets(
    k_s: tuple[float, float],
    v_m_per_s: float,
    omega_rad_per_s: float,
    phase: StepPhase,
    sine: FloatArray,
    rise: FloatArray,
    amplitude: FloatArray,
) -> dict[str, FloatArray]:
    """Shoulder pitch: the rectilinear and rotation laws blended by the command, each arm's
    amplitude its own (``k_s``: left, right); elbows locked."""
    turn_weight = (
        abs(omega_rad_per_s)
        * ARM_BLEND_LENGTH_M
        / (abs(v_m_per_s) + abs(omega_rad_per_s) * ARM_BLEND_LENGTH_M)
        if omega_rad_per_s != 0.0
        else 0.0
    )
    left_back = np.where(phase.left_swings, 1.0, -1.0)
    rectilinear_left = np.where(phase.single_support, left_back * sine, 0.0)
    rotation_left = math.copysign(1.0, omega_rad_per_s) * np.where(
        phase.single_support, rise, 1.0 - rise
    )
    law = (1.0 - turn_weight) * rectilinear_left + turn_weight * rotation_left
    left, right = (k * amplitude * law for k in k_s)
    zeros = np.zeros_like(sine)
    return {
        "LShoulderPitch": SHOULDER_PITCH_DOWN_RAD + left,
        "RShoulderPitch": SHOULDER_PITCH_DOWN_RAD - right,
        "LShoulderRoll": zeros + 0.1,
        "RShoulderRoll": zeros - 0.1,
        "LElbowYaw": zeros - math.pi / 2,
        "RElbowYaw": zeros + math.pi / 2,
        "LElbowRoll": zeros - 0.0349,
        "RElbowRoll": zeros + 0.0349,
    }
