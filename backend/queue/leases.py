"""The trial queue: claim with a lease, heartbeat, result, failure, release, expiry.

A claim is one ``UPDATE ... RETURNING`` over a ``FOR UPDATE SKIP LOCKED`` pick on PostgreSQL; on
SQLite every transaction starts with ``BEGIN IMMEDIATE`` (backend.db.session), so it runs alone.
Each lease is a ``TrialAttempt`` row with its own ``lease_id``; a result is accepted once, for the
current, unexpired attempt only. A trial put back in the queue (released, failed or expired with
attempts left) emits a trial event; a claim does not (it is the hot path, and a leased trial's
next event, its result, follows within the walk).
"""

from __future__ import annotations

import math
import secrets
from collections.abc import Collection
from dataclasses import dataclass
from datetime import timedelta
from functools import cache
from typing import Any, NamedTuple, TypedDict, Unpack

from sqlalchemy import (
    Connection,
    Integer,
    Row,
    Select,
    String,
    Update,
    bindparam,
    cast,
    exists,
    insert,
    select,
    true,
    update,
)
from sqlalchemy.orm import Session

from backend.core.errors import BodyError, Conflict
from backend.db.enums import AttemptOutcome, CampaignStatus, RobotKind, TrialStatus
from backend.db.models import Campaign, Recording, Trial, TrialAttempt, Worker
from backend.db.session import lease_scope
from backend.db.types import utcnow
from backend.services import campaigns, recordings
from backend.services.events import emit_trial
from sim_worker.simulation.metrics import FitnessWeights, TrialMetrics
from sim_worker.simulation.tasks import Task
from sim_worker.worker.contract import ClaimedTrial


class LeaseConflict(Conflict):
    """The lease is unknown, expired, or its result was already taken (maps to 409)."""


@dataclass(frozen=True)
class QueuePolicy:
    lease_s: float
    max_attempts: int
    max_proposals: int


def register_worker(session: Session, user_id: int, name: str, hostname: str) -> Worker:
    worker = Worker(name=name, hostname=hostname, user_id=user_id, trials_done=0)
    session.add(worker)
    session.flush()
    return worker


def check_worker(session: Session, worker_id: int, owner_id: int | None) -> None:
    """LookupError unless the worker exists (and belongs to ``owner_id``, if given)."""
    query = select(Worker.id).where(Worker.id == worker_id)
    if owner_id is not None:
        query = query.where(Worker.user_id == owner_id)
    if session.scalar(query) is None:
        raise LookupError(f"worker {worker_id} not found")


def claim(
    target: Session | Connection,
    policy: QueuePolicy,
    worker_id: int,
    limit: int,
    *,
    owner_id: int | None = None,
    campaign_ids: Collection[int] | None = None,
) -> list[ClaimedTrial]:
    """Lease up to ``limit`` queued simulated trials of running campaigns (of ``campaign_ids``
    only, if given), oldest first, to the worker ``worker_id`` (that must belong to ``owner_id``,
    if given). LookupError for an unknown worker.

    PostgreSQL: one statement (data-modifying CTEs: the worker's last-seen time, the lease, the
    attempt rows, the campaigns' tasks), so a claim is one round trip. SQLite, whose transaction
    runs alone: the same in four statements. Both are built once and cached, and run on a
    Core connection (``target``'s, for a session), not through the ORM."""
    connection = target.connection() if isinstance(target, Session) else target
    now = utcnow()
    params: dict[str, Any] = {
        "worker_id": worker_id,
        "owner_id": owner_id,
        "limit": limit,
        "campaign_ids": list(campaign_ids or ()),
        "now": now,
        "expires": now + timedelta(seconds=policy.lease_s),
        # a fresh random prefix per claim, then the trial's id: unique, at most 36 characters
        "lease_prefix": secrets.token_hex(8) + "-",
        "outcome": AttemptOutcome.running.value,
    }
    dialect = connection.dialect.name
    statements = _claim_statements(dialect, owner_id is not None, campaign_ids is not None)
    rows = statements.run(connection, params)
    work: dict[int, tuple[Task, FitnessWeights]] = {}
    for row in rows:
        if row.campaign_id not in work:
            task = Task.model_validate(row.work[0])
            work[row.campaign_id] = task, FitnessWeights(**row.work[1])
    return [
        ClaimedTrial(
            trial_id=row.id,
            lease_id=row.lease_id,
            attempt=row.attempts,
            lease_expires_at=params["expires"],
            lease_s=policy.lease_s,
            campaign_id=row.campaign_id,
            run_key=row.run_key,
            iteration=row.iteration,
            policy_index=row.policy_index,
            seed=row.seed,
            values=row.values,
            task=work[row.campaign_id][0],
            weights=work[row.campaign_id][1],
        )
        for row in sorted(rows)
    ]


class ClaimFilter(TypedDict, total=False):
    """``claim``'s keyword arguments."""

    owner_id: int | None
    campaign_ids: Collection[int] | None


def claim_now(
    url: str, policy: QueuePolicy, worker_id: int, limit: int, **filters: Unpack[ClaimFilter]
) -> list[ClaimedTrial]:
    """``claim`` as its own transaction on the database at ``url`` (``lease_scope``: on
    PostgreSQL one round trip, its commit not waiting for the WAL flush)."""
    with lease_scope(url) as connection:
        return claim(connection, policy, worker_id, limit, **filters)


class _Leased(NamedTuple):
    """A leased trial and its campaign's task and weights (as stored in its spec)."""

    id: int
    campaign_id: int
    attempts: int
    lease_id: str
    run_key: int
    iteration: int
    policy_index: int
    seed: int
    values: dict[str, float]
    work: tuple[dict[str, Any], dict[str, Any]]


_LEASED = (
    Trial.id,
    Trial.campaign_id,
    Trial.attempts,
    Trial.lease_id,
    Trial.run_key,
    Trial.iteration,
    Trial.policy_index,
    Trial.seed,
    Trial.values,
)
_WORK = (Campaign.spec["task"].label("task"), Campaign.spec["weights"].label("weights"))
_ATTEMPT_COLUMNS = ["trial_id", "attempt", "lease_id", "worker_id", "outcome", "started_at"]


@dataclass(frozen=True)
class _ClaimStatements:
    seen: Update  # the worker's last-seen time; RETURNING its id
    lease: Update  # the lease of the oldest queued trials; RETURNING _LEASED
    in_one: Select[Any] | None  # PostgreSQL: all of it, and the tasks, in one statement

    def run(self, connection: Connection, params: dict[str, Any]) -> list[_Leased]:
        if self.in_one is not None:
            found = connection.execute(self.in_one, params).all()
            if not found:
                raise LookupError(f"worker {params['worker_id']} not found")
            return [_leased(row, (row.task, row.weights)) for row in found if row.id is not None]
        if connection.execute(self.seen, params).first() is None:
            raise LookupError(f"worker {params['worker_id']} not found")
        leased = connection.execute(self.lease, params).all()
        if not leased:
            return []
        attempt = (params["worker_id"], params["outcome"], params["now"])
        rows = [(r.id, r.attempts, r.lease_id, *attempt) for r in leased]
        connection.execute(
            insert(TrialAttempt), [dict(zip(_ATTEMPT_COLUMNS, row, strict=True)) for row in rows]
        )
        ids = {row.campaign_id for row in leased}
        query = select(Campaign.id, *_WORK).where(Campaign.id.in_(ids))
        work = {
            campaign_id: (task, weights) for campaign_id, task, weights in connection.execute(query)
        }
        return [_leased(row, work[row.campaign_id]) for row in leased]


def _leased(row: Row[Any], work: tuple[dict[str, Any], dict[str, Any]]) -> _Leased:
    """A row whose first columns are _LEASED's, with its campaign's task and weights."""
    return _Leased._make([*row[: len(_LEASED)], work])


@cache
def _claim_statements(dialect: str, by_owner: bool, by_campaigns: bool) -> _ClaimStatements:
    """The claim's statements, over bound parameters (see ``claim``)."""
    seen = update(Worker).where(Worker.id == bindparam("worker_id"))
    if by_owner:
        seen = seen.where(Worker.user_id == bindparam("owner_id"))
    seen = seen.values(last_seen_at=bindparam("now")).returning(Worker.id)
    pick = (
        select(Trial.id)
        .join(Campaign, Campaign.id == Trial.campaign_id)
        .where(
            Trial.status == TrialStatus.queued,
            Campaign.status == CampaignStatus.running,
            Campaign.robot_kind == RobotKind.simulated,
        )
        .order_by(Trial.id)
        .limit(bindparam("limit", type_=Integer))
        .with_for_update(skip_locked=True, of=Trial)
    )
    if by_campaigns:
        pick = pick.where(Trial.campaign_id.in_(bindparam("campaign_ids", expanding=True)))
    lease = (
        update(Trial)
        .where(Trial.id.in_(pick.scalar_subquery()))
        .values(
            status=TrialStatus.leased,
            attempts=Trial.attempts + 1,
            lease_id=bindparam("lease_prefix", type_=String) + cast(Trial.id, String),
            worker_id=bindparam("worker_id"),
            lease_expires_at=bindparam("expires"),
        )
        .returning(*_LEASED)
    )
    if dialect != "postgresql":
        return _ClaimStatements(seen, lease, None)
    worker = seen.cte("seen")
    leased = lease.where(exists(select(worker.c.id))).cte("leased")
    attempts = insert(TrialAttempt).from_select(
        _ATTEMPT_COLUMNS,
        select(
            leased.c.id,
            leased.c.attempts,
            leased.c.lease_id,
            bindparam("worker_id", type_=TrialAttempt.worker_id.type),
            bindparam("outcome", type_=TrialAttempt.outcome.type),
            bindparam("now", type_=TrialAttempt.started_at.type),
        ),
    )
    in_one = (
        select(*leased.c, *_WORK)
        .select_from(worker)
        .outerjoin(leased, true())
        .outerjoin(Campaign, Campaign.id == leased.c.campaign_id)
        .add_cte(attempts.cte("attempts"))
    )
    return _ClaimStatements(seen, lease, in_one)


def _current_attempt(session: Session, trial_id: int, lease_id: str) -> tuple[Trial, TrialAttempt]:
    """The trial (locked) and its attempt for a lease that is still the trial's current, live
    one: one query."""
    found = session.execute(
        select(Trial, TrialAttempt)
        .join(TrialAttempt, TrialAttempt.trial_id == Trial.id)
        .where(Trial.id == trial_id, TrialAttempt.lease_id == lease_id)
        .with_for_update(of=Trial)
        .execution_options(populate_existing=True)
    ).first()
    if found is None:
        raise LeaseConflict(f"lease {lease_id} is not a lease of trial {trial_id}")
    trial, attempt = found
    if attempt.outcome != AttemptOutcome.running:
        raise LeaseConflict(f"attempt {attempt.attempt} of trial {trial_id} is {attempt.outcome}")
    expires = trial.lease_expires_at
    if trial.lease_id != lease_id or expires is None or expires <= utcnow():
        raise LeaseConflict(f"the lease of attempt {attempt.attempt} of trial {trial_id} expired")
    return trial, attempt


def heartbeat(session: Session, policy: QueuePolicy, trial_id: int, lease_id: str) -> Trial:
    trial, _ = _current_attempt(session, trial_id, lease_id)
    trial.lease_expires_at = utcnow() + timedelta(seconds=policy.lease_s)
    return trial


def submit_result(
    session: Session,
    trial_id: int,
    lease_id: str,
    metrics: TrialMetrics,
    recording: bytes | None,
    recording_meta: tuple[str, float, int] | None,
) -> Trial:
    """Take a result once: store it, tell the engine, advance the campaign (one transaction).
    A ``recording`` without its ``recording_meta`` (an upload) is decoded, with a bound, only
    once the lease is known to be live."""
    fitness = metrics.fitness
    if not math.isfinite(fitness):
        raise BodyError(("metrics", "fitness"), "must be finite")
    campaign = _lock_campaign_of(session, trial_id)
    trial, attempt = _current_attempt(session, trial_id, lease_id)
    if recording is not None and recording_meta is None:
        recording_meta = recordings.recording_meta(recording)
    now = utcnow()
    if attempt.worker_id is not None:  # first: its execute would flush the changes below early
        session.execute(
            update(Worker)
            .where(Worker.id == attempt.worker_id)
            .values(trials_done=Worker.trials_done + 1, last_seen_at=now)
        )
    attempt.outcome = AttemptOutcome.succeeded
    attempt.ended_at = now
    trial.status = TrialStatus.succeeded
    trial.metrics = metrics.model_dump()
    trial.fitness = fitness
    _clear_lease(trial, keep_worker=True)
    trial.finished_at = now
    if recording is not None and recording_meta is not None:
        kind, duration_s, n_frames = recording_meta
        session.add(
            Recording(
                trial_id=trial.id,
                kind=kind,
                data=recording,
                size_bytes=len(recording),
                duration_s=duration_s,
                n_frames=n_frames,
            )
        )
    campaigns.record_fitness(session, campaign, trial)
    return trial


def report_failure(
    session: Session, policy: QueuePolicy, trial_id: int, lease_id: str, error: str
) -> Trial:
    """The worker could not run the trial: a failed attempt."""
    campaign = _lock_campaign_of(session, trial_id)
    trial, attempt = _current_attempt(session, trial_id, lease_id)
    _end_attempt(session, policy, campaign, trial, attempt, AttemptOutcome.failed, error)
    return trial


def release(session: Session, trial_id: int, lease_id: str) -> Trial:
    """Hand a trial back unrun (a worker stopping): requeued, no failure counted. Under its
    campaign's row lock, as every change that emits an event."""
    _lock_campaign_of(session, trial_id)
    trial, attempt = _current_attempt(session, trial_id, lease_id)
    attempt.outcome = AttemptOutcome.released
    attempt.ended_at = utcnow()
    trial.status = TrialStatus.queued
    _clear_lease(trial)
    emit_trial(session, trial)
    return trial


def expire_leases(session: Session, policy: QueuePolicy) -> int:
    """Put back every trial whose lease ran out, campaign by campaign (campaign row first)."""
    now = utcnow()
    expired = session.execute(
        select(Trial.campaign_id, Trial.id).where(
            Trial.status == TrialStatus.leased, Trial.lease_expires_at <= now
        )
    ).all()
    count = 0
    for campaign_id in sorted({c for c, _ in expired}):
        campaign = campaigns.lock_campaign(session, campaign_id)
        for _, trial_id in (row for row in expired if row[0] == campaign_id):
            trial = session.get(Trial, trial_id, with_for_update=True, populate_existing=True)
            assert trial is not None
            expires = trial.lease_expires_at
            if trial.status != TrialStatus.leased or expires is None or expires > now:
                continue  # a heartbeat or result won the race
            attempt = session.scalar(
                select(TrialAttempt).where(TrialAttempt.lease_id == trial.lease_id)
            )
            assert attempt is not None
            error = f"lease of attempt {attempt.attempt} expired"
            _end_attempt(session, policy, campaign, trial, attempt, AttemptOutcome.expired, error)
            count += 1
    return count


def _clear_lease(trial: Trial, *, keep_worker: bool = False) -> None:
    """The trial holds no lease any more; a succeeded trial keeps the worker that ran it."""
    trial.lease_id = None
    trial.lease_expires_at = None
    if not keep_worker:
        trial.worker_id = None


def _lock_campaign_of(session: Session, trial_id: int) -> Campaign:
    """The trial's campaign, locked (always before the trial): one query."""
    campaign = session.scalar(
        select(Campaign)
        .join(Trial, Trial.campaign_id == Campaign.id)
        .where(Trial.id == trial_id)
        .with_for_update(of=Campaign)
        .execution_options(populate_existing=True)
    )
    if campaign is None:
        raise LookupError(f"trial {trial_id} not found")
    return campaign


def _end_attempt(
    session: Session,
    policy: QueuePolicy,
    campaign: Campaign,
    trial: Trial,
    attempt: TrialAttempt,
    outcome: AttemptOutcome,
    error: str,
) -> None:
    attempt.outcome = outcome
    attempt.error = error
    attempt.ended_at = utcnow()
    trial.failures += 1
    trial.error = error
    _clear_lease(trial)
    if trial.failures < policy.max_attempts:
        trial.status = TrialStatus.queued
        emit_trial(session, trial)
        return
    trial.status = TrialStatus.failed
    trial.finished_at = utcnow()
    campaigns.on_trial_failed(session, campaign, trial, policy.max_proposals)
