"""The states, kinds and roles stored in the database: each column holds its enum's values only
(``backend.db.types.checked_enum``), and the API publishes each as a named enum."""

from __future__ import annotations

from enum import StrEnum


class Role(StrEnum):
    """What a user or token may do; see ``backend.services.auth.ROLE_RANKS``."""

    admin = "admin"
    scientist = "scientist"
    operator = "operator"
    viewer = "viewer"
    worker = "worker"


class CampaignStatus(StrEnum):
    draft = "draft"  # created, not started: no trials queued yet
    running = "running"
    paused = "paused"  # by a user, or by the server with ``status_reason`` set
    finished = "finished"
    cancelled = "cancelled"


class RobotKind(StrEnum):
    simulated = "simulated"
    real = "real"


class TrialStatus(StrEnum):
    """A trial's life.

    Simulated: queued -> leased -> succeeded; an expired lease or a reported error goes back to
    queued until ``max_attempts`` failures, then failed (and its policy is proposed again as a
    fresh trial). Real robot: awaiting_operator -> scored (an operator's entry, still correctable)
    -> succeeded when its iteration's last trial is scored and all are told to the engine; or
    invalidated (the battery died...), which proposes the same policy again and is not a failed
    policy (see docs/real-robot.md).
    """

    queued = "queued"
    leased = "leased"
    awaiting_operator = "awaiting_operator"
    scored = "scored"
    succeeded = "succeeded"
    failed = "failed"
    invalidated = "invalidated"
    cancelled = "cancelled"


OPEN_TRIAL_STATUSES = (
    TrialStatus.queued,
    TrialStatus.leased,
    TrialStatus.awaiting_operator,
    TrialStatus.scored,
)


class TrialPurpose(StrEnum):
    """What a trial measures: a perturbed policy told to the engine, or a re-walk of X^i."""

    policy = "policy"
    rewalk = "rewalk"  # X^i itself on a held-out seed; counted apart, never told to the engine


class AttemptOutcome(StrEnum):
    running = "running"
    succeeded = "succeeded"
    expired = "expired"  # the lease ran out: counts as a failure
    failed = "failed"  # the worker reported an error: counts as a failure
    released = "released"  # handed back (SIGTERM): does not count


class IterationStatus(StrEnum):
    open = "open"
    closed = "closed"


class TokenKind(StrEnum):
    session = "session"  # from POST /api/auth/login, expires
    api = "api"  # for scripts and workers, until revoked
    playback = "playback"  # one playback file's link (``scope``), minutes; never a bearer token


class RecordingKind(StrEnum):
    """``sim_worker.simulation.recording.RecordingKind``'s values (sim_worker never imports
    backend)."""

    simulated = "simulated"  # a simulated walk
    commanded = "commanded"  # a kinematic replay of the open-loop targets (no physics)
