"""The paper's trial metrics (section 5.2) for circle, line and turn tasks; see docs/fitness.md."""

from __future__ import annotations

import math
from typing import Annotated, Literal

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, StrictFloat

from sim_worker.simulation.tasks import Task

FloatArray = npt.NDArray[np.float64]

TURN_REFERENCE_RADIUS_M = 1.0  # a turn is scored as an arc of this radius (docs/fitness.md)


MAX_WEIGHT = 1e6  # large enough for any sane scale, small enough to keep F finite
Weight = Annotated[StrictFloat, Field(ge=0, le=MAX_WEIGHT, allow_inf_nan=False)]


# "paper": eq. (6), the reproduction's. "robot-safe": eq. (6) for a walk that does not fall, less
# what it costs the drives and the feet; a fall scores 0 (docs/fitness.md).
FitnessName = Literal["paper", "robot-safe"]


class FitnessWeights(BaseModel):
    """Eq. (6): F = lambda_L L + lambda_P P (lambda_L per second, since L is in seconds), and which
    fitness scores with them."""

    model_config = ConfigDict(
        frozen=True, extra="forbid", json_schema_serialization_defaults_required=True
    )

    lambda_L: Weight = 0.1
    lambda_P: Weight = 1.0
    fitness: FitnessName = Field(
        default="paper", description="paper: eq. (6); robot-safe: a fall fails, drives cost"
    )


DEFAULT_WEIGHTS = FitnessWeights()

# robot-safe's costs, fixed before any run (docs/fitness.md): F loses COST_PER_SHARE_AT_LIMIT per
# unit share of the walk with some leg servo at its torque limit, COST_PER_RMS_OVER_RATING per unit
# of each leg joint's RMS torque over its continuous rating (summed over the joints above it), and
# up to COST_OF_NO_CLEARANCE as the median swing clearance falls from CLEARANCE_FLOOR_M to 0.
COST_PER_SHARE_AT_LIMIT = 10.0
COST_PER_RMS_OVER_RATING = 5.0
COST_OF_NO_CLEARANCE = 2.0
CLEARANCE_FLOOR_M = 0.010  # half the NAO walk's default StepHeight (0.02 m, NAOqi)


def drive_cost(
    share_at_limit: float, rms_over_rating: list[float], median_clearance_m: float
) -> float:
    """robot-safe's cost of a walk (>= 0)."""
    over = sum(max(0.0, r - 1.0) for r in rms_over_rating)
    shortfall = max(0.0, 1.0 - median_clearance_m / CLEARANCE_FLOOR_M)
    return (
        COST_PER_SHARE_AT_LIMIT * share_at_limit
        + COST_PER_RMS_OVER_RATING * over
        + COST_OF_NO_CLEARANCE * min(shortfall, 1.0)
    )


class TrialMetrics(BaseModel):
    """One trial's outcome; ``model_dump()`` gives the ``stridelab trial --json`` keys."""

    fell: bool
    fall_time_s: float | None
    d_re_m: float
    e_m: float  # final distance from the intended path (the paper's e)
    mean_path_error_m: float  # mean distance from the intended path over the walk
    L: float
    P: float
    fitness: float
    turned_rad: float
    sim_time_s: float
    wall_time_s: float
    fitness_name: FitnessName = "paper"  # which fitness scored (walks stored before: the paper's)
    drive_cost: float | None = None  # robot-safe's cost (null for the paper's fitness)


def path_tangent_and_distance(task: Task, xy_m: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per point: the unit tangent of the intended path at its nearest path point, in the direction
    the task walks, and the distance to the path (m). A line runs along +x; a circle about (0, R).
    """
    if task.kind == "line":
        tangent = np.broadcast_to(np.array([1.0, 0.0]), xy_m.shape)
        return tangent, np.abs(xy_m[:, 1])
    radius = task.radius
    relative = xy_m - np.array([0.0, radius])
    distance_to_centre = np.maximum(np.hypot(relative[:, 0], relative[:, 1]), 1e-12)
    outward = relative / distance_to_centre[:, None]
    tangent = math.copysign(1.0, radius) * np.stack([-outward[:, 1], outward[:, 0]], axis=-1)
    return tangent, np.abs(distance_to_centre - abs(radius))


def path_progress(
    task: Task, com_xy_m: FloatArray, turned_rad: float
) -> tuple[float, float, float, float]:
    """(d_re, e, mean path error, P's length scale) of a walk; see docs/fitness.md.

    d_re sums each displacement's component along the intended path's tangent at the nearest path
    point: the signed length walked along the path, never more than the length walked.
    """
    if task.kind == "turn":
        d_re = math.copysign(1.0, task.omega) * turned_rad * TURN_REFERENCE_RADIUS_M
        off = np.hypot(*(com_xy_m - com_xy_m[0]).T)
        return d_re, float(off[-1]), float(off.mean()), TURN_REFERENCE_RADIUS_M
    midpoints = 0.5 * (com_xy_m[1:] + com_xy_m[:-1])
    tangent, _ = path_tangent_and_distance(task, midpoints)
    d_re = float(np.sum(np.diff(com_xy_m, axis=0) * tangent))
    _, distance = path_tangent_and_distance(task, com_xy_m)
    scale = task.speed * task.duration_s if task.kind == "line" else abs(task.radius)
    return d_re, float(distance[-1]), float(distance.mean()), scale


def score(
    task: Task,
    *,
    com_xy_m: FloatArray,
    turned_rad: float,
    fall_time_s: float | None,
    weights: FitnessWeights,
    wall_time_s: float,
    cost: float | None = None,
) -> TrialMetrics:
    """Metrics at the end of the walk or at the fall. The paper's fitness credits a fall P pro
    rata of the time walked; robot-safe (``cost`` given) scores a fall 0 and a walk F - cost."""
    d_re, e, mean_error, scale = path_progress(task, com_xy_m, turned_rad)
    nominal_speed = task.speed if task.kind != "turn" else abs(task.omega) * TURN_REFERENCE_RADIUS_M
    walked_s = task.duration_s if fall_time_s is None else fall_time_s
    length = d_re / nominal_speed
    precision = 1.0 - e / scale
    credited = precision * walked_s / task.duration_s
    fitness = weights.lambda_L * length + weights.lambda_P * credited
    if weights.fitness == "robot-safe":
        if cost is None:
            raise ValueError("robot-safe needs the walk's drive cost")
        fitness = 0.0 if fall_time_s is not None else fitness - cost
    return TrialMetrics(
        fell=fall_time_s is not None,
        fall_time_s=fall_time_s,
        d_re_m=d_re,
        e_m=e,
        mean_path_error_m=mean_error,
        L=length,
        P=precision,
        fitness=fitness,
        turned_rad=turned_rad,
        sim_time_s=walked_s,
        wall_time_s=wall_time_s,
        fitness_name=weights.fitness,
        drive_cost=cost if weights.fitness == "robot-safe" else None,
    )
