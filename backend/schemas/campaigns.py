"""Campaigns, runs, iterations, trials and workers, as the API returns them."""

from __future__ import annotations

from datetime import datetime
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, computed_field

from backend.db.enums import (
    AttemptOutcome,
    CampaignStatus,
    IterationStatus,
    RecordingKind,
    RobotKind,
    TrialPurpose,
    TrialStatus,
)
from backend.engine import IterationReport
from backend.schemas.common import Line, OrmModel, Text
from backend.schemas.metrics import TrialMetricsOut
from backend.schemas.spec import CampaignSpec
from sim_worker.metrics import FitnessName


class CampaignOut(OrmModel):
    id: int
    name: str
    status: CampaignStatus
    status_reason: str | None
    algorithm: Literal["pg", "pgpr"]
    robot_kind: RobotKind
    robot_id: int | None
    seed: int
    spec: CampaignSpec = Field(
        description="as created; fields added since are at their defaults in older campaigns"
    )
    owner_id: int
    study_id: int | None = None
    experiments: int = Field(description="trials counted so far")
    iteration: int = Field(description="iterations closed (deepest run)")
    n_iter: int
    best_fitness: float | None = Field(description="the best single walk (a lucky one)")
    best_x_fitness: float | None = Field(
        default=None, description="the best re-walked X^i: mean F over its re-walks"
    )
    best_x_values: dict[str, float] | None = None
    best_x_run: int | None = None
    best_x_iteration: int | None = Field(default=None, description="i of that X^i (0: the start)")
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None

    @computed_field(description="walks of each X^i on held-out seeds: the spec's, or the default")
    def rewalks(self) -> int:
        return self.spec.rewalk_count

    @computed_field(description="the fitness that scores the campaign's walks (spec.weights)")
    def fitness_name(self) -> FitnessName:
        return self.spec.weights.fitness

    @computed_field(
        description="learned parameters of best_x_values that ended on an edge of their box"
    )
    def best_x_on_bound(self) -> dict[str, Literal["lower", "upper"]]:
        return self.spec.on_bound(self.best_x_values or {})


class CampaignAction(BaseModel):
    model_config = ConfigDict(extra="forbid")
    action: Literal["start", "pause", "resume", "cancel"]


class RunOut(OrmModel):
    id: int
    run_key: int = Field(description="the engine's run id")
    parent_key: int | None
    name: str
    forked_at_iteration: int | None
    frozen: dict[str, float]
    iteration: int
    finished: bool
    best_fitness: float | None
    best_values: dict[str, float] | None
    x0_fitness: float | None = Field(default=None, description="the run's X^0 re-walked: mean F")
    x0_fitness_sd: float | None = None


class IterationOut(OrmModel):
    id: int
    run_key: int
    iteration: int
    status: IterationStatus
    n_policies: int
    mean_fitness: float | None
    best_fitness: float | None
    experiments: int | None = Field(description="cumulative, at close")
    report: IterationReport | None = Field(description="the engine's report, once closed")
    opened_at: datetime
    closed_at: datetime | None
    x_fitness: float | None = Field(
        default=None, description="X^i (after this iteration) re-walked: mean F over the re-walks"
    )
    x_fitness_sd: float | None = Field(default=None, description="their spread (population sd)")


class TrialOut(OrmModel):
    id: int
    campaign_id: int
    run_key: int
    iteration: int
    policy_index: int
    proposal: int
    status: TrialStatus
    values: dict[str, float]
    perturbation: dict[str, int]
    seed: int
    attempts: int
    failures: int
    worker_id: int | None
    lease_expires_at: datetime | None
    metrics: TrialMetricsOut | None = Field(
        description="a simulated walk's, or a real trial's applied score"
    )
    fitness: float | None
    error: str | None
    counted: bool
    purpose: TrialPurpose = Field(
        default=TrialPurpose.policy,
        description="policy: told to the engine; rewalk: X^i itself, apart",
    )
    created_at: datetime
    finished_at: datetime | None


class TrialPointOut(BaseModel):
    """A policy trial as the learning curve's scatter draws it: a few fields, not the whole row."""

    id: int
    run_key: int
    iteration: int
    policy_index: int
    fitness: float | None = Field(description="null until its result is in")
    fell: bool = Field(description="its metrics say it fell (false before a result)")


class WorkerOut(OrmModel):
    id: int
    name: str
    hostname: str
    user_id: int
    trials_done: int
    created_at: datetime
    last_seen_at: datetime


class RobotIn(BaseModel):
    model_config = ConfigDict(extra="forbid")
    name: Line = Field(min_length=1, max_length=64)
    notes: Text = Field(default="", max_length=4000)


class RobotOut(OrmModel):
    id: int
    name: str
    notes: str
    created_at: datetime
    retired_at: datetime | None = Field(description="a retired robot takes no new campaign")


class AttemptOut(OrmModel):
    attempt: int
    worker_id: int | None
    outcome: AttemptOutcome
    error: str | None
    started_at: datetime
    ended_at: datetime | None


class TrialPathOut(BaseModel):
    """A walk seen from above (metres, the world's x and y): what the 2D plot draws."""

    trial_id: int
    kind: RecordingKind = Field(description="a simulated walk, or the commanded gait replayed")
    com_xy_m: list[tuple[float, float]] = Field(description="the centre of mass, frame by frame")
    intended_path_xy_m: list[tuple[float, float]] = Field(description="the task's path")
    e_m: float | None = Field(description="the trial's final distance from the path (metrics)")
