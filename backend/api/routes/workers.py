"""Simulation workers: register (worker token) and list."""

from __future__ import annotations

from fastapi import APIRouter, status
from sqlalchemy import select

from backend.api.deps import SessionDep, Viewer, WorkerUser
from backend.db.models import Worker
from backend.queue import leases as queue
from backend.schemas.campaigns import WorkerOut
from backend.schemas.queue import WorkerRegister

router = APIRouter(prefix="/api/workers", tags=["workers"])


@router.post("", status_code=status.HTTP_201_CREATED)
def register_worker(body: WorkerRegister, session: SessionDep, user: WorkerUser) -> WorkerOut:
    return WorkerOut.model_validate(
        queue.register_worker(session, user.id, body.name, body.hostname)
    )


@router.get("")
def list_workers(session: SessionDep, _: Viewer) -> list[WorkerOut]:
    rows = session.scalars(select(Worker).order_by(Worker.id))
    return [WorkerOut.model_validate(w) for w in rows]
