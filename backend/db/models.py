"""The ORM models: users and tokens, robots, campaigns and their runs, iterations and trials."""

from __future__ import annotations

from datetime import datetime
from typing import Any

from sqlalchemy import (
    JSON,
    BigInteger,
    Boolean,
    Float,
    ForeignKey,
    Index,
    Integer,
    LargeBinary,
    MetaData,
    String,
    Text,
    UniqueConstraint,
    text,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, relationship

from backend.db.enums import (
    AttemptOutcome,
    CampaignStatus,
    IterationStatus,
    RecordingKind,
    RobotKind,
    Role,
    TokenKind,
    TrialPurpose,
    TrialStatus,
)
from backend.db.types import BigKey, UTCDateTime, checked_enum, utcnow

NAMING = {
    "ix": "ix_%(column_0_label)s",
    "uq": "uq_%(table_name)s_%(column_0_name)s",
    "ck": "ck_%(table_name)s_%(constraint_name)s",
    "fk": "fk_%(table_name)s_%(column_0_name)s_%(referred_table_name)s",
    "pk": "pk_%(table_name)s",
}

JsonDict = dict[str, Any]


class Base(DeclarativeBase):
    metadata = MetaData(naming_convention=NAMING)
    type_annotation_map = {datetime: UTCDateTime(), JsonDict: JSON()}  # noqa: RUF012


class User(Base):
    __tablename__ = "users"
    id: Mapped[int] = mapped_column(primary_key=True)
    username: Mapped[str] = mapped_column(String(64), unique=True)
    password_hash: Mapped[str | None] = mapped_column(String(255))  # None: token-only (workers)
    role: Mapped[Role] = mapped_column(checked_enum(Role, 16))
    active: Mapped[bool] = mapped_column(Boolean, default=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class ApiToken(Base):
    """A bearer token; only its SHA-256 is stored. The role is its user's."""

    __tablename__ = "api_tokens"
    id: Mapped[int] = mapped_column(primary_key=True)
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id", ondelete="CASCADE"), index=True)
    name: Mapped[str] = mapped_column(String(64))
    kind: Mapped[TokenKind] = mapped_column(checked_enum(TokenKind, 16))
    token_sha256: Mapped[str] = mapped_column(String(64), unique=True)
    prefix: Mapped[str] = mapped_column(String(12))  # shown in listings to tell tokens apart
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    expires_at: Mapped[datetime | None]
    revoked_at: Mapped[datetime | None]
    # A playback link's token is good for this one file only ("trial:7", "compare:3,7").
    scope: Mapped[str | None] = mapped_column(String(128))


class Robot(Base):
    """A real robot (issue 5); real-robot campaigns name one."""

    __tablename__ = "robots"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(64), unique=True)
    notes: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    retired_at: Mapped[datetime | None]  # a retired robot takes no new campaign
    # a twin's profile (sim_worker.simulation.twin.TwinProfile as JSON), or None: a real robot;
    # only GET /api/robots/{id}/twin shows it (docs/real-robot.md, "Twins")
    twin: Mapped[JsonDict | None] = mapped_column(JSON, default=None)


class Study(Base):
    """A group of campaigns read together (the sessions of one experiment, e.g. a reproduction)."""

    __tablename__ = "studies"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    description: Mapped[str] = mapped_column(Text, default="")
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Campaign(Base):
    __tablename__ = "campaigns"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(200))
    status: Mapped[CampaignStatus] = mapped_column(
        checked_enum(CampaignStatus, 16), default=CampaignStatus.draft, index=True
    )
    status_reason: Mapped[str | None] = mapped_column(Text)  # why the server paused it
    algorithm: Mapped[str] = mapped_column(String(8))
    robot_kind: Mapped[RobotKind] = mapped_column(checked_enum(RobotKind, 16))
    robot_id: Mapped[int | None] = mapped_column(ForeignKey("robots.id"), index=True)
    seed: Mapped[int] = mapped_column(BigInteger)
    spec: Mapped[JsonDict]
    engine_state: Mapped[JsonDict | None]
    owner_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    study_id: Mapped[int | None] = mapped_column(ForeignKey("studies.id"), index=True)
    experiments: Mapped[int] = mapped_column(Integer, default=0)  # trials counted so far
    iteration: Mapped[int] = mapped_column(Integer, default=0)  # iterations closed, deepest run
    # the best single walk (a lucky perturbed policy; never called "best" alone)
    best_walk_fitness: Mapped[float | None] = mapped_column("best_fitness", Float)
    # the best re-walked X^i (mean over its re-walks) and where it stands
    best_x_fitness: Mapped[float | None] = mapped_column(Float)
    best_x_values: Mapped[JsonDict | None]
    best_x_run: Mapped[int | None] = mapped_column(Integer)
    best_x_iteration: Mapped[int | None] = mapped_column(Integer)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    started_at: Mapped[datetime | None]
    finished_at: Mapped[datetime | None]
    # lineage: the campaign a branch or a hand-off was made from
    parent_id: Mapped[int | None] = mapped_column(ForeignKey("campaigns.id"), index=True)
    notes: Mapped[str] = mapped_column(Text, default="", server_default="")
    tags: Mapped[list[str]] = mapped_column(JSON, default=list, server_default="[]")
    archived_at: Mapped[datetime | None]  # hidden from the lists, kept
    # read only, for `robot_twin`: loaded with the campaign (one more SELECT, and only where a
    # loaded campaign names a robot), so a campaign read after its session still answers
    robot: Mapped[Robot | None] = relationship(viewonly=True, lazy="selectin")

    @property
    def n_iter(self) -> int:
        return int(self.spec["n_iter"])

    @property
    def robot_twin(self) -> bool:
        """Whether the campaign's robot is a simulated twin (its results are simulated)."""
        return self.robot is not None and self.robot.twin is not None


class Run(Base):
    """One branch of a campaign's tree of runs (the engine's ``RunInfo``)."""

    __tablename__ = "runs"
    __table_args__ = (UniqueConstraint("campaign_id", "run_key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    campaign_id: Mapped[int] = mapped_column(ForeignKey("campaigns.id", ondelete="CASCADE"))
    run_key: Mapped[int] = mapped_column(Integer)  # the engine's run id
    parent_key: Mapped[int | None] = mapped_column(Integer)
    name: Mapped[str] = mapped_column(String(200))
    forked_at_iteration: Mapped[int | None] = mapped_column(Integer)
    frozen: Mapped[JsonDict] = mapped_column(default=dict)  # parameter -> value it froze at
    iteration: Mapped[int] = mapped_column(Integer, default=0)
    finished: Mapped[bool] = mapped_column(Boolean, default=False)
    # the run's best single walk and its values (the engine's X*)
    best_walk_fitness: Mapped[float | None] = mapped_column("best_fitness", Float)
    best_walk_values: Mapped[JsonDict | None] = mapped_column("best_values")
    x0_fitness: Mapped[float | None] = mapped_column(Float)  # the run's start X^0, re-walked
    x0_fitness_sd: Mapped[float | None] = mapped_column(Float)


class Iteration(Base):
    """One iteration of one run; ``report`` holds the engine's ``IterationReport`` once closed."""

    __tablename__ = "iterations"
    __table_args__ = (UniqueConstraint("campaign_id", "run_key", "iteration"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    campaign_id: Mapped[int] = mapped_column(ForeignKey("campaigns.id", ondelete="CASCADE"))
    run_key: Mapped[int] = mapped_column(Integer)
    iteration: Mapped[int] = mapped_column(Integer)
    status: Mapped[IterationStatus] = mapped_column(
        checked_enum(IterationStatus, 16), default=IterationStatus.open
    )
    n_policies: Mapped[int] = mapped_column(Integer)
    mean_fitness: Mapped[float | None] = mapped_column(Float)
    best_walk_fitness: Mapped[float | None] = mapped_column("best_fitness", Float)  # run's, so far
    experiments: Mapped[int | None] = mapped_column(Integer)  # cumulative, at close
    report: Mapped[JsonDict | None]
    x_fitness: Mapped[float | None] = mapped_column(Float)  # X^i re-walked: mean F
    x_fitness_sd: Mapped[float | None] = mapped_column(Float)  # and its spread (population sd)
    opened_at: Mapped[datetime] = mapped_column(default=utcnow)
    closed_at: Mapped[datetime | None]


class Worker(Base):
    __tablename__ = "workers"
    id: Mapped[int] = mapped_column(primary_key=True)
    name: Mapped[str] = mapped_column(String(128))
    hostname: Mapped[str] = mapped_column(String(255), default="")
    user_id: Mapped[int] = mapped_column(ForeignKey("users.id"), index=True)
    trials_done: Mapped[int] = mapped_column(Integer, default=0)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    last_seen_at: Mapped[datetime] = mapped_column(default=utcnow)


class Trial(Base):
    """One evaluation of one policy: a row of the queue."""

    __tablename__ = "trials"
    __table_args__ = (
        UniqueConstraint(
            "campaign_id", "run_key", "iteration", "purpose", "policy_index", "proposal"
        ),
        Index("ix_trials_status_id", "status", "id"),
        # the claim's pick: the queued trials in id order, and nothing else
        Index(
            "ix_trials_queued_id",
            "id",
            postgresql_where=text("status = 'queued'"),
            sqlite_where=text("status = 'queued'"),
        ),
    )
    id: Mapped[int] = mapped_column(BigKey, primary_key=True)
    campaign_id: Mapped[int] = mapped_column(ForeignKey("campaigns.id", ondelete="CASCADE"))
    run_key: Mapped[int] = mapped_column(Integer)
    iteration: Mapped[int] = mapped_column(Integer)
    # policy: policy_index is m of {}_mX^i; rewalk: the re-walk's index k, iteration i for X^i
    purpose: Mapped[TrialPurpose] = mapped_column(
        checked_enum(TrialPurpose, 8), default=TrialPurpose.policy
    )
    policy_index: Mapped[int] = mapped_column(Integer)
    proposal: Mapped[int] = mapped_column(Integer, default=0)  # fresh trials of the same policy
    status: Mapped[TrialStatus] = mapped_column(checked_enum(TrialStatus, 24))
    values: Mapped[JsonDict]  # the full parameter set to run
    perturbation: Mapped[JsonDict]  # per learned parameter: -1, 0 or +1 (times eps)
    seed: Mapped[int] = mapped_column(BigInteger)
    attempts: Mapped[int] = mapped_column(Integer, default=0)  # started
    failures: Mapped[int] = mapped_column(Integer, default=0)  # expired or failed attempts
    lease_id: Mapped[str | None] = mapped_column(String(36))
    worker_id: Mapped[int | None] = mapped_column(ForeignKey("workers.id"), index=True)
    lease_expires_at: Mapped[datetime | None]
    metrics: Mapped[JsonDict | None]
    fitness: Mapped[float | None] = mapped_column(Float)
    error: Mapped[str | None] = mapped_column(Text)
    counted: Mapped[bool] = mapped_column(Boolean, default=False)  # told to the engine
    created_at: Mapped[datetime] = mapped_column(default=utcnow)
    finished_at: Mapped[datetime | None]


Index("ix_trials_campaign_iteration", Trial.campaign_id, Trial.run_key, Trial.iteration)


class TrialAttempt(Base):
    """One lease of a trial; a result is taken once per (trial, attempt)."""

    __tablename__ = "trial_attempts"
    __table_args__ = (UniqueConstraint("trial_id", "attempt"),)
    id: Mapped[int] = mapped_column(BigKey, primary_key=True)
    trial_id: Mapped[int] = mapped_column(ForeignKey("trials.id", ondelete="CASCADE"))
    attempt: Mapped[int] = mapped_column(Integer)
    lease_id: Mapped[str] = mapped_column(String(36), unique=True)
    worker_id: Mapped[int | None] = mapped_column(ForeignKey("workers.id"), index=True)
    outcome: Mapped[AttemptOutcome] = mapped_column(
        checked_enum(AttemptOutcome, 16), default=AttemptOutcome.running
    )
    error: Mapped[str | None] = mapped_column(Text)
    started_at: Mapped[datetime] = mapped_column(default=utcnow)
    ended_at: Mapped[datetime | None]


class Recording(Base):
    """A trial's compact recording (``sim_worker.simulation.recording.Recording.to_bytes``)."""

    __tablename__ = "recordings"
    id: Mapped[int] = mapped_column(primary_key=True)
    trial_id: Mapped[int] = mapped_column(ForeignKey("trials.id", ondelete="CASCADE"), unique=True)
    kind: Mapped[RecordingKind] = mapped_column(checked_enum(RecordingKind, 16))
    data: Mapped[bytes] = mapped_column(LargeBinary)
    size_bytes: Mapped[int] = mapped_column(Integer)
    duration_s: Mapped[float] = mapped_column(Float)
    n_frames: Mapped[int] = mapped_column(Integer)
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class TrialScore(Base):
    """An operator's entry for a real-robot trial (issue 5); corrections supersede, never delete."""

    __tablename__ = "trial_scores"
    __table_args__ = (UniqueConstraint("trial_id", "idempotency_key"),)
    id: Mapped[int] = mapped_column(primary_key=True)
    trial_id: Mapped[int] = mapped_column(ForeignKey("trials.id", ondelete="CASCADE"), index=True)
    operator_id: Mapped[int] = mapped_column(ForeignKey("users.id"))
    idempotency_key: Mapped[str] = mapped_column(String(64))  # a retried request scores once
    distance_m: Mapped[float | None] = mapped_column(Float)
    stability: Mapped[float | None] = mapped_column(Float)
    fell: Mapped[bool] = mapped_column(Boolean, default=False)
    invalid: Mapped[bool] = mapped_column(Boolean, default=False)
    note: Mapped[str] = mapped_column(Text, default="")
    fitness: Mapped[float | None] = mapped_column(Float)
    applied: Mapped[bool] = mapped_column(Boolean, default=False)  # counted by the engine
    superseded_by_id: Mapped[int | None] = mapped_column(ForeignKey("trial_scores.id"))
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Event(Base):
    """A change, for live progress (SSE polls this table, so any number of servers can serve it)."""

    __tablename__ = "events"
    id: Mapped[int] = mapped_column(BigKey, primary_key=True)
    campaign_id: Mapped[int | None] = mapped_column(
        ForeignKey("campaigns.id", ondelete="CASCADE"), index=True
    )
    kind: Mapped[str] = mapped_column(String(32))
    payload: Mapped[JsonDict]
    created_at: Mapped[datetime] = mapped_column(default=utcnow)


class Readiness(Base):
    """One row, written by each readiness check (GET /api/health/ready): the database takes
    writes."""

    __tablename__ = "readiness"
    id: Mapped[int] = mapped_column(Integer, primary_key=True)
    checked_at: Mapped[datetime]


__all__ = [
    "ApiToken",
    "AttemptOutcome",
    "Base",
    "Campaign",
    "Event",
    "Iteration",
    "Readiness",
    "Recording",
    "Robot",
    "Run",
    "Study",
    "Trial",
    "TrialAttempt",
    "TrialScore",
    "TrialStatus",
    "User",
    "Worker",
]
