"""A trial's metrics as stored and returned: a simulated walk's, or an operator's score."""

from __future__ import annotations

from datetime import datetime

from pydantic import BaseModel, ConfigDict, Field

from sim_worker.simulation.metrics import TrialMetrics


class SimTrialMetrics(TrialMetrics):
    """What a worker measured: sim_worker's TrialMetrics (a walk stored before
    ``mean_path_error_m`` was measured has it null)."""

    model_config = ConfigDict(json_schema_serialization_defaults_required=True)

    mean_path_error_m: float | None = Field(  # type: ignore[assignment]
        default=None, description="null in walks stored before it was measured"
    )


class RealTrialMetrics(BaseModel):
    """A real-robot trial's applied score: the operator's raw entry, who made it and when."""

    distance_m: float
    stability: float
    fell: bool
    fitness: float
    operator: str = Field(description="the username of who entered it")
    note: str
    scored_at: datetime
    score_id: int


TrialMetricsOut = SimTrialMetrics | RealTrialMetrics
