"""Change events: written in the same transaction as the change, read by the SSE streams."""

from __future__ import annotations

from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.models import Event, Trial


def emit(session: Session, kind: str, campaign_id: int | None, **payload: Any) -> None:
    session.add(Event(kind=kind, campaign_id=campaign_id, payload=payload))


def emit_trial(session: Session, trial: Trial, **payload: Any) -> None:
    """A trial's change: its id and new status, and what else the change carries."""
    emit(session, "trial", trial.campaign_id, trial_id=trial.id, status=trial.status, **payload)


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
