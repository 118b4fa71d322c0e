"""Change events: written in the same transaction as the change, read by the SSE streams."""

from __future__ import annotations

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.models import Event, Iteration, Trial
from backend.schemas.events import Change, IterationChange, TrialChange

# The columns a change copies as they are (the rest: the event's own names).
TRIAL_STATE = set(TrialChange.model_fields) - {"kind", "trial_id", "run"}
ITERATION_STATE = set(IterationChange.model_fields) - {"kind", "run"}


def emit(session: Session, campaign_id: int | None, change: Change) -> None:
    payload = change.model_dump(mode="json", exclude={"kind"})
    session.add(Event(kind=change.kind, campaign_id=campaign_id, payload=payload))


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
