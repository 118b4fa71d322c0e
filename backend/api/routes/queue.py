"""The trial queue, for workers: claim (a long poll), heartbeat, result, failure, release.

The claim and the result manage their own short transactions instead of the request's session,
so that a claim waiting for work holds no database connection (and, on SQLite, no write lock).
"""

from __future__ import annotations

import base64
import binascii
import time

from fastapi import APIRouter, Request
from fastapi.concurrency import run_in_threadpool

from backend.api.deps import QueuePolicyDep, SessionDep, SettingsDep, TrialId, WorkerUser
from backend.core.errors import BodyError
from backend.db.enums import Role
from backend.db.models import Trial, User
from backend.db.session import session_scope
from backend.queue import leases as queue
from backend.queue.wake import WAKE
from backend.schemas.queue import (
    ClaimedTrial,
    ClaimRequest,
    FailureRequest,
    LeaseOut,
    LeaseRequest,
    ResultOut,
    ResultRequest,
)

router = APIRouter(prefix="/api/queue", tags=["queue"])


def _lease_out(trial: Trial) -> LeaseOut:
    return LeaseOut(trial_id=trial.id, lease_expires_at=trial.lease_expires_at, status=trial.status)


def _owner(user: User) -> int | None:
    """Whose workers the caller may claim for: its own, or (an admin) any."""
    return None if user.role == Role.admin else user.id


def _claim_once(
    url: str, policy: queue.QueuePolicy, owner: int | None, body: ClaimRequest
) -> tuple[int, list[ClaimedTrial]]:
    """The wake-up generation seen before the claim (so that no wake-up is missed after it),
    and the claim."""
    seen = WAKE.generation
    return seen, queue.claim_now(url, policy, body.worker_id, body.limit, owner_id=owner)


async def _claim_woken(
    request: Request,
    url: str,
    policy: queue.QueuePolicy,
    owner: int | None,
    body: ClaimRequest,
    first: tuple[int, list[ClaimedTrial]],
    deadline: float,
) -> list[ClaimedTrial]:
    """After the ``first`` claim: while it found nothing, wait for a wake-up (until
    ``deadline``) and claim again."""
    seen, claimed = first
    while not claimed:
        left_s = deadline - time.monotonic()
        if left_s <= 0 or await request.is_disconnected():
            break
        await WAKE.wait(seen, left_s)
        seen, claimed = await run_in_threadpool(_claim_once, url, policy, owner, body)
    return claimed


@router.post("/claim")
async def claim(
    body: ClaimRequest,
    request: Request,
    settings: SettingsDep,
    user: WorkerUser,
    policy: QueuePolicyDep,
) -> list[ClaimedTrial]:
    """Lease up to ``limit`` queued simulated trials. When none is queued, wait up to ``wait_s``
    for one (woken as soon as trials are queued); an empty list when there are still none."""
    deadline = time.monotonic() + body.wait_s
    url, owner = settings.database_url, _owner(user)
    first = await run_in_threadpool(_claim_once, url, policy, owner, body)
    return await _claim_woken(request, url, policy, owner, body, first, deadline)


def _take_result(
    url: str, policy: queue.QueuePolicy, owner: int | None, trial_id: int, body: ResultRequest
) -> tuple[LeaseOut, tuple[int, list[ClaimedTrial]] | None]:
    """Take the result (its own transaction), then make the claim it carries, if any."""
    recording = None
    if body.recording_b64 is not None:
        try:
            recording = base64.b64decode(body.recording_b64, validate=True)
        except (binascii.Error, ValueError) as error:  # padding, or not ASCII
            raise BodyError(("recording_b64",), "must be base64") from error
    with session_scope(url) as session:
        if body.claim is not None:  # an unknown worker refuses the whole request, result too
            queue.check_worker(session, body.claim.worker_id, owner)
        # the lease is checked before the recording is decoded (with a bound)
        trial = queue.submit_result(session, trial_id, body.lease_id, body.metrics, recording, None)
        taken = _lease_out(trial)
    return taken, None if body.claim is None else _claim_once(url, policy, owner, body.claim)


@router.post("/trials/{trial_id}/result")
async def submit_result(
    trial_id: TrialId,
    body: ResultRequest,
    request: Request,
    settings: SettingsDep,
    user: WorkerUser,
    policy: QueuePolicyDep,
) -> ResultOut:
    """Taken once per (trial, attempt); 409 for a late (expired) or repeated result.

    With ``claim``, the worker's next trials are leased in the same request, right after the
    result is committed (so the campaign's row lock is not held through the claim): one round
    trip per trial. A refused result claims nothing. When none is queued, the claim waits up to
    its ``wait_s`` for one, as POST /claim does.
    """
    url, owner = settings.database_url, _owner(user)
    deadline = time.monotonic() + (body.claim.wait_s if body.claim is not None else 0.0)
    taken, first = await run_in_threadpool(_take_result, url, policy, owner, trial_id, body)
    claimed = []
    if body.claim is not None and first is not None:
        claimed = await _claim_woken(request, url, policy, owner, body.claim, first, deadline)
    return ResultOut(**taken.model_dump(), claimed=claimed)


@router.post("/trials/{trial_id}/heartbeat")
def heartbeat(
    trial_id: TrialId,
    body: LeaseRequest,
    session: SessionDep,
    _: WorkerUser,
    policy: QueuePolicyDep,
) -> LeaseOut:
    """Extend the lease; 409 when it is no longer this lease."""
    return _lease_out(queue.heartbeat(session, policy, trial_id, body.lease_id))


@router.post("/trials/{trial_id}/failure")
def report_failure(
    trial_id: TrialId,
    body: FailureRequest,
    session: SessionDep,
    _: WorkerUser,
    policy: QueuePolicyDep,
) -> LeaseOut:
    """The trial could not be run: a failed attempt (requeued until it has failed too often)."""
    return _lease_out(queue.report_failure(session, policy, trial_id, body.lease_id, body.error))


@router.post("/trials/{trial_id}/release")
def release(trial_id: TrialId, body: LeaseRequest, session: SessionDep, _: WorkerUser) -> LeaseOut:
    """Hand the trial back unrun (the worker is stopping); no failure is counted."""
    return _lease_out(queue.release(session, trial_id, body.lease_id))
