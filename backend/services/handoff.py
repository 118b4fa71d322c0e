"""Sim-to-real hand-off (section 6.2): a real-robot campaign made from a finished simulated one.

It starts from the source's best set (its best re-walked X^i, or the chosen run's;
backend/services/outcome.py), learns the parameters that run kept relevant at its last iteration
(or a chosen subset), and splits chosen parameters into ``<name>_left`` and
``<name>_right`` copies with the same box and eps (real motors answer unevenly).
"""

from __future__ import annotations

from pydantic import ValidationError
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.core.errors import BodyError, Conflict
from backend.db.enums import CampaignStatus, IterationStatus, RobotKind
from backend.db.models import Campaign, Iteration, Robot, Run
from backend.schemas.robots import HandoffIn
from backend.schemas.spec import CampaignSpec, ParameterIn
from backend.services import campaigns
from backend.services.outcome import BestSet, campaign_best_set
from sim_worker.simulation.gait import PARAMETERS_BY_NAME


class HandoffConflict(Conflict):
    """The source campaign cannot be handed off (409)."""


def source_set(session: Session, source: Campaign, run_key: int | None) -> tuple[Run, BestSet]:
    """The best set of a finished simulated campaign (of its run ``run_key``, if given)."""
    if source.robot_kind != RobotKind.simulated:
        raise HandoffConflict(f"campaign {source.id} is not a simulated campaign")
    if source.status != CampaignStatus.finished:
        raise HandoffConflict(f"campaign {source.id} is {source.status}; hand off a finished one")
    best = campaign_best_set(session, source, run_key)
    if best is None and run_key is not None:
        raise BodyError(("run_key",), f"campaign {source.id} has no run {run_key} with a best set")
    if best is None:
        raise HandoffConflict(f"campaign {source.id} has no best set")
    run = session.scalar(
        select(Run).where(Run.campaign_id == source.id, Run.run_key == best.run_key)
    )
    assert run is not None
    return run, best


def relevant_at_end(session: Session, run: Run) -> list[str]:
    """J^i of the run's last closed iteration: the parameters it kept relevant."""
    report = session.scalars(
        select(Iteration.report)
        .where(
            Iteration.campaign_id == run.campaign_id,
            Iteration.run_key == run.run_key,
            Iteration.status == IterationStatus.closed,
        )
        .order_by(Iteration.iteration.desc())
        .limit(1)
    ).first()
    assert report is not None
    return list(report["relevant"])


def real_parameters(
    source: list[ParameterIn], best: dict[str, float], learn: list[str], split: list[str]
) -> list[ParameterIn]:
    """The source's parameters at ``best``, learned where named in ``learn``, split as asked."""
    names = [p.name for p in source]
    _check_names("learn", learn, names)
    _check_names("split", split, names)
    for index, name in enumerate(split):
        if name not in PARAMETERS_BY_NAME:
            raise BodyError(("split", index), f"{name!r} is already one side of a split")
    out: list[ParameterIn] = []
    for p in source:
        assert p.lower is not None and p.upper is not None
        value = min(max(best[p.name], p.lower), p.upper)
        sides = (f"{p.name}_left", f"{p.name}_right") if p.name in split else (p.name,)
        out.extend(
            ParameterIn(
                name=side,
                lower=p.lower,
                upper=p.upper,
                initial=value,
                eps=p.eps,
                learned=p.name in learn,
            )
            for side in sides
        )
    return out


def handoff_name(algorithm: str, robot: Robot, source: Campaign, run: Run) -> str:
    """Named from what it runs (its own algorithm, on the robot), then where it starts:
    "PG on Nao-34, from campaign #12 (PGPR, paper section 6.1)"."""
    origin = source.name + (f", run {run.name}" if run.run_key != 0 else "")
    return f"{algorithm.upper()} on {robot.name}, from campaign #{source.id} ({origin})"


def handoff_spec(session: Session, robot: Robot, body: HandoffIn) -> CampaignSpec:
    """The spec of the real campaign ``body`` asks for (the preview, and what is created)."""
    if robot.retired_at is not None:
        raise HandoffConflict(f"robot {robot.name!r} is retired")
    source = session.get(Campaign, body.source_campaign_id)
    if source is None:
        raise LookupError(f"campaign {body.source_campaign_id} not found")  # an unknown id: 404
    run, best = source_set(session, source, body.run_key)
    learn = body.learn if body.learn is not None else relevant_at_end(session, run)
    if not learn:
        raise BodyError(("learn",), f"run {run.name!r} kept no parameter relevant; name some")
    try:
        source_spec = CampaignSpec.model_validate(source.spec)
    except ValidationError as error:  # stored before a rule was tightened
        raise HandoffConflict(
            f"campaign {source.id}'s spec breaks today's rules ({error.error_count()} errors); "
            "make a new campaign"
        ) from None
    return CampaignSpec(
        name=body.name or handoff_name(body.algorithm, robot, source, run),
        algorithm=body.algorithm,
        parameters=real_parameters(
            source_spec.complete_parameters(), best.parameters, learn, body.split
        ),
        eta=body.eta,
        eta_mode=source_spec.eta_mode,
        Lambda=body.Lambda,
        n_iter=body.n_iter,
        **body.model_dump(include={"relevance", "T_r", "null_quantile"}, exclude_none=True),
        null_draws=source_spec.null_draws,
        PR_start=source_spec.PR_start,
        forgetting=source_spec.forgetting,
        task=body.task,
        weights=source_spec.weights,
        seed=body.seed,
        robot_kind="real",
        robot_name=robot.name,
        real=body.real,
    )


def create_real_campaign(
    session: Session, robot: Robot, body: HandoffIn, owner_id: int
) -> Campaign:
    """A draft (or started) real-robot campaign for ``robot`` from ``body.source_campaign_id``."""
    spec = handoff_spec(session, robot, body)
    campaign = campaigns.create_from_spec(
        session, spec, owner_id, parent_id=body.source_campaign_id
    )
    if body.start:
        campaigns.start(session, campaign)
    return campaign


def _check_names(field: str, chosen: list[str], known: list[str]) -> None:
    if len(set(chosen)) != len(chosen):
        raise BodyError((field,), "names a parameter twice")
    for index, name in enumerate(chosen):
        if name not in known:
            raise BodyError((field, index), f"{name!r} is not a parameter of the source campaign")
