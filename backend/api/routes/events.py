"""Live progress as server-sent events, read from the events table (any number of servers)."""

from __future__ import annotations

import asyncio
import json
import logging
from collections.abc import AsyncIterator, Callable
from typing import Annotated, Any

from fastapi import APIRouter, Depends, Header, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import StreamingResponse

from backend.api.deps import ID_BOUND, CampaignId, QueryIndex, SessionDep, SettingsDep, Viewer
from backend.api.routes.campaigns import get_campaign
from backend.db.session import database_unavailable, session_scope
from backend.schemas.events import LiveEvent
from backend.services.events import events_after, last_event_id

router = APIRouter(prefix="/api", tags=["events"])
log = logging.getLogger("stridelab.server")

KEEPALIVE_S = 15.0


class EventStreamResponse(StreamingResponse):
    media_type = "text/event-stream"


# Each event's data is a LiveEvent (the model registers it; "object" replaces the "string" that
# FastAPI gives a non-JSON body, so the schema reads: every data line is this object).
SSE_DOC: dict[int | str, dict[str, Any]] = {
    200: {
        "model": LiveEvent,
        "content": {"text/event-stream": {"schema": {"type": "object"}}},
        "description": "server-sent events, each `id:` the event's id, `event:` its kind and "
        "`data:` a LiveEvent (JSON)",
    }
}


def _read(url: str, after_id: int, campaign_id: int | None) -> list[dict[str, Any]]:
    with session_scope(url) as session:
        return [
            {
                "id": e.id,
                "kind": e.kind,
                "campaign_id": e.campaign_id,
                "created_at": e.created_at.isoformat(),
                **e.payload,
            }
            for e in events_after(session, after_id, campaign_id)
        ]


async def _stream(
    request: Request, url: str, poll_s: float, after_id: int, campaign_id: int | None
) -> AsyncIterator[str]:
    yield "retry: 2000\n\n"
    idle_s = 0.0
    while not await request.is_disconnected():
        try:
            events = await run_in_threadpool(_read, url, after_id, campaign_id)
        except Exception as error:  # an outage: one line, and the stream waits it out
            unavailable = database_unavailable(error)
            if unavailable is None:
                raise
            log.warning("event stream: %s", unavailable)
            events = []
        for event in events:
            after_id = event["id"]
            yield f"id: {after_id}\nevent: {event['kind']}\ndata: {json.dumps(event)}\n\n"
        idle_s = 0.0 if events else idle_s + poll_s
        if idle_s >= KEEPALIVE_S:
            idle_s = 0.0
            yield ": keepalive\n\n"
        await asyncio.sleep(poll_s)


def _start_id(session: SessionDep, after: int | None, last_event_id_header: str | None) -> int:
    header = last_event_id_header
    if header is not None and header.isascii() and header.isdigit() and int(header) < ID_BOUND:
        return int(header)
    return after if after is not None else last_event_id(session)


LastEventId = Annotated[str | None, Header(alias="Last-Event-ID")]


EventStream = Callable[[int | None], EventStreamResponse]


def _event_stream(
    request: Request,
    session: SessionDep,
    settings: SettingsDep,
    _: Viewer,
    after: QueryIndex = None,
    last_event_id_header: LastEventId = None,
) -> EventStream:
    """Opens the stream of all events (None) or one campaign's, after the Last-Event-ID
    header's id, else after ``after``, else from now."""
    start = _start_id(session, after, last_event_id_header)

    def open_stream(campaign_id: int | None) -> EventStreamResponse:
        stream = _stream(request, settings.database_url, settings.events_poll_s, start, campaign_id)
        return EventStreamResponse(stream)

    return open_stream


EventStreamDep = Annotated[EventStream, Depends(_event_stream)]


@router.get("/events", response_class=EventStreamResponse, responses=SSE_DOC)
def all_events(open_stream: EventStreamDep) -> EventStreamResponse:
    """Every campaign's events (campaign, iteration, trial) from now, or after ``after``."""
    return open_stream(None)


@router.get(
    "/campaigns/{campaign_id}/events", response_class=EventStreamResponse, responses=SSE_DOC
)
def campaign_events(
    campaign_id: CampaignId, session: SessionDep, open_stream: EventStreamDep
) -> EventStreamResponse:
    """One campaign's events, from now or after ``after`` (or the Last-Event-ID header)."""
    get_campaign(session, campaign_id)
    return open_stream(campaign_id)
