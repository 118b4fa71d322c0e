"""Operator scoring of real-robot trials: entries, the trials as the operator sees them, answers."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, Strict

from backend.db.enums import CampaignStatus, TrialStatus
from backend.schemas.campaigns import RobotOut
from backend.schemas.common import OrmModel, Text
from backend.schemas.spec import RealScoring
from sim_worker.simulation.tasks import Task

# A JSON number only: "1.5" (a string) or true are refused, NaN and infinities too.
Number = Annotated[float, Strict(), Field(allow_inf_nan=False)]
IdempotencyKey = Annotated[
    str,
    Field(
        min_length=8,
        max_length=64,
        pattern=r"^[A-Za-z0-9_-]+$",
        description="one per entry the operator means (a UUID); a retry with the same key "
        "scores once",
    ),
]


class ScoreIn(BaseModel):
    """What the operator measured and judged (also the body of a correction)."""

    model_config = ConfigDict(extra="forbid")

    idempotency_key: IdempotencyKey
    distance_m: Number = Field(ge=0, description="distance walked, metres")
    stability: Number = Field(description="on the campaign's scale (real.stability_min..max)")
    fell: Annotated[bool, Strict()] = False
    note: Text = Field(default="", max_length=2000)


class InvalidIn(BaseModel):
    """The run did not measure the policy (battery died, robot bumped): it is run again."""

    model_config = ConfigDict(extra="forbid")

    idempotency_key: IdempotencyKey
    reason: Text = Field(min_length=1, max_length=2000)


class ScoreOut(OrmModel):
    """One entry of a trial's audit trail; ``applied``: told to the engine."""

    id: int
    trial_id: int
    operator_id: int
    operator: str = Field(description="the username of who entered it")
    distance_m: float | None
    stability: float | None
    fell: bool
    invalid: bool
    note: str
    fitness: float | None
    applied: bool
    superseded_by_id: int | None
    created_at: datetime


class OperatorTrialOut(BaseModel):
    """A real-robot trial as the operator's form shows it."""

    id: int
    campaign_id: int
    campaign_name: str
    robot_id: int
    robot_name: str
    run_key: int
    iteration: int
    n_iter: int
    policy_index: int
    position: int = Field(description="1-based place of this policy in its iteration")
    n_policies: int
    proposal: int = Field(description="0, then 1, 2... for runs repeated after an invalid one")
    status: TrialStatus
    parameters: dict[str, float]
    task: Task
    task_text: str
    scoring: RealScoring
    fitness: float | None
    waiting_since: datetime
    stale: bool
    correction_rewrites_history: bool = Field(
        description="true while the iteration is open: a correction replaces the score; "
        "false once it advanced: a correction is recorded only"
    )
    scores: list[ScoreOut]


Effect = Literal["scored", "invalidated", "corrected", "recorded_only", "replayed"]


class SubmissionOut(BaseModel):
    effect: Effect = Field(description="replayed: the same idempotency key again, nothing changed")
    message: str
    iteration_closed: bool
    trial: OperatorTrialOut
    next_trial_id: int | None


class RobotCampaignOut(BaseModel):
    """One of a robot's campaigns, as the operator page says why nothing waits."""

    id: int
    name: str
    status: CampaignStatus
    status_reason: str | None
    iteration: int
    n_iter: int


class LoadedSet(BaseModel):
    """The parameter set of a robot's latest run: what it has loaded before its next trial."""

    trial_id: int
    campaign_id: int
    parameters: dict[str, float]


class RobotQueueOut(BaseModel):
    """A robot and its operator queue."""

    robot: RobotOut
    waiting: int = Field(description="trials awaiting an operator")
    next_trial: OperatorTrialOut | None
    campaigns: list[RobotCampaignOut] = Field(
        description="the robot's latest campaigns, newest first"
    )
    last_trial: OperatorTrialOut | None = Field(
        description="the trial that took the robot's latest score (to correct it)"
    )
    on_robot: LoadedSet | None = Field(
        description="the set of the robot's latest run, scored or invalid: the next trial's "
        "changes are marked against it"
    )


class ParameterFile(BaseModel):
    """The parameter set as a robot-side script loads it (GET .../parameters.json)."""

    format: Literal["stridelab.parameters/1"] = "stridelab.parameters/1"
    trial_id: int
    campaign_id: int
    robot: str
    task: Task
    parameters: dict[str, float] = Field(
        description="every gait parameter; <name>_left/_right where the campaign split one"
    )
