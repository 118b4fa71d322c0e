"""Campaigns, runs, iterations, trials and workers, as the API returns them."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, StrictBool, computed_field, field_validator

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
from backend.schemas.common import Id, Line, OrmModel, Text
from backend.schemas.metrics import TrialMetricsOut
from backend.schemas.robots import TwinIn
from backend.schemas.spec import CampaignSpec
from sim_worker.simulation.metrics import FitnessName
from sim_worker.simulation.tasks import Task


class CampaignOut(OrmModel):
    id: int
    name: str
    status: CampaignStatus
    status_reason: str | None
    algorithm: Literal["pg", "pgpr"]
    robot_kind: RobotKind
    robot_id: int | None
    robot_twin: bool = Field(
        default=False,
        description="the robot is a simulated twin: the operator's entries score simulated walks",
    )
    seed: int
    spec: CampaignSpec = Field(
        description="as created; fields added since are at their defaults in older campaigns"
    )
    owner_id: int
    study_id: int | None = None
    experiments: int = Field(description="trials counted so far")
    iteration: int = Field(description="iterations closed (deepest run)")
    n_iter: int
    best_fitness: float | None = Field(
        default=None,
        validation_alias="best_x_fitness",
        description="the best set: the best re-walked X^i, its mean F over its re-walks "
        "(null without re-walks: see GET /outcome)",
    )
    best_values: dict[str, float] | None = Field(
        default=None, validation_alias="best_x_values", description="the best set's values"
    )
    best_run: int | None = Field(
        default=None, validation_alias="best_x_run", description="the run of the best set"
    )
    best_iteration: int | None = Field(
        default=None, validation_alias="best_x_iteration", description="i of its X^i (0: start)"
    )
    best_walk_fitness: float | None = Field(
        description="the best single walk: a perturbed policy that walked well once, not re-walked"
    )
    created_at: datetime
    started_at: datetime | None
    finished_at: datetime | None
    parent_id: int | None = Field(
        default=None, description="the campaign this one was branched or handed off from"
    )
    notes: str = ""
    tags: list[str] = Field(default_factory=list)
    archived_at: datetime | None = Field(default=None, description="archived: hidden, kept")

    @computed_field(description="walks of each X^i on held-out seeds: the spec's, or the default")
    def rewalks(self) -> int:
        return self.spec.rewalk_count

    @computed_field(description="the fitness that scores the campaign's walks (spec.weights)")
    def fitness_name(self) -> FitnessName:
        return self.spec.weights.fitness

    @computed_field(
        description="learned parameters of best_values that ended on an edge of their box"
    )
    def best_on_bound(self) -> dict[str, Literal["lower", "upper"]]:
        return self.spec.on_bound(self.best_values or {})


Tag = Annotated[Line, Field(min_length=1, max_length=40)]


class CampaignPatch(BaseModel):
    """Housekeeping: rename, notes, tags, archive (hidden from the lists, kept), the study.
    A field left out is unchanged; ``study_id: null`` takes the campaign out of its study."""

    model_config = ConfigDict(extra="forbid")
    name: Line | None = Field(default=None, min_length=1, max_length=200)
    notes: Text | None = Field(default=None, max_length=10_000)
    tags: list[Tag] | None = Field(default=None, max_length=20)
    archived: StrictBool | None = None
    study_id: Id | None = None


class LineageLink(BaseModel):
    id: int
    name: str
    kind: Literal["branch", "handoff"] = Field(
        description="handoff: a real campaign made from a simulated one; branch: any other"
    )


class LineageOut(BaseModel):
    """Where a campaign comes from and what was made from it (branches, hand-offs)."""

    parent: LineageLink | None
    children: list[LineageLink]


class CampaignAction(BaseModel):
    model_config = ConfigDict(extra="forbid")
    action: Literal["start", "pause", "resume", "cancel"]


class BestSetOut(BaseModel):
    """A best set, and how it is known (backend/services/outcome.py): ``best_rewalked``, the
    X^i whose re-walks scored the best mean F; ``final``, without re-walks, the run's last X^i."""

    model_config = ConfigDict(json_schema_serialization_defaults_required=True)
    rule: Literal["best_rewalked", "final"]
    run_key: int
    run_name: str
    iteration: int = Field(description="i of X^i (0: the start X^0)")
    fitness: float | None = Field(description="best_rewalked: the mean F of X^i's re-walks")
    fitness_sd: float | None = Field(description="their spread (population sd)")
    policies_mean_fitness: float | None = Field(
        description="the mean F of iteration i's policies (what final ranks runs by)"
    )
    parameters: dict[str, float] = Field(description="X^i: every parameter's value")


class OutcomeOut(BestSetOut):
    """A campaign's outcome: the parameter set to put on the robot (GET .../outcome.json is the
    same as a file; its ``parameters`` are what a robot-side script loads)."""

    format: Literal["stridelab.outcome/1"] = "stridelab.outcome/1"
    campaign_id: int
    campaign_name: str
    finished: bool = Field(description="the campaign finished: its outcome, not one so far")
    robot: str | None = Field(description="a real campaign's robot")
    task: Task


class RunOut(OrmModel):
    id: int
    run_key: int = Field(description="the engine's run id")
    parent_key: int | None
    name: str
    forked_at_iteration: int | None
    frozen: dict[str, float]
    iteration: int
    finished: bool
    best_walk_fitness: float | None = Field(description="the run's best single walk")
    best_walk_values: dict[str, float] | None = Field(description="its values (the engine's X*)")
    x0_fitness: float | None = Field(default=None, description="the run's X^0 re-walked: mean F")
    x0_fitness_sd: float | None = None
    best: BestSetOut | None = Field(
        default=None,
        description="the run's best set: its best re-walked X^i (or, without re-walks, its "
        "final X^i); what a hand-off from this run starts from",
    )


class IterationOut(OrmModel):
    id: int
    run_key: int
    iteration: int
    status: IterationStatus
    n_policies: int
    mean_fitness: float | None
    best_walk_fitness: float | None = Field(description="the run's best single walk so far")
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
    twin: TwinIn | None = Field(
        default=None,
        description="register a simulated twin (its campaigns stay real-robot campaigns, "
        "scored by an operator); null: a real robot",
    )


class RobotOut(OrmModel):
    id: int
    name: str
    notes: str
    created_at: datetime
    retired_at: datetime | None = Field(description="a retired robot takes no new campaign")
    twin: bool = Field(
        description="a simulated twin: its trials' results are simulated "
        "(the profile: GET /api/robots/{id}/twin, operators only)"
    )

    @field_validator("twin", mode="before")
    @classmethod
    def _is_twin(cls, value: object) -> bool:
        return value is not None and value is not False  # the row holds the profile or None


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


class SizeOut(BaseModel):
    """How many trials a spec makes and about how long they take on the workers connected
    (the rule: backend/services/estimate.py, docs/server.md)."""

    policies: int = Field(description="policy trials: N_iter x Lambda k (PGPR: at most)")
    rewalks: int = Field(description="re-walks: (N_iter + 1) x R")
    trials: int
    exact: bool = Field(description="PG: exact; PGPR and splits: policies is an upper bound")
    seconds_per_trial: float | None = Field(
        description="the lab's recent wall seconds per simulated second x the walk's duration"
    )
    workers: int = Field(description="workers seen within the last lease")
    parallel: int = Field(description="trials walked at once: min(workers, p + R)")
    estimated_s: float | None = Field(description="trials x seconds_per_trial / parallel")
    repeats: list[int] = Field(
        description="campaigns of the same set-up and seed: the same walks again (warned)"
    )


class EtaOut(BaseModel):
    """When a running simulated campaign should finish, from its own measured trials."""

    campaign_id: int
    remaining_trials: int
    seconds_per_trial: float | None = Field(description="its last succeeded attempts' mean")
    workers: int
    parallel: int
    eta_s: float | None = Field(description="null: not running, nothing measured, or no worker")
    finishes_at: datetime | None
