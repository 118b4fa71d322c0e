"""Live events: what each kind carries, typed once (emitted by the services, streamed as SSE).

A change (``*Change``) is what ``backend.services.events.emit`` stores; the streamed event is the
change with its envelope (``id``, ``campaign_id``, ``created_at``). The dashboard's event types are
generated from these models (``LiveEvent`` in the OpenAPI schema)."""

from __future__ import annotations

from datetime import datetime
from typing import Annotated, Literal

from pydantic import BaseModel, Field, RootModel

from backend.db.enums import CampaignStatus, IterationStatus, TrialPurpose, TrialStatus
from backend.engine import IterationReport
from backend.schemas.metrics import TrialMetricsOut


class CampaignChange(BaseModel):
    """The campaign's status changed (created, started, paused, resumed, cancelled, finished)."""

    kind: Literal["campaign"] = "campaign"
    status: CampaignStatus
    reason: str | None = Field(default=None, description="why the server paused it")


class IterationChange(BaseModel):
    """An iteration opened (its trials are queued) or closed (its report is stored)."""

    kind: Literal["iteration"] = "iteration"
    run: int = Field(description="the run's key (run_key)")
    iteration: int
    status: IterationStatus
    n_policies: int = Field(description="policies of this iteration (p^i)")
    mean_fitness: float | None = Field(default=None, description="closed: the policies' mean F")
    best_walk_fitness: float | None = Field(
        default=None, description="closed: the run's best single walk so far (not re-walked)"
    )
    experiments: int | None = Field(default=None, description="closed: cumulative, at close")
    report: IterationReport | None = Field(
        default=None, description="closed: the engine's IterationReport (as in IterationOut)"
    )


class TrialChange(BaseModel):
    """A trial's new state: its status and, once walked or scored, fitness and metrics."""

    kind: Literal["trial"] = "trial"
    trial_id: int
    run: int = Field(description="the run's key (run_key)")
    iteration: int
    policy_index: int
    purpose: TrialPurpose
    status: TrialStatus
    fitness: float | None
    metrics: TrialMetricsOut | None
    error: str | None
    attempts: int
    failures: int
    counted: bool = Field(description="told to the engine")
    finished_at: datetime | None


class RewalkChange(BaseModel):
    """Every re-walk of X^i is in: its mean F and spread (iteration 0: the run's X^0)."""

    kind: Literal["rewalk"] = "rewalk"
    run: int = Field(description="the run's key (run_key)")
    iteration: int
    x_fitness: float
    x_fitness_sd: float


Change = CampaignChange | IterationChange | TrialChange | RewalkChange


class Envelope(BaseModel):
    id: int = Field(description="the event's id: the SSE id, for Last-Event-ID and ?after=")
    campaign_id: int | None
    created_at: datetime


class CampaignEvent(CampaignChange, Envelope):
    pass


class IterationEvent(IterationChange, Envelope):
    pass


class TrialEvent(TrialChange, Envelope):
    pass


class RewalkEvent(RewalkChange, Envelope):
    pass


class LiveEvent(
    RootModel[
        Annotated[
            CampaignEvent | IterationEvent | TrialEvent | RewalkEvent,
            Field(discriminator="kind"),
        ]
    ]
):
    """One server-sent event's data (its SSE ``event:`` is ``kind``, its ``id:`` is ``id``)."""
