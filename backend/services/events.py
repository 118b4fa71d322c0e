"""Change events: written in the same transaction as the change, read by the SSE streams.

An event's id is its place in the stream, and a follower reads ``id > last``, so ids must
become visible in id order: an id that is taken but not yet committed, below one already
delivered, would be skipped for good. So the events of a transaction are inserted when it
commits, after its other writes, under a lock held to its commit (PostgreSQL: a transaction-level
advisory lock; SQLite: its one writer at a time): ids are handed out in commit order. The lock
is the last one a transaction takes (the events' campaign rows are already its own: every
change locks its campaign first), so it cannot deadlock, and it is held only for the inserts
and the commit.
"""

from __future__ import annotations

from sqlalchemy import event, func, select
from sqlalchemy.orm import Session, SessionTransaction

from backend.db.models import Event, Iteration, Trial
from backend.db.types import utcnow
from backend.schemas.events import Change, IterationChange, TrialChange

_PENDING = "stridelab_pending_events"
EVENT_ORDER_LOCK = 0x53_4C_45_56  # "SLEV": the advisory lock of the events' commit order

# The columns a change copies as they are (the rest: the event's own names).
TRIAL_STATE = set(TrialChange.model_fields) - {"kind", "trial_id", "run"}
ITERATION_STATE = set(IterationChange.model_fields) - {"kind", "run"}


def emit(session: Session, campaign_id: int | None, change: Change) -> None:
    """Queue ``change``'s event; it is inserted when the session commits (see the module)."""
    payload = change.model_dump(mode="json", exclude={"kind"})
    row = Event(kind=change.kind, campaign_id=campaign_id, payload=payload, created_at=utcnow())
    session.info.setdefault(_PENDING, []).append(row)


@event.listens_for(Session, "before_commit")
def _insert_pending(session: Session) -> None:
    pending: list[Event] = session.info.pop(_PENDING, [])
    if not pending:
        return
    session.flush()  # the transaction's other writes first: the lock below is its last
    if session.get_bind().dialect.name == "postgresql":
        session.execute(select(func.pg_advisory_xact_lock(EVENT_ORDER_LOCK)))
    session.add_all(pending)  # flushed by the commit


@event.listens_for(Session, "after_transaction_end")
def _drop_pending(session: Session, transaction: SessionTransaction) -> None:
    """A transaction rolled back (or closed) takes its unwritten events with it."""
    if transaction.parent is None:
        session.info.pop(_PENDING, None)


def emit_trial(session: Session, trial: Trial) -> None:
    """A trial's change: its new status, fitness, metrics and error."""
    state = {name: getattr(trial, name) for name in TRIAL_STATE}
    change = TrialChange.model_validate({"trial_id": trial.id, "run": trial.run_key, **state})
    emit(session, trial.campaign_id, change)


def emit_iteration(session: Session, row: Iteration) -> None:
    """An iteration opened or closed: its policies and, closed, its report's figures."""
    state = {name: getattr(row, name) for name in ITERATION_STATE}
    emit(session, row.campaign_id, IterationChange.model_validate({"run": row.run_key, **state}))


def events_after(
    session: Session, after_id: int, campaign_id: int | None, limit: int = 500
) -> list[Event]:
    """Events with id > ``after_id`` (of one campaign, or all), oldest first."""
    query = select(Event).where(Event.id > after_id).order_by(Event.id).limit(limit)
    if campaign_id is not None:
        query = query.where(Event.campaign_id == campaign_id)
    return list(session.scalars(query))


def last_event_id(session: Session) -> int:
    latest = session.scalar(select(Event.id).order_by(Event.id.desc()).limit(1))
    return int(latest) if latest is not None else 0
