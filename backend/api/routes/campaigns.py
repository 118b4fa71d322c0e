"""Campaigns: create from a spec, control, and read their runs, iterations and trials."""

from __future__ import annotations

import secrets
from dataclasses import asdict
from datetime import timedelta
from typing import Annotated, Literal

from fastapi import APIRouter, HTTPException, Query, Response, status
from fastapi.responses import JSONResponse, PlainTextResponse
from sqlalchemy import func, select

from backend.api.deps import (
    ID_BOUND,
    CampaignId,
    QueryIndex,
    QueryOffset,
    QueuePolicyDep,
    Scientist,
    SessionDep,
    Viewer,
)
from backend.api.url_values import URL_BOOLEAN, URL_INTEGER
from backend.db.enums import CampaignStatus, TrialPurpose, TrialStatus
from backend.db.models import Campaign, Iteration, Run, Trial
from backend.schemas.campaigns import (
    CampaignOut,
    CampaignPatch,
    EtaOut,
    IterationOut,
    LineageOut,
    OutcomeOut,
    RunOut,
    SizeOut,
    TrialOut,
    TrialPointOut,
)
from backend.schemas.spec import CampaignSpec
from backend.services import campaigns, estimate, export, outcome
from backend.services.events import last_event_id

router = APIRouter(prefix="/api/campaigns", tags=["campaigns"])
FRESH_SEEDS = 2**31 - 1  # a form's fresh seed: 1 .. 2^31 - 1, short enough to read and type

Action = Literal["start", "pause", "resume", "cancel"]
ACTIONS = {
    "start": campaigns.start,
    "pause": campaigns.pause,
    "resume": campaigns.resume,
    "cancel": campaigns.cancel,
}


TrialOrder = Literal["id", "-id", "-fitness"]
# The lists' cursor: rows created after the one of this id (a client's page's highest id); rows it
# already holds change through the live events, which carry their new state (docs/server.md).
AfterId = Annotated[
    int | None,
    Query(ge=0, lt=ID_BOUND, description="only rows whose id is greater (new since a page)"),
    URL_INTEGER,
]
TRIAL_ORDERS = {
    "id": (Trial.id,),
    "-id": (Trial.id.desc(),),
    "-fitness": (Trial.fitness.is_(None), Trial.fitness.desc(), Trial.id),
}


def get_campaign(session: SessionDep, campaign_id: int) -> Campaign:
    campaign = session.get(Campaign, campaign_id)
    if campaign is None:
        raise HTTPException(status.HTTP_404_NOT_FOUND, f"campaign {campaign_id} not found")
    return campaign


@router.get("/defaults")
def default_spec(_: Viewer) -> CampaignSpec:
    """A complete spec with every default filled in (the paper's section 6.1 PG set-up) and a
    fresh random seed (a spec sent without one gets seed 1)."""
    return CampaignSpec(
        name="PG, paper section 6.1", algorithm="pg", seed=1 + secrets.randbelow(FRESH_SEEDS)
    )


@router.post("/estimate")
def estimate_size(
    spec: CampaignSpec, session: SessionDep, policy: QueuePolicyDep, _: Viewer
) -> SizeOut:
    """How many trials ``spec`` makes and about how long they take on the workers connected
    (the create form's line); stores nothing."""
    return SizeOut(**asdict(estimate.size_of(session, spec, timedelta(seconds=policy.lease_s))))


@router.get("/eta")
def list_etas(session: SessionDep, policy: QueuePolicyDep, _: Viewer) -> list[EtaOut]:
    """The ETA of every running campaign (the list's column)."""
    running = session.scalars(select(Campaign).where(Campaign.status == CampaignStatus.running))
    return [_eta(session, c, policy.lease_s) for c in running]


def _eta(session: SessionDep, campaign: Campaign, lease_s: float) -> EtaOut:
    eta = estimate.campaign_eta(session, campaign, timedelta(seconds=lease_s))
    return EtaOut(campaign_id=campaign.id, **asdict(eta))


@router.post("", status_code=status.HTTP_201_CREATED)
def create_campaign(
    spec: CampaignSpec,
    session: SessionDep,
    user: Scientist,
    start: Annotated[bool, Query(description="start it at once"), URL_BOOLEAN] = False,
    study_id: Annotated[
        int | None, Query(ge=1, lt=ID_BOUND, description="the study it is in"), URL_INTEGER
    ] = None,
    parent_id: Annotated[
        int | None,
        Query(ge=1, lt=ID_BOUND, description="the campaign it is branched from"),
        URL_INTEGER,
    ] = None,
) -> CampaignOut:
    campaign = campaigns.create_from_spec(session, spec, user.id, study_id, parent_id)
    if start:
        campaigns.start(session, campaign)
    return CampaignOut.model_validate(campaign)


@router.get("")
def list_campaigns(
    session: SessionDep,
    _: Viewer,
    archived: Annotated[
        bool, Query(description="also the archived campaigns"), URL_BOOLEAN
    ] = False,
) -> list[CampaignOut]:
    query = select(Campaign).order_by(Campaign.id.desc())
    if not archived:
        query = query.where(Campaign.archived_at.is_(None))
    return [CampaignOut.model_validate(c) for c in session.scalars(query)]


@router.get("/{campaign_id}")
def read_campaign(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> CampaignOut:
    return CampaignOut.model_validate(get_campaign(session, campaign_id))


@router.patch("/{campaign_id}")
def update_campaign(
    campaign_id: CampaignId, body: CampaignPatch, session: SessionDep, _: Scientist
) -> CampaignOut:
    """Rename, annotate, tag, archive (or bring back), or move to a study (null: out of it)."""
    campaign = campaigns.lock_campaign(session, get_campaign(session, campaign_id).id)
    campaigns.edit(session, campaign, body)
    return CampaignOut.model_validate(campaign)


@router.get("/{campaign_id}/lineage")
def read_lineage(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> LineageOut:
    """The campaign it was branched or handed off from, and those made from it."""
    return campaigns.lineage(session, get_campaign(session, campaign_id))


@router.post("/{campaign_id}/{action}")
def control_campaign(
    campaign_id: CampaignId, action: Action, session: SessionDep, _: Scientist
) -> CampaignOut:
    """start, pause, resume or cancel; 409 when the campaign's state does not allow it."""
    get_campaign(session, campaign_id)
    campaign = campaigns.lock_campaign(session, campaign_id)
    ACTIONS[action](session, campaign)
    return CampaignOut.model_validate(campaign)


@router.get("/{campaign_id}/eta")
def read_eta(
    campaign_id: CampaignId, session: SessionDep, policy: QueuePolicyDep, _: Viewer
) -> EtaOut:
    """When the campaign should finish (its own measured trials, the workers connected)."""
    return _eta(session, get_campaign(session, campaign_id), policy.lease_s)


@router.get("/{campaign_id}/runs")
def list_runs(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> list[RunOut]:
    campaign = get_campaign(session, campaign_id)
    rows = session.scalars(select(Run).where(Run.campaign_id == campaign_id).order_by(Run.run_key))
    best = outcome.run_best_sets(session, campaign)
    return [outcome.run_out(r, best.get(r.run_key)) for r in rows]


@router.get("/{campaign_id}/outcome")
def read_outcome(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> OutcomeOut:
    """The parameter set to put on the robot: the best re-walked X^i, or without re-walks the
    final X^i (the rule is docs/learning.md's); 409 before the campaign has one."""
    return outcome.outcome_of(session, get_campaign(session, campaign_id))


@router.get("/{campaign_id}/outcome.json")
def download_outcome(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> JSONResponse:
    """The outcome as a file (a download)."""
    body = outcome.outcome_of(session, get_campaign(session, campaign_id))
    disposition = f'attachment; filename="campaign-{campaign_id}-outcome.json"'
    return JSONResponse(body.model_dump(mode="json"), headers={"Content-Disposition": disposition})


def _event_cursor(session: SessionDep, response: Response) -> None:
    """X-Last-Event-Id: the last event before the rows were read; the campaign's events after it
    (``/events?after=``) hold every change the rows may lack."""
    response.headers["X-Last-Event-Id"] = str(last_event_id(session))


@router.get("/{campaign_id}/iterations")
def list_iterations(
    campaign_id: CampaignId,
    response: Response,
    session: SessionDep,
    _: Viewer,
    run_key: QueryIndex = None,
    after: AfterId = None,
) -> list[IterationOut]:
    """The campaign's iterations by run and number (opened ones too)."""
    get_campaign(session, campaign_id)
    _event_cursor(session, response)
    query = select(Iteration).where(Iteration.campaign_id == campaign_id)
    if run_key is not None:
        query = query.where(Iteration.run_key == run_key)
    if after is not None:
        query = query.where(Iteration.id > after)
    rows = session.scalars(query.order_by(Iteration.run_key, Iteration.iteration))
    return [IterationOut.model_validate(i) for i in rows]


@router.get("/{campaign_id}/trials")
def list_trials(
    campaign_id: CampaignId,
    response: Response,
    session: SessionDep,
    _: Viewer,
    run_key: QueryIndex = None,
    iteration: QueryIndex = None,
    trial_status: TrialStatus | None = Query(default=None, alias="status"),
    purpose: Literal["policy", "rewalk"] | None = Query(
        default=None, description="policy trials only, or re-walks of X^i only"
    ),
    limit: Annotated[int, Query(ge=1, le=10_000), URL_INTEGER] = 1000,
    offset: QueryOffset = 0,
    after: AfterId = None,
    order: TrialOrder = Query(
        default="id", description="id (oldest first), -id (newest first), -fitness (best first)"
    ),
) -> list[TrialOut]:
    """One page of the campaign's trials; X-Total-Count says how many match in all."""
    get_campaign(session, campaign_id)
    _event_cursor(session, response)
    query = select(Trial).where(Trial.campaign_id == campaign_id)
    if run_key is not None:
        query = query.where(Trial.run_key == run_key)
    if iteration is not None:
        query = query.where(Trial.iteration == iteration)
    if trial_status is not None:
        query = query.where(Trial.status == trial_status)
    if purpose is not None:
        query = query.where(Trial.purpose == purpose)
    if after is not None:
        query = query.where(Trial.id > after)
    total = session.scalar(select(func.count()).select_from(query.subquery()))
    response.headers["X-Total-Count"] = str(total)
    rows = session.scalars(query.order_by(*TRIAL_ORDERS[order]).limit(limit).offset(offset))
    return [TrialOut.model_validate(t) for t in rows]


@router.get("/{campaign_id}/trial-points")
def list_trial_points(
    campaign_id: CampaignId,
    response: Response,
    session: SessionDep,
    _: Viewer,
    after: AfterId = None,
) -> list[TrialPointOut]:
    """Every policy trial of the campaign as a scatter point, oldest first (a campaign's
    thousands in one light read; the trials list has the whole rows)."""
    get_campaign(session, campaign_id)
    _event_cursor(session, response)
    fell = Trial.metrics["fell"].as_boolean()  # read in the database, not from each row's JSON
    fields = (Trial.id, Trial.run_key, Trial.iteration, Trial.policy_index, Trial.fitness, fell)
    query = select(*fields).where(
        Trial.campaign_id == campaign_id, Trial.purpose == TrialPurpose.policy
    )
    if after is not None:
        query = query.where(Trial.id > after)
    # The columns have the model's types: thousands of points built without validating each.
    return [
        TrialPointOut.model_construct(
            id=id_, run_key=run, iteration=it, policy_index=k, fitness=f, fell=bool(fell)
        )
        for id_, run, it, k, f, fell in session.execute(query.order_by(Trial.id))
    ]


@router.get("/{campaign_id}/export.json")
def export_json(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> JSONResponse:
    """The campaign, its runs, iterations (with reports) and trials."""
    data = export.as_json(session, get_campaign(session, campaign_id))
    disposition = f'attachment; filename="campaign-{campaign_id}.json"'
    return JSONResponse(data, headers={"Content-Disposition": disposition})


class CsvResponse(PlainTextResponse):
    media_type = "text/csv"


@router.get("/{campaign_id}/export.csv", response_class=CsvResponse)
def export_csv(campaign_id: CampaignId, session: SessionDep, _: Viewer) -> CsvResponse:
    """One row per trial: ids, status, fitness, parameter values and metrics."""
    text = export.as_csv(session, get_campaign(session, campaign_id))
    disposition = f'attachment; filename="campaign-{campaign_id}.csv"'
    return CsvResponse(text, headers={"Content-Disposition": disposition})
