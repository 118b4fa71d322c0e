"""The paper's trial metrics (section 5.2) for circle, line and turn tasks; see docs/fitness.md."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel

from sim_worker.tasks import Task

FloatArray = npt.NDArray[np.float64]

TURN_REFERENCE_RADIUS_M = 1.0  # a turn is scored as an arc of this radius (docs/fitness.md)


@dataclass(frozen=True)
class FitnessWeights:
    """F = lambda_L L + lambda_P P; lambda_L per second, since L is in seconds."""

    lambda_L: float = 0.1
    lambda_P: float = 1.0


DEFAULT_WEIGHTS = FitnessWeights()


class TrialMetrics(BaseModel):
    """One trial's outcome; ``model_dump()`` gives the ``stridelab trial --json`` keys."""

    fell: bool
    fall_time_s: float | None
    d_re_m: float
    e_m: float
    L: float
    P: float
    fitness: float
    turned_rad: float
    sim_time_s: float
    wall_time_s: float


def path_progress(
    task: Task, com_xy_m: FloatArray, turned_rad: float
) -> tuple[float, float, float]:
    """(d_re, e, precision scale): signed distance along the path, end error, P's length scale."""
    final = com_xy_m[-1]
    if task.kind == "turn":
        d_re = math.copysign(1.0, task.omega) * turned_rad * TURN_REFERENCE_RADIUS_M
        return d_re, float(np.hypot(*(final - com_xy_m[0]))), TURN_REFERENCE_RADIUS_M
    if task.kind == "line":
        nominal_length = task.speed * task.duration_s
        return float(final[0]), abs(float(final[1])), nominal_length
    radius = task.radius
    relative = com_xy_m - np.array([0.0, radius])
    angle = np.unwrap(np.arctan2(relative[:, 1], relative[:, 0]))
    d_re = float(radius * (angle[-1] - angle[0]))
    e = abs(float(np.hypot(*relative[-1])) - abs(radius))
    return d_re, e, abs(radius)


def score(
    task: Task,
    *,
    com_xy_m: FloatArray,
    turned_rad: float,
    fall_time_s: float | None,
    weights: FitnessWeights,
    wall_time_s: float,
) -> TrialMetrics:
    """Metrics at the end of the walk or at the fall (which earns P pro rata of the time walked)."""
    d_re, e, scale = path_progress(task, com_xy_m, turned_rad)
    nominal_speed = task.speed if task.kind != "turn" else abs(task.omega) * TURN_REFERENCE_RADIUS_M
    walked_s = task.duration_s if fall_time_s is None else fall_time_s
    length = d_re / nominal_speed
    precision = 1.0 - e / scale
    credited = precision * walked_s / task.duration_s
    return TrialMetrics(
        fell=fall_time_s is not None,
        fall_time_s=fall_time_s,
        d_re_m=d_re,
        e_m=e,
        L=length,
        P=precision,
        fitness=weights.lambda_L * length + weights.lambda_P * credited,
        turned_rad=turned_rad,
        sim_time_s=walked_s,
        wall_time_s=wall_time_s,
    )
