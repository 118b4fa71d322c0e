"""Operator scoring of real-robot trials: the queue per robot, entries, corrections, invalidation.

A scored trial is ``scored`` and not yet told to the engine: the engine refuses a second tell
with another value, so an iteration's fitnesses are told together when its last trial is scored
(one transaction, which also closes the iteration and queues the next). Until then a correction
replaces the score; afterwards it is recorded (audit trail) and rewrites no history.
Every entry carries an idempotency key: the same key again replays the answer, changing nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timedelta

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from backend.core.errors import BodyError, Conflict
from backend.db.enums import CampaignStatus, RobotKind, TrialStatus
from backend.db.models import Campaign, Iteration, Robot, Trial, TrialScore, User
from backend.db.types import utcnow
from backend.schemas.metrics import RealTrialMetrics
from backend.schemas.operator import Effect, InvalidIn, ScoreIn
from backend.schemas.spec import RealScoring
from backend.services import campaigns
from backend.services.events import emit_trial
from sim_worker.simulation.tasks import Task

QUEUE_ORDER = (
    Trial.campaign_id,
    Trial.iteration,
    Trial.run_key,
    Trial.policy_index,
    Trial.proposal,
    Trial.id,
)


class ScoringConflict(Conflict):
    """The trial's state does not allow this entry (409)."""


@dataclass(frozen=True)
class Submission:
    effect: Effect
    message: str
    trial: Trial
    iteration_closed: bool


def real_fitness(scoring: RealScoring, distance_m: float, stability: float, fell: bool) -> float:
    """The campaign's combination of distance and stability (docs/real-robot.md)."""
    return (
        scoring.distance_weight_per_m * distance_m
        + scoring.stability_weight * stability
        - (scoring.fall_penalty if fell else 0.0)
    )


def on_step(value: float, start: float, step: float) -> bool:
    """``value`` is ``start`` plus a whole number of ``step`` (to a float's rounding)."""
    steps = (value - start) / step
    return abs(steps - round(steps)) <= 1e-9 * max(1.0, abs(steps))


def scoring_of(campaign: Campaign) -> RealScoring:
    """The stored campaign's scoring, as it was accepted (not checked again: a campaign stored
    before a bound was tightened still reads; a fitness it cannot make finite is a 409)."""
    stored = campaign.spec.get("real") or {}
    return RealScoring.model_construct(**{**RealScoring().model_dump(), **stored})


def task_of(campaign: Campaign) -> Task:
    return Task.model_validate(campaign.spec["task"])


def describe_task(task: Task) -> str:
    """The task in the operator's words."""
    if task.kind == "line":
        return f"Walk straight for {task.duration_s:g} s (nominal {task.speed:g} m/s)."
    if task.kind == "turn":
        way = "counter-clockwise" if task.omega > 0 else "clockwise"
        return f"Turn on the spot {way} for {task.duration_s:g} s ({abs(task.omega):g} rad/s)."
    way = "counter-clockwise" if task.radius > 0 else "clockwise"
    return (
        f"Walk a circle of radius {abs(task.radius):g} m {way} for {task.duration_s:g} s "
        f"(nominal {task.speed:g} m/s)."
    )


# -- the queue -----------------------------------------------------------------------------------


def queue_of(session: Session, robot_id: int) -> list[Trial]:
    """The robot's trials awaiting an operator, in the order they are to be run."""
    return list(
        session.scalars(
            select(Trial)
            .join(Campaign, Campaign.id == Trial.campaign_id)
            .where(
                Campaign.robot_id == robot_id,
                Campaign.status == CampaignStatus.running,
                Trial.status == TrialStatus.awaiting_operator,
            )
            .order_by(*QUEUE_ORDER)
        )
    )


def next_trial(session: Session, robot_id: int) -> Trial | None:
    queue = queue_of(session, robot_id)
    return queue[0] if queue else None


def waiting_since(session: Session, trial: Trial) -> datetime:
    """When the trial became the one to run: its creation or the robot's last entry, if later."""
    campaign = session.get_one(Campaign, trial.campaign_id)
    last_entry = session.scalar(
        select(func.max(TrialScore.created_at))
        .join(Trial, Trial.id == TrialScore.trial_id)
        .join(Campaign, Campaign.id == Trial.campaign_id)
        .where(Campaign.robot_id == campaign.robot_id)
    )
    if last_entry is None:
        return trial.created_at
    return max(trial.created_at, last_entry)


def is_stale(session: Session, trial: Trial, stale_after: timedelta) -> bool:
    """The robot's next trial has waited longer than ``stale_after`` (flagged, never failed)."""
    if trial.status != TrialStatus.awaiting_operator:
        return False
    head = next_trial(session, _robot_id(session, trial))
    if head is None or head.id != trial.id:
        return False
    return utcnow() - waiting_since(session, trial) > stale_after


def scores_of(session: Session, trial_id: int) -> list[tuple[TrialScore, str]]:
    """The trial's audit trail, oldest first, with each entry's username."""
    rows = session.execute(
        select(TrialScore, User.username)
        .join(User, User.id == TrialScore.operator_id)
        .where(TrialScore.trial_id == trial_id)
        .order_by(TrialScore.id)
    )
    return [(score, username) for score, username in rows]


def robot_campaigns(session: Session, robot_id: int, limit: int = 5) -> list[Campaign]:
    """The robot's latest campaigns, newest first (why nothing waits: paused, finished...)."""
    return list(
        session.scalars(
            select(Campaign)
            .where(Campaign.robot_id == robot_id)
            .order_by(Campaign.id.desc())
            .limit(limit)
        )
    )


def last_scored(session: Session, robot_id: int) -> Trial | None:
    """The robot's trial that took the latest score (the one an operator may want to correct)."""
    return session.scalars(
        select(Trial)
        .join(TrialScore, TrialScore.trial_id == Trial.id)
        .join(Campaign, Campaign.id == Trial.campaign_id)
        .where(
            Campaign.robot_id == robot_id,
            TrialScore.invalid.is_(False),
            Trial.status.in_((TrialStatus.scored, TrialStatus.succeeded)),
        )
        .order_by(TrialScore.id.desc())
        .limit(1)
    ).first()


def last_run(session: Session, robot_id: int) -> Trial | None:
    """The robot's trial run last, scored or invalid (a correction runs nothing): the set the
    robot has loaded, from which the operator page marks what its next trial changes."""
    return session.scalars(
        select(Trial)
        .join(Campaign, Campaign.id == Trial.campaign_id)
        .where(
            Campaign.robot_id == robot_id,
            Trial.finished_at.is_not(None),
            Trial.status.in_((TrialStatus.scored, TrialStatus.succeeded, TrialStatus.invalidated)),
        )
        .order_by(Trial.finished_at.desc(), Trial.id.desc())
        .limit(1)
    ).first()


def n_policies(session: Session, trial: Trial) -> int:
    count = session.scalar(
        select(Iteration.n_policies).where(
            Iteration.campaign_id == trial.campaign_id,
            Iteration.run_key == trial.run_key,
            Iteration.iteration == trial.iteration,
        )
    )
    return int(count) if count is not None else trial.policy_index + 1


# -- entries -------------------------------------------------------------------------------------


def submit_score(
    session: Session, robot_id: int, trial_id: int, operator: User, entry: ScoreIn
) -> Submission:
    """Score the robot's next trial; the iteration's last score tells the engine and advances."""
    campaign, trial, replay = _lock(session, robot_id, trial_id, operator, entry)
    if replay is not None:
        return replay
    _require_next(session, campaign, trial, operator)
    fitness = _checked_fitness(campaign, entry)
    score = _add_score(session, trial, operator, entry, fitness)
    _set_score(trial, score, operator)
    trial.status = TrialStatus.scored
    trial.finished_at = utcnow()
    emit_trial(session, trial)
    closed = _tell_if_complete(session, campaign, trial)
    message = f"trial {trial.id} scored: fitness {fitness:.3f}"
    if closed and campaign.status == CampaignStatus.finished:
        message += (
            f"; iteration {trial.iteration} is complete and campaign #{campaign.id} is finished"
        )
    elif closed:
        message += f"; iteration {trial.iteration} is complete and the campaign advanced"
    return Submission("scored", message, trial, closed)


def invalidate(
    session: Session, robot_id: int, trial_id: int, operator: User, body: InvalidIn
) -> Submission:
    """The run did not measure the policy: the trial is invalidated and its policy run again."""
    campaign, trial, replay = _lock(session, robot_id, trial_id, operator, body)
    if replay is not None:
        return replay
    _require_next(session, campaign, trial, operator)
    session.add(
        TrialScore(
            trial_id=trial.id,
            operator_id=operator.id,
            idempotency_key=body.idempotency_key,
            invalid=True,
            fell=False,
            note=body.reason,
            applied=False,
        )
    )
    trial.status = TrialStatus.invalidated
    trial.error = f"invalidated by {operator.username}: {body.reason}"
    trial.finished_at = utcnow()
    emit_trial(session, trial)
    campaigns.propose_again(session, campaign, trial)
    message = f"trial {trial.id} invalidated; the same policy is queued again"
    return Submission("invalidated", message, trial, False)


def correct(
    session: Session, robot_id: int, trial_id: int, operator: User, entry: ScoreIn
) -> Submission:
    """Replace a score while its iteration is open; afterwards record it without effect."""
    campaign, trial, replay = _lock(session, robot_id, trial_id, operator, entry)
    if replay is not None:
        return replay
    if trial.status not in (TrialStatus.scored, TrialStatus.succeeded):
        raise ScoringConflict(f"trial {trial.id} has no score to correct; it is {trial.status}")
    fitness = _checked_fitness(campaign, entry)
    previous = _current_score(session, trial.id)
    score = _add_score(session, trial, operator, entry, fitness)
    if previous is not None:
        previous.superseded_by_id = score.id
    if trial.status == TrialStatus.succeeded:
        message = (
            f"correction of trial {trial.id} recorded; its iteration already advanced, so the "
            f"learning history keeps fitness {trial.fitness:.3f}"
        )
        return Submission("recorded_only", message, trial, False)
    _set_score(trial, score, operator)
    emit_trial(session, trial)
    return Submission(
        "corrected", f"trial {trial.id} corrected: fitness {fitness:.3f}", trial, False
    )


# -- helpers -------------------------------------------------------------------------------------


def _robot_id(session: Session, trial: Trial) -> int:
    robot_id = session.scalar(select(Campaign.robot_id).where(Campaign.id == trial.campaign_id))
    assert robot_id is not None
    return robot_id


def _lock(
    session: Session, robot_id: int, trial_id: int, operator: User, entry: ScoreIn | InvalidIn
) -> tuple[Campaign, Trial, Submission | None]:
    """The trial's campaign (locked first) and the trial, checked to be of this real robot, and
    the earlier answer when ``entry``'s idempotency key was already taken (None for a new key)."""
    robot = session.get(Robot, robot_id)
    if robot is None:
        raise LookupError(f"robot {robot_id} not found")
    campaign_id = session.scalar(select(Trial.campaign_id).where(Trial.id == trial_id))
    if campaign_id is None:
        raise LookupError(f"trial {trial_id} not found")
    campaign = campaigns.lock_campaign(session, campaign_id)
    trial = session.get_one(Trial, trial_id, with_for_update=True, populate_existing=True)
    if campaign.robot_kind != RobotKind.real or campaign.robot_id is None:
        raise ScoringConflict(f"trial {trial_id} is a simulated trial; workers score it")
    if campaign.robot_id != robot_id:
        owner = session.get_one(Robot, campaign.robot_id)
        raise ScoringConflict(
            f"trial {trial_id} belongs to robot {owner.name!r}, not {robot.name!r}"
        )
    return campaign, trial, _replay(session, trial, operator, entry.idempotency_key, _fields(entry))


EntryFields = tuple[float | None, float | None, bool, str]


def _fields(entry: ScoreIn | InvalidIn) -> EntryFields:
    if isinstance(entry, InvalidIn):
        return (None, None, False, entry.reason)
    return (entry.distance_m, entry.stability, entry.fell, entry.note)


def _replay(
    session: Session, trial: Trial, operator: User, key: str, fields: EntryFields
) -> Submission | None:
    """The answer to an entry already taken under ``key``, or None for a new key."""
    done = session.scalar(
        select(TrialScore).where(TrialScore.trial_id == trial.id, TrialScore.idempotency_key == key)
    )
    if done is None:
        return None
    taken = (done.distance_m, done.stability, done.fell, done.note)
    if done.operator_id != operator.id or taken != fields:
        raise ScoringConflict(
            f"idempotency key {key!r} was already used on trial {trial.id} for another entry"
        )
    return Submission(
        "replayed", f"entry {done.id} was already taken; nothing changed", trial, False
    )


def _require_next(session: Session, campaign: Campaign, trial: Trial, operator: User) -> None:
    """A new entry is only for the next trial of the robot, of a running campaign."""
    if trial.status in (TrialStatus.scored, TrialStatus.succeeded):
        score = _current_score(session, trial.id)
        who = session.get_one(User, score.operator_id).username if score else "someone"
        when = f" at {score.created_at:%H:%M:%S} UTC" if score else ""
        hint = "; send a correction to change it" if score and who == operator.username else ""
        raise ScoringConflict(f"trial {trial.id} was already scored by {who}{when}{hint}")
    if trial.status != TrialStatus.awaiting_operator:
        raise ScoringConflict(f"trial {trial.id} is {trial.status}; it takes no entry")
    if campaign.status != CampaignStatus.running:
        raise ScoringConflict(f"campaign {campaign.id} is {campaign.status}; resume it first")
    assert campaign.robot_id is not None
    head = next_trial(session, campaign.robot_id)
    if head is not None and head.id != trial.id:
        raise ScoringConflict(
            f"trial {trial.id} is not next on this robot; run trial {head.id} first"
        )


def _checked_fitness(campaign: Campaign, entry: ScoreIn) -> float:
    scoring = scoring_of(campaign)
    if entry.distance_m > scoring.max_distance_m:
        raise BodyError(
            ("distance_m",),
            f"{entry.distance_m:g} m is not plausible: at most {scoring.max_distance_m:g} m",
        )
    if not scoring.stability_min <= entry.stability <= scoring.stability_max:
        raise BodyError(
            ("stability",),
            f"must lie on the campaign's scale [{scoring.stability_min:g}, "
            f"{scoring.stability_max:g}]",
        )
    step = scoring.stability_step
    if step is not None and not on_step(entry.stability, scoring.stability_min, step):
        raise BodyError(
            ("stability",),
            f"must be a multiple of {step:g} from {scoring.stability_min:g} (the campaign's scale)",
        )
    fitness = real_fitness(scoring, entry.distance_m, entry.stability, entry.fell)
    if not math.isfinite(fitness):  # the spec's bounds make this impossible for new campaigns
        raise ScoringConflict(
            f"the campaign's scoring gives a non-finite fitness ({fitness}); fix its weights"
        )
    return fitness


def _current_score(session: Session, trial_id: int) -> TrialScore | None:
    return session.scalars(
        select(TrialScore)
        .where(TrialScore.trial_id == trial_id, TrialScore.invalid.is_(False))
        .order_by(TrialScore.id.desc())
        .limit(1)
    ).first()


def _add_score(
    session: Session, trial: Trial, operator: User, entry: ScoreIn, fitness: float
) -> TrialScore:
    score = TrialScore(
        trial_id=trial.id,
        operator_id=operator.id,
        idempotency_key=entry.idempotency_key,
        distance_m=entry.distance_m,
        stability=entry.stability,
        fell=entry.fell,
        invalid=False,
        note=entry.note,
        fitness=fitness,
        applied=False,
    )
    session.add(score)
    session.flush()
    return score


def _set_score(trial: Trial, score: TrialScore, operator: User) -> None:
    """The trial's fitness and metrics: the entry's raw values, who entered it and when."""
    assert None not in (score.fitness, score.distance_m, score.stability)
    trial.fitness = score.fitness
    trial.metrics = RealTrialMetrics(
        distance_m=score.distance_m,
        stability=score.stability,
        fell=score.fell,
        fitness=score.fitness,
        operator=operator.username,
        note=score.note,
        scored_at=score.created_at,
        score_id=score.id,
    ).model_dump(mode="json")


def _tell_if_complete(session: Session, campaign: Campaign, trial: Trial) -> bool:
    """Once every policy of the trial's iteration is scored, tell them all (closing it)."""
    asked = {
        p.index
        for p in campaigns.load_engine(session, campaign).ask()
        if (p.run_id, p.iteration) == (trial.run_key, trial.iteration)
    }
    scored = list(
        session.scalars(
            select(Trial)
            .where(
                Trial.campaign_id == campaign.id,
                Trial.run_key == trial.run_key,
                Trial.iteration == trial.iteration,
                Trial.status == TrialStatus.scored,
            )
            .order_by(Trial.policy_index)
        )
    )
    if {t.policy_index for t in scored} != asked:
        return False
    for row in scored:
        score = _current_score(session, row.id)
        assert score is not None
        score.applied = True
        row.status = TrialStatus.succeeded
        campaigns.record_fitness(session, campaign, row)
    return True
