"""The trial queue: claim with a lease, heartbeat, result, failure, release, expiry.

A claim is one ``UPDATE ... RETURNING`` over a ``FOR UPDATE SKIP LOCKED`` pick on PostgreSQL; on
SQLite every transaction starts with ``BEGIN IMMEDIATE`` (backend.db.session), so it runs alone.
Each lease is a ``TrialAttempt`` row with its own ``lease_id``; a result is accepted once, for the
current, unexpired attempt only.
"""

from __future__ import annotations

import math
import secrets
from collections.abc import Collection
from dataclasses import dataclass
from datetime import timedelta

from sqlalchemy import String, cast, insert, literal, select, update
from sqlalchemy.orm import Session

from backend.db.enums import AttemptOutcome, CampaignStatus, RobotKind, TrialStatus
from backend.db.models import Campaign, Recording, Trial, TrialAttempt, Worker
from backend.db.types import utcnow
from backend.services import campaigns
from backend.services.errors import BodyError, Conflict
from sim_worker.contract import ClaimedTrial
from sim_worker.metrics import FitnessWeights, TrialMetrics
from sim_worker.tasks import Task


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


def claim(
    session: Session,
    policy: QueuePolicy,
    worker_id: int,
    limit: int,
    *,
    owner_id: int | None = None,
    campaign_ids: Collection[int] | None = None,
) -> list[ClaimedTrial]:
    """Lease up to ``limit`` queued simulated trials of running campaigns (of ``campaign_ids``
    only, if given) to the worker ``worker_id`` (that must belong to ``owner_id``, if given).

    Four statements: the worker's last-seen time (which also finds it), the lease of the oldest
    queued trials, their attempt rows, and their campaigns' tasks."""
    now = utcnow()
    seen = update(Worker).where(Worker.id == worker_id).values(last_seen_at=now)
    if owner_id is not None:
        seen = seen.where(Worker.user_id == owner_id)
    if session.execute(seen.returning(Worker.id)).first() is None:
        raise LookupError(f"worker {worker_id} not found")
    pick = (
        select(Trial.id)
        .join(Campaign, Campaign.id == Trial.campaign_id)
        .where(
            Trial.status == TrialStatus.queued,
            Campaign.status == CampaignStatus.running,
            Campaign.robot_kind == RobotKind.simulated,
        )
        .order_by(Trial.id)
        .limit(limit)
        .with_for_update(skip_locked=True, of=Trial)
    )
    if campaign_ids is not None:
        pick = pick.where(Trial.campaign_id.in_(campaign_ids))
    # a fresh random prefix per claim and the trial's id: unique, at most 36 characters
    lease_id = literal(secrets.token_hex(8)) + "-" + cast(Trial.id, String)
    expires = now + timedelta(seconds=policy.lease_s)
    leased = (
        session.execute(
            update(Trial)
            .where(Trial.id.in_(pick.scalar_subquery()))
            .values(
                status=TrialStatus.leased,
                attempts=Trial.attempts + 1,
                lease_id=lease_id,
                worker_id=worker_id,
                lease_expires_at=expires,
            )
            .returning(Trial)
            .execution_options(synchronize_session=False),
        )
        .scalars()
        .all()
    )
    if not leased:
        return []
    session.execute(
        insert(TrialAttempt),
        [
            {
                "trial_id": trial.id,
                "attempt": trial.attempts,
                "lease_id": trial.lease_id,
                "worker_id": worker_id,
                "outcome": AttemptOutcome.running,
                "started_at": now,
            }
            for trial in leased
        ],
    )
    specs = session.execute(
        select(Campaign.id, Campaign.spec).where(
            Campaign.id.in_({trial.campaign_id for trial in leased})
        )
    )
    work = {
        campaign_id: (Task.model_validate(spec["task"]), FitnessWeights(**spec["weights"]))
        for campaign_id, spec in specs
    }
    return [
        ClaimedTrial(
            trial_id=trial.id,
            lease_id=str(trial.lease_id),
            attempt=trial.attempts,
            lease_expires_at=expires,
            lease_s=policy.lease_s,
            campaign_id=trial.campaign_id,
            run_key=trial.run_key,
            iteration=trial.iteration,
            policy_index=trial.policy_index,
            seed=trial.seed,
            values=trial.values,
            task=work[trial.campaign_id][0],
            weights=work[trial.campaign_id][1],
        )
        for trial in sorted(leased, key=lambda t: t.id)
    ]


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
    trial, attempt = found.tuple()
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
    """Take a result once: store it, tell the engine, advance the campaign (one transaction)."""
    fitness = metrics.fitness
    if not math.isfinite(fitness):
        raise BodyError(("metrics", "fitness"), "must be finite")
    campaign = _lock_campaign_of(session, trial_id)
    trial, attempt = _current_attempt(session, trial_id, lease_id)
    now = utcnow()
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
    if attempt.worker_id is not None:
        session.execute(
            update(Worker)
            .where(Worker.id == attempt.worker_id)
            .values(trials_done=Worker.trials_done + 1, last_seen_at=now)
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
    """Hand a trial back unrun (a worker stopping): requeued, no failure counted."""
    trial, attempt = _current_attempt(session, trial_id, lease_id)
    attempt.outcome = AttemptOutcome.released
    attempt.ended_at = utcnow()
    trial.status = TrialStatus.queued
    _clear_lease(trial)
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
        return
    trial.status = TrialStatus.failed
    trial.finished_at = utcnow()
    campaigns.on_trial_failed(session, campaign, trial, policy.max_proposals)
