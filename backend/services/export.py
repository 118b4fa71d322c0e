"""A campaign as JSON (everything, its outcome included) or CSV (one row per trial)."""

from __future__ import annotations

import csv
import io
from typing import Any

from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.core.errors import Conflict
from backend.db.models import Campaign, Iteration, Run, Trial
from backend.schemas.campaigns import CampaignOut, IterationOut, TrialOut
from backend.services.outcome import outcome_of, run_best_sets, run_out

TRIAL_COLUMNS = (
    "trial_id",
    "run_key",
    "iteration",
    "purpose",
    "policy_index",
    "proposal",
    "status",
    "attempts",
    "fitness",
    "on_bound",
)


def _trials(session: Session, campaign_id: int) -> list[Trial]:
    return list(
        session.scalars(select(Trial).where(Trial.campaign_id == campaign_id).order_by(Trial.id))
    )


def as_json(session: Session, campaign: Campaign) -> dict[str, Any]:
    runs = session.scalars(select(Run).where(Run.campaign_id == campaign.id).order_by(Run.run_key))
    iterations = session.scalars(
        select(Iteration)
        .where(Iteration.campaign_id == campaign.id)
        .order_by(Iteration.run_key, Iteration.iteration)
    )
    best = run_best_sets(session, campaign)
    try:
        kept: dict[str, Any] | None = outcome_of(session, campaign).model_dump(mode="json")
    except Conflict:
        kept = None
    return {
        "campaign": CampaignOut.model_validate(campaign).model_dump(mode="json"),
        "outcome": kept,
        "runs": [run_out(r, best.get(r.run_key)).model_dump(mode="json") for r in runs],
        "iterations": [IterationOut.model_validate(i).model_dump(mode="json") for i in iterations],
        "trials": [
            TrialOut.model_validate(t).model_dump(mode="json")
            for t in _trials(session, campaign.id)
        ],
    }


def as_csv(session: Session, campaign: Campaign) -> str:
    """Trial columns (``on_bound``: its learned parameters on a box edge, ``name:edge``), then one
    column per parameter value and per metric (sorted names)."""
    trials = _trials(session, campaign.id)
    spec = CampaignOut.model_validate(campaign).spec
    parameters = sorted({name for t in trials for name in t.values})
    metrics = sorted({name for t in trials for name in (t.metrics or {})})
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow([*TRIAL_COLUMNS, *parameters, *(f"metric_{m}" for m in metrics)])
    for t in trials:
        row: list[Any] = [
            t.id,
            t.run_key,
            t.iteration,
            t.purpose,
            t.policy_index,
            t.proposal,
            t.status,
            t.attempts,
            "" if t.fitness is None else repr(t.fitness),
            " ".join(f"{name}:{edge}" for name, edge in spec.on_bound(t.values).items()),
        ]
        row += [repr(t.values[p]) if p in t.values else "" for p in parameters]
        row += [_cell((t.metrics or {}).get(m)) for m in metrics]
        writer.writerow(row)
    return buffer.getvalue()


def _cell(value: object) -> str:
    return "" if value is None else repr(value) if isinstance(value, float) else str(value)
