"""Operator scoring of real-robot trials: each robot's queue, scores, invalid runs, corrections."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from datetime import timedelta
from typing import Annotated, TypeVar

from fastapi import APIRouter, Depends
from fastapi.responses import JSONResponse
from sqlalchemy import select
from sqlalchemy.orm import Session

from backend.api.deps import Operator, RobotId, SessionDep, SettingsDep, TrialId
from backend.db.enums import RobotKind, TrialStatus
from backend.db.models import Campaign, Robot, Trial, User
from backend.schemas.campaigns import RobotOut
from backend.schemas.operator import (
    InvalidIn,
    LoadedSet,
    OperatorTrialOut,
    ParameterFile,
    RobotCampaignOut,
    RobotQueueOut,
    ScoreIn,
    ScoreOut,
    SubmissionOut,
)
from backend.services import scoring

router = APIRouter(prefix="/api/operator", tags=["operator"])


def trial_out(session: Session, trial: Trial, stale_after: timedelta) -> OperatorTrialOut:
    campaign = session.get_one(Campaign, trial.campaign_id)
    if campaign.robot_kind != RobotKind.real or campaign.robot_id is None:
        raise LookupError(f"trial {trial.id} is not a real-robot trial")
    robot = session.get_one(Robot, campaign.robot_id)
    task = scoring.task_of(campaign)
    return OperatorTrialOut(
        id=trial.id,
        campaign_id=campaign.id,
        campaign_name=campaign.name,
        robot_id=robot.id,
        robot_name=robot.name,
        run_key=trial.run_key,
        iteration=trial.iteration,
        n_iter=campaign.n_iter,
        policy_index=trial.policy_index,
        position=trial.policy_index + 1,
        n_policies=scoring.n_policies(session, trial),
        proposal=trial.proposal,
        status=trial.status,
        parameters=dict(trial.values),
        task=task,
        task_text=scoring.describe_task(task),
        scoring=scoring.scoring_of(campaign),
        fitness=trial.fitness,
        waiting_since=scoring.waiting_since(session, trial),
        stale=scoring.is_stale(session, trial, stale_after),
        correction_rewrites_history=trial.status != TrialStatus.succeeded,
        scores=[
            ScoreOut.model_validate({**_columns(score), "operator": username})
            for score, username in scoring.scores_of(session, trial.id)
        ],
    )


def _columns(row: object) -> dict[str, object]:
    return {name: getattr(row, name) for name in ScoreOut.model_fields if name != "operator"}


def _stale_after(settings: SettingsDep) -> timedelta:
    return timedelta(seconds=settings.operator_stale_s)


def _queue_out(session: Session, robot: Robot, stale_after: timedelta) -> RobotQueueOut:
    queue = scoring.queue_of(session, robot.id)
    head = trial_out(session, queue[0], stale_after) if queue else None
    last = scoring.last_scored(session, robot.id)
    ran = scoring.last_run(session, robot.id)
    return RobotQueueOut(
        robot=RobotOut.model_validate(robot),
        waiting=len(queue),
        next_trial=head,
        campaigns=[
            RobotCampaignOut.model_validate(c, from_attributes=True)
            for c in scoring.robot_campaigns(session, robot.id)
        ],
        last_trial=trial_out(session, last, stale_after) if last is not None else None,
        on_robot=None
        if ran is None
        else LoadedSet(trial_id=ran.id, campaign_id=ran.campaign_id, parameters=dict(ran.values)),
    )


def _submission_out(
    session: Session, robot_id: int, done: scoring.Submission, stale_after: timedelta
) -> SubmissionOut:
    session.flush()
    head = scoring.next_trial(session, robot_id)
    return SubmissionOut(
        effect=done.effect,
        message=done.message,
        iteration_closed=done.iteration_closed,
        trial=trial_out(session, done.trial, stale_after),
        next_trial_id=head.id if head is not None else None,
    )


@router.get("/robots")
def list_queues(session: SessionDep, settings: SettingsDep, _: Operator) -> list[RobotQueueOut]:
    """Every robot in service (and a retired one while trials still wait) with its queue."""
    robots = session.scalars(select(Robot).order_by(Robot.name))
    queues = [_queue_out(session, robot, _stale_after(settings)) for robot in robots]
    return [q for q in queues if q.robot.retired_at is None or q.waiting > 0]


@router.get("/robots/{robot_id}/next")
def read_queue(
    robot_id: RobotId, session: SessionDep, settings: SettingsDep, _: Operator
) -> RobotQueueOut:
    """The robot's next trial (one at a time, in order) and how many wait."""
    robot = session.get(Robot, robot_id)
    if robot is None:
        raise LookupError(f"robot {robot_id} not found")
    return _queue_out(session, robot, _stale_after(settings))


@router.get("/stale")
def list_stale(session: SessionDep, settings: SettingsDep, _: Operator) -> list[OperatorTrialOut]:
    """Robots' next trials left waiting past ``operator_stale_s`` (flagged, never failed)."""
    stale_after = _stale_after(settings)
    heads = (
        scoring.next_trial(session, robot_id) for robot_id in session.scalars(select(Robot.id))
    )
    return [
        trial_out(session, head, stale_after)
        for head in heads
        if head is not None and scoring.is_stale(session, head, stale_after)
    ]


@router.get("/trials/{trial_id}")
def read_trial(
    trial_id: TrialId, session: SessionDep, settings: SettingsDep, _: Operator
) -> OperatorTrialOut:
    """A real-robot trial with its audit trail of entries."""
    trial = session.get(Trial, trial_id)
    if trial is None:
        raise LookupError(f"trial {trial_id} not found")
    return trial_out(session, trial, _stale_after(settings))


@router.get("/trials/{trial_id}/parameters.json")
def read_parameter_file(trial_id: TrialId, session: SessionDep, _: Operator) -> JSONResponse:
    """The parameter set in the form a robot-side script loads (a download)."""
    trial = session.get(Trial, trial_id)
    campaign = session.get(Campaign, trial.campaign_id) if trial is not None else None
    if trial is None or campaign is None or campaign.robot_id is None:
        raise LookupError(f"real-robot trial {trial_id} not found")
    robot = session.get_one(Robot, campaign.robot_id)
    body = ParameterFile(
        trial_id=trial.id,
        campaign_id=campaign.id,
        robot=robot.name,
        task=scoring.task_of(campaign),
        parameters=dict(trial.values),
    )
    return JSONResponse(
        body.model_dump(mode="json"),
        headers={"Content-Disposition": f'attachment; filename="trial-{trial.id}-parameters.json"'},
    )


Body = TypeVar("Body", ScoreIn, InvalidIn)
Change = Callable[[Session, int, int, User, Body], scoring.Submission]


@dataclass(frozen=True)
class _Entry:
    """An operator's entry on a robot's trial: the path's ids, the caller, the session."""

    session: Session
    robot_id: int
    trial_id: int
    user: User
    stale_after: timedelta

    def apply(self, change: Change[Body], body: Body) -> SubmissionOut:
        done = change(self.session, self.robot_id, self.trial_id, self.user, body)
        return _submission_out(self.session, self.robot_id, done, self.stale_after)


def _entry(
    robot_id: RobotId, trial_id: TrialId, session: SessionDep, settings: SettingsDep, user: Operator
) -> _Entry:
    return _Entry(session, robot_id, trial_id, user, _stale_after(settings))


EntryDep = Annotated[_Entry, Depends(_entry)]


@router.post("/robots/{robot_id}/trials/{trial_id}/score")
def score_trial(entry: ScoreIn, on: EntryDep) -> SubmissionOut:
    """Score the robot's next trial; the iteration's last score advances the campaign."""
    return on.apply(scoring.submit_score, entry)


@router.post("/robots/{robot_id}/trials/{trial_id}/invalidate")
def invalidate_trial(body: InvalidIn, on: EntryDep) -> SubmissionOut:
    """The run measured nothing (battery died, robot bumped): the same policy runs again."""
    return on.apply(scoring.invalidate, body)


@router.post("/robots/{robot_id}/trials/{trial_id}/correct")
def correct_trial(entry: ScoreIn, on: EntryDep) -> SubmissionOut:
    """Correct a score: replaces it while the iteration is open, else is recorded only."""
    return on.apply(scoring.correct, entry)
