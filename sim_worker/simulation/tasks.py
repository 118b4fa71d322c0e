"""Trial tasks: walk a circle, walk a straight line, or turn on the spot; and their noise level."""

from __future__ import annotations

import math
from typing import Literal, Self

import numpy as np
import numpy.typing as npt
from pydantic import BaseModel, ConfigDict, Field, StrictFloat, model_validator

from sim_worker.simulation.gait import MAX_STEP_TURN_RAD, PARAMETERS_BY_NAME, T_TOT_S

FloatArray = npt.NDArray[np.float64]

DEFAULT_SPEED_M_PER_S = 0.15
DEFAULT_RADIUS_M = 1.0
DEFAULT_OMEGA_RAD_PER_S = 0.3
MAX_SPEED_M_PER_S = 0.5
MAX_OMEGA_RAD_PER_S = 1.5
PATH_POINTS_PER_S = 10
# The tightest circle the gait can walk: the longest step of X_tot's box turning the most a step may
# turn (MAX_STEP_TURN_RAD, docs/gait.md).
MIN_RADIUS_M = round(PARAMETERS_BY_NAME["X_tot"].upper / MAX_STEP_TURN_RAD, 3)

NoiseLevel = Literal["none", "sim", "real"]


class Task(BaseModel):
    """What one trial asks of the robot; the robot starts at the origin facing +x."""

    model_config = ConfigDict(
        frozen=True, extra="forbid", json_schema_serialization_defaults_required=True
    )

    kind: Literal["circle", "line", "turn"]
    duration_s: StrictFloat = Field(default=20.0, gt=0.0, le=120.0)
    speed_m_per_s: StrictFloat | None = None  # circle, line: nominal forward speed v
    radius_m: StrictFloat | None = None  # circle: signed, + turns counter-clockwise
    omega_rad_per_s: StrictFloat | None = None  # turn: signed yaw rate, + counter-clockwise
    # circle, line: the gait is commanded for this radius instead of the scored one (to study
    # mis-tracking); the metrics still score the task's own path
    command_radius_m: StrictFloat | None = None
    noise: NoiseLevel = (
        "sim"  # trial-to-trial variation (sim_worker/simulation/noise.py, docs/fitness.md)
    )

    @model_validator(mode="after")
    def _check_kind_fields(self) -> Self:
        allowed = {
            "circle": {"speed_m_per_s", "radius_m", "command_radius_m"},
            "line": {"speed_m_per_s", "command_radius_m"},
            "turn": {"omega_rad_per_s"},
        }[self.kind]
        for name in ("speed_m_per_s", "radius_m", "omega_rad_per_s", "command_radius_m"):
            if getattr(self, name) is not None and name not in allowed:
                raise ValueError(f"{name}: not used by a {self.kind} task (leave it out)")
        if self.speed_m_per_s is not None and not 0.0 < self.speed_m_per_s <= MAX_SPEED_M_PER_S:
            raise ValueError(f"speed_m_per_s: must be in ]0, {MAX_SPEED_M_PER_S}] m/s")
        for name in ("radius_m", "command_radius_m"):
            value = getattr(self, name)
            if value is not None and not (math.isfinite(value) and abs(value) >= MIN_RADIUS_M):
                raise ValueError(
                    f"{name}: |radius| must be at least {MIN_RADIUS_M} m, the tightest circle the "
                    f"gait can follow (a {PARAMETERS_BY_NAME['X_tot'].upper:g} m step turning "
                    f"{MAX_STEP_TURN_RAD:g} rad)"
                )
        if self.omega_rad_per_s is not None and not (
            0.0 < abs(self.omega_rad_per_s) <= MAX_OMEGA_RAD_PER_S
        ):
            raise ValueError(f"omega_rad_per_s: must be non-zero, |omega| <= {MAX_OMEGA_RAD_PER_S}")
        return self

    @property
    def speed(self) -> float:
        """Nominal forward speed v (m/s); 0 for turning on the spot."""
        if self.kind == "turn":
            return 0.0
        return self.speed_m_per_s if self.speed_m_per_s is not None else DEFAULT_SPEED_M_PER_S

    @property
    def radius(self) -> float:
        """Signed circle radius (m); infinite for a line, 0 for a turn."""
        if self.kind == "line":
            return math.inf
        if self.kind == "turn":
            return 0.0
        return self.radius_m if self.radius_m is not None else DEFAULT_RADIUS_M

    @property
    def omega(self) -> float:
        """Nominal yaw rate (rad/s): v / R on a circle."""
        if self.kind == "turn":
            return (
                self.omega_rad_per_s
                if self.omega_rad_per_s is not None
                else DEFAULT_OMEGA_RAD_PER_S
            )
        if self.kind == "line":
            return 0.0
        return self.speed / self.radius

    def gait_command(self, x_tot_m: float) -> tuple[float, float]:
        """The (v, omega) handed to the gait: on the spot the task's rate; walking, the executed
        speed X_tot / T_tot (eq. 1) and the rate that bends it to the commanded radius.
        """
        if self.kind == "turn":
            return 0.0, self.omega
        executed_speed = x_tot_m / T_TOT_S
        radius = self.command_radius_m if self.command_radius_m is not None else self.radius
        return executed_speed, executed_speed / radius

    def intended_pose(self, time_s: FloatArray) -> FloatArray:
        """Intended (x, y, heading), shape (n, 3), at the nominal command from the origin."""
        heading = self.omega * time_s
        if self.kind == "turn":
            zeros = np.zeros_like(time_s)
            return np.stack([zeros, zeros, heading], axis=-1)
        if self.kind == "line":
            return np.stack([self.speed * time_s, np.zeros_like(time_s), heading], axis=-1)
        r = self.radius
        return np.stack([r * np.sin(heading), r * (1.0 - np.cos(heading)), heading], axis=-1)

    def intended_path_xy(self) -> FloatArray:
        """The intended path polyline (m), shape (n, 2); a turn is its single point."""
        n = max(2, int(self.duration_s * PATH_POINTS_PER_S) + 1)
        return self.intended_pose(np.linspace(0.0, self.duration_s, n))[:, :2]
