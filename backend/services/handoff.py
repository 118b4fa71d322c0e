"""Sim-to-real hand-off (section 6.2): a real-robot campaign made from a finished simulated one.

It starts from the chosen run's best parameters, learns the parameters that run kept relevant at
its last iteration (or a chosen subset), and splits chosen parameters into ``<name>_left`` and
``<name>_right`` copies with the same box and eps (real motors answer unevenly).
"""

from __future__ import annotations

from pydantic import ValidationError
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.db.enums import CampaignStatus, IterationStatus, RobotKind
from backend.db.models import Campaign, Iteration, Robot, Run
from backend.schemas.robots import HandoffIn
from backend.schemas.spec import CampaignSpec, ParameterIn
from backend.services import campaigns
from backend.services.errors import BodyError, Conflict
from sim_worker.gait import PARAMETERS_BY_NAME


class HandoffConflict(Conflict):
    """The source campaign cannot be handed off (409)."""


def source_run(session: Session, source: Campaign, run_key: int | None) -> Run:
    """The chosen run of a finished simulated campaign, or its best one."""
    if source.robot_kind != RobotKind.simulated:
        raise HandoffConflict(f"campaign {source.id} is not a simulated campaign")
    if source.status != CampaignStatus.finished:
        raise HandoffConflict(f"campaign {source.id} is {source.status}; hand off a finished one")
    query = select(Run).where(Run.campaign_id == source.id, Run.best_values.is_not(None))
    if run_key is not None:
        run = session.scalar(query.where(Run.run_key == run_key))
        if run is None:
            raise BodyError(("run_key",), f"campaign {source.id} has no finished run {run_key}")
        return run
    run = session.scalars(query.order_by(Run.best_fitness.desc(), Run.run_key)).first()
    if run is None:
        raise HandoffConflict(f"campaign {source.id} has no run with a best policy")
    return run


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
    run = source_run(session, source, body.run_key)
    assert run.best_values is not None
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
            source_spec.complete_parameters(), dict(run.best_values), learn, body.split
        ),
        eta=body.eta,
        eta_mode=source_spec.eta_mode,
        Lambda=body.Lambda,
        n_iter=body.n_iter,
        T_r=source_spec.T_r,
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
    campaign = campaigns.create_from_spec(session, handoff_spec(session, robot, body), owner_id)
    if body.start:
        campaigns.start(session, campaign)
    return campaign


def _check_names(field: str, chosen: list[str], known: list[str]) -> None:
    if len(set(chosen)) != len(chosen):
        raise BodyError((field,), "names a parameter twice")
    for index, name in enumerate(chosen):
        if name not in known:
            raise BodyError((field, index), f"{name!r} is not a parameter of the source campaign")
