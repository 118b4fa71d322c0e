"""Campaigns: the optimiser <-> database bridge.

The campaign's optimiser (backend.engine's `Optimizer`, the PG/PGPR engine unless its stored state
names another) is only driven through that protocol. Every finished trial's fitness enters the
campaign through `record_fitness`, whoever took it (the queue, the operator's scores, recovery).
Every change to a campaign's learning state happens with its row locked (FOR UPDATE on
PostgreSQL; SQLite transactions are serialised by BEGIN IMMEDIATE), the campaign row always first,
so telling a fitness, closing the iteration, recording its report and queueing the next
iteration's trials are one transaction.
"""

from __future__ import annotations

import hashlib
from collections import defaultdict
from dataclasses import dataclass
from statistics import fmean, pstdev

from sqlalchemy import and_, or_, select, update
from sqlalchemy.orm import Session

from backend.core.errors import Conflict
from backend.db.enums import (
    OPEN_TRIAL_STATUSES,
    AttemptOutcome,
    CampaignStatus,
    IterationStatus,
    RobotKind,
    TrialPurpose,
    TrialStatus,
)
from backend.db.models import Campaign, Iteration, Robot, Run, Study, Trial, TrialAttempt
from backend.db.types import utcnow
from backend.engine import (
    DEFAULT_OPTIMIZER,
    EngineSpec,
    IterationReport,
    Optimizer,
    Policy,
    RunInfo,
    optimizer_class,
    restore,
)
from backend.schemas.campaigns import CampaignPatch, LineageLink, LineageOut
from backend.schemas.events import CampaignChange, RewalkChange
from backend.schemas.spec import CampaignSpec, SpecError, rewalk_count
from backend.services.events import emit, emit_iteration, emit_trial

PolicyKey = tuple[int, int, int]  # (run, iteration, policy index)


class CampaignConflict(Conflict):
    """The campaign's state does not allow this (maps to 409)."""


def trial_seed(
    campaign_seed: int,
    run_key: int,
    iteration: int,
    index: int,
    purpose: TrialPurpose | str = TrialPurpose.policy,
) -> int:
    """The simulation seed of a policy (or of a re-walk of X^i, from a stream of its own that
    the learner never sees; or of another named stream, such as the reproduction report's own
    walks): the same for every attempt and every proposal."""
    prefix = "" if purpose == TrialPurpose.policy else f"{purpose}/"
    text = f"{prefix}{campaign_seed}/{run_key}/{iteration}/{index}".encode()
    return int.from_bytes(hashlib.blake2b(text, digest_size=8).digest(), "big") >> 33


def lock_campaign(session: Session, campaign_id: int) -> Campaign:
    campaign = session.get(Campaign, campaign_id, with_for_update=True, populate_existing=True)
    if campaign is None:
        raise LookupError(f"campaign {campaign_id} not found")
    return campaign


def load_engine(session: Session, campaign: Campaign) -> Optimizer:
    """The campaign's optimiser as an uninterrupted run has it now: its snapshot (the state
    saved when its last iteration closed, or at creation), then the fitnesses of each open
    iteration's counted trials told again, from the trials table, in policy order. The trials
    are the one record of every fitness; the snapshot holds only what they do not give (the
    runs' X, J, relevance sums, best policy...)."""
    assert campaign.engine_state is not None
    engine = restore(campaign.engine_state)
    current = {run.run_id: run.iteration + 1 for run in engine.runs if not run.finished}
    if not current:
        return engine
    rows = session.execute(
        select(Trial.run_key, Trial.iteration, Trial.policy_index, Trial.fitness)
        .where(
            Trial.campaign_id == campaign.id,
            Trial.purpose == TrialPurpose.policy,
            Trial.counted.is_(True),
            or_(*(and_(Trial.run_key == r, Trial.iteration == i) for r, i in current.items())),
        )
        .order_by(Trial.run_key, Trial.iteration, Trial.policy_index, Trial.id)
    )
    for run_key, iteration, index, fitness in rows:
        assert fitness is not None
        engine.tell(run_key, iteration, index, fitness)
    return engine


def save_snapshot(campaign: Campaign, engine: Optimizer) -> None:
    """Store what the trials cannot give back: the optimiser's state, when an iteration closes
    (and at creation); a result that closes nothing writes no state."""
    campaign.engine_state = engine.state()


def create_campaign(
    session: Session,
    *,
    name: str,
    spec_json: dict[str, object],
    engine_spec: EngineSpec,
    seed: int,
    robot_kind: RobotKind,
    robot_id: int | None,
    owner_id: int,
    optimizer: str = DEFAULT_OPTIMIZER,
) -> Campaign:
    """A draft campaign with the initial state of its optimiser (a registered name; PG/PGPR by
    default), ``engine_spec`` already validated."""
    engine = optimizer_class(optimizer).create(engine_spec, seed)
    campaign = Campaign(
        name=name,
        status=CampaignStatus.draft,
        algorithm=engine_spec.algorithm,
        robot_kind=robot_kind,
        robot_id=robot_id,
        seed=seed,
        spec=spec_json,
        owner_id=owner_id,
        experiments=0,
        iteration=0,
    )
    save_snapshot(campaign, engine)
    session.add(campaign)
    session.flush()
    _sync_runs(session, campaign, engine)
    emit(session, campaign.id, CampaignChange(status=campaign.status))
    return campaign


def create_from_spec(
    session: Session,
    spec: CampaignSpec,
    owner_id: int,
    study_id: int | None = None,
    parent_id: int | None = None,
) -> Campaign:
    """Validate a spec against the engine's rules and the robot registry; make a draft (in the
    study ``study_id``, branched or handed off from ``parent_id``, if given)."""
    engine_spec = spec.engine_spec()
    if study_id is not None and session.get(Study, study_id) is None:
        raise SpecError(("study_id",), f"no study {study_id}")
    if parent_id is not None and session.get(Campaign, parent_id) is None:
        raise SpecError(("parent_id",), f"no campaign {parent_id}")
    robot_id = None
    if spec.robot_kind == RobotKind.real:
        robot = session.scalar(select(Robot).where(Robot.name == spec.robot_name))
        if robot is None:
            raise SpecError(("robot_name",), f"no robot named {spec.robot_name!r} is registered")
        if robot.retired_at is not None:
            raise SpecError(("robot_name",), f"robot {robot.name!r} is retired")
        robot_id = robot.id
    campaign = create_campaign(
        session,
        name=spec.name,
        spec_json=spec.model_dump(mode="json"),
        engine_spec=engine_spec,
        seed=spec.seed,
        robot_kind=RobotKind(spec.robot_kind),
        robot_id=robot_id,
        owner_id=owner_id,
    )
    campaign.study_id = study_id
    campaign.parent_id = parent_id
    return campaign


def edit(session: Session, campaign: Campaign, change: CampaignPatch) -> None:
    """Housekeeping (CampaignPatch): only the fields given change; archiving keeps everything."""
    given = change.model_fields_set
    if (
        "study_id" in given
        and change.study_id is not None
        and session.get(Study, change.study_id) is None
    ):
        raise SpecError(("study_id",), f"no study {change.study_id}")
    if "study_id" in given:
        campaign.study_id = change.study_id
    if change.name is not None:
        campaign.name = change.name
    if change.notes is not None:
        campaign.notes = change.notes
    if change.tags is not None:
        campaign.tags = list(dict.fromkeys(change.tags))  # each once, in the order given
    if change.archived is not None:
        campaign.archived_at = (campaign.archived_at or utcnow()) if change.archived else None


def lineage(session: Session, campaign: Campaign) -> LineageOut:
    """The parent and the children of a campaign; a real child of a simulated parent is a
    hand-off, any other a branch."""

    def link(child: Campaign, parent: Campaign) -> LineageLink:
        handoff = parent.robot_kind == RobotKind.simulated and child.robot_kind == RobotKind.real
        return LineageLink(id=child.id, name=child.name, kind="handoff" if handoff else "branch")

    parent = session.get(Campaign, campaign.parent_id) if campaign.parent_id else None
    children = session.scalars(
        select(Campaign).where(Campaign.parent_id == campaign.id).order_by(Campaign.id)
    )
    return LineageOut(
        parent=link(campaign, parent).model_copy(update={"id": parent.id, "name": parent.name})
        if parent is not None
        else None,
        children=[link(child, campaign) for child in children],
    )


def _set_status(
    session: Session, campaign: Campaign, status: CampaignStatus, reason: str | None = None
) -> None:
    campaign.status = status
    campaign.status_reason = reason
    emit(session, campaign.id, CampaignChange(status=status, reason=reason))


def start(session: Session, campaign: Campaign) -> None:
    if campaign.status != CampaignStatus.draft:
        raise CampaignConflict(f"only a draft campaign can be started; it is {campaign.status}")
    campaign.started_at = utcnow()
    _set_status(session, campaign, CampaignStatus.running)
    engine = load_engine(session, campaign)
    initial = {p.name: p.initial for p in engine.spec.parameters}
    for run in engine.runs:
        _queue_rewalks(session, campaign, run.run_id, 0, initial)
    advance(session, campaign, engine)


def pause(session: Session, campaign: Campaign, reason: str | None = None) -> None:
    if campaign.status != CampaignStatus.running:
        raise CampaignConflict(f"only a running campaign can be paused; it is {campaign.status}")
    _set_status(session, campaign, CampaignStatus.paused, reason)


def resume(session: Session, campaign: Campaign) -> None:
    """Run again; a policy whose trials all failed gets a fresh trial."""
    if campaign.status != CampaignStatus.paused:
        raise CampaignConflict(f"only a paused campaign can be resumed; it is {campaign.status}")
    _set_status(session, campaign, CampaignStatus.running)
    engine = load_engine(session, campaign)
    live = _live_policy_keys(session, campaign.id)
    for policy in engine.ask():
        if _key(policy) not in live:
            _propose(session, campaign, engine, _key(policy))
    for failed in _rewalks_without_live_trial(session, campaign.id):
        _propose_rewalk(session, failed)


def cancel(session: Session, campaign: Campaign) -> None:
    if campaign.status in (CampaignStatus.finished, CampaignStatus.cancelled):
        raise CampaignConflict(f"the campaign is already {campaign.status}")
    open_trials = select(Trial.id).where(
        Trial.campaign_id == campaign.id, Trial.status.in_(OPEN_TRIAL_STATUSES)
    )
    session.execute(
        update(TrialAttempt)
        .where(
            TrialAttempt.trial_id.in_(open_trials),
            TrialAttempt.outcome == AttemptOutcome.running,
        )
        .values(outcome=AttemptOutcome.released, ended_at=utcnow())
    )
    session.execute(
        update(Trial)
        .where(Trial.campaign_id == campaign.id, Trial.status.in_(OPEN_TRIAL_STATUSES))
        .values(status=TrialStatus.cancelled, lease_id=None, lease_expires_at=None)
    )
    campaign.finished_at = utcnow()
    _set_status(session, campaign, CampaignStatus.cancelled)


def record_fitness(session: Session, campaign: Campaign, trial: Trial) -> None:
    """Take a succeeded trial's fitness into its campaign, the one way in: count it once, tell
    the optimiser (a re-walk is recorded apart and never told), keep the best single walk,
    emit the trial's event, advance."""
    assert trial.fitness is not None and not trial.counted
    assert trial.status == TrialStatus.succeeded
    engine = load_engine(session, campaign)
    before = _Asked.of(engine)
    trial.counted = True
    if trial.purpose == TrialPurpose.rewalk:
        _record_rewalk(session, campaign, trial)
    else:
        engine.tell(trial.run_key, trial.iteration, trial.policy_index, trial.fitness)
        campaign.experiments += 1
        if campaign.best_walk_fitness is None or trial.fitness > campaign.best_walk_fitness:
            campaign.best_walk_fitness = trial.fitness
    emit_trial(session, trial)
    advance(session, campaign, engine, before)


@dataclass(frozen=True)
class _Asked:
    """What the database mirrors of an optimiser: its runs and the policies it asks for."""

    runs: tuple[RunInfo, ...]
    policies: frozenset[PolicyKey]

    @classmethod
    def of(cls, engine: Optimizer) -> _Asked:
        return cls(tuple(engine.runs), frozenset(_key(p) for p in engine.ask()))

    def covers(self, now: _Asked) -> bool:
        """Whether the database needs nothing more for ``now``: the same runs, and no policy
        asked that was not asked before (a tell only takes policies away)."""
        return self.runs == now.runs and now.policies <= self.policies


def advance(
    session: Session, campaign: Campaign, engine: Optimizer, before: _Asked | None = None
) -> list[IterationReport]:
    """Close complete iterations, store their reports, queue what the engine asks; save the
    optimiser's snapshot when an iteration closed.

    With ``before`` (the runs and asked policies already in the database), a step that closes
    nothing, changes no run and asks for no new policy skips the runs' sync and the queueing
    (most results): such a result writes its trial row and the campaign's counters only."""
    reports = engine.step()
    changed = before is None or bool(reports) or not before.covers(_Asked.of(engine))
    if changed:
        _sync_runs(session, campaign, engine)
    for report in reports:
        _close_iteration(session, campaign, report)
        _queue_rewalks(session, campaign, report.run_id, report.iteration, report.x_after)
    if (
        not _finish_if_done(session, campaign, engine)
        and changed
        and campaign.status in (CampaignStatus.running, CampaignStatus.paused)
    ):
        _queue_new_policies(session, campaign, engine.ask())
    if reports:
        save_snapshot(campaign, engine)
    return reports


def _finish_if_done(session: Session, campaign: Campaign, engine: Optimizer) -> bool:
    """Finish the campaign once the optimiser has finished and every re-walk is counted."""
    if not engine.finished or campaign.status == CampaignStatus.finished:
        return engine.finished
    waiting = session.scalar(
        select(Trial.id).where(
            Trial.campaign_id == campaign.id,
            Trial.purpose == TrialPurpose.rewalk,
            Trial.status.in_((*OPEN_TRIAL_STATUSES, TrialStatus.succeeded)),
            Trial.counted.is_(False),
        )
    )
    if waiting is None:
        campaign.finished_at = utcnow()
        _set_status(session, campaign, CampaignStatus.finished)
    return True


def on_trial_failed(session: Session, campaign: Campaign, trial: Trial, max_proposals: int) -> None:
    """A trial used up its attempts: propose its policy again, or pause when it keeps failing."""
    emit_trial(session, trial)
    if campaign.status not in (CampaignStatus.running, CampaignStatus.paused):
        return
    if trial.proposal + 1 >= max_proposals:
        if campaign.status == CampaignStatus.running:
            reason = (
                f"policy {trial.policy_index} of run {trial.run_key}, iteration "
                f"{trial.iteration} failed {max_proposals} times (last error: {trial.error}); "
                "resume to try it again"
            )
            _set_status(session, campaign, CampaignStatus.paused, reason)
        return
    if trial.purpose == TrialPurpose.rewalk:
        _propose_rewalk(session, trial)
        return
    key = (trial.run_key, trial.iteration, trial.policy_index)
    _propose(session, campaign, load_engine(session, campaign), key)


def propose_again(session: Session, campaign: Campaign, trial: Trial) -> None:
    """A fresh trial of ``trial``'s policy (an invalidated real-robot run: not a failure)."""
    key = (trial.run_key, trial.iteration, trial.policy_index)
    _propose(session, campaign, load_engine(session, campaign), key)


def recover(session: Session) -> int:
    """Finish any job a crash interrupted: take each uncounted result in (in the order they
    finished, as without the crash), then close and queue what is due. Idempotent."""
    active = (CampaignStatus.running, CampaignStatus.paused)
    ids = session.scalars(
        select(Campaign.id).where(Campaign.status.in_(active)).order_by(Campaign.id)
    ).all()
    for campaign_id in ids:  # locked in id order, as every multi-campaign job does (no deadlock)
        campaign = lock_campaign(session, campaign_id)
        pending = session.scalars(
            select(Trial)
            .where(
                Trial.campaign_id == campaign_id,
                Trial.status == TrialStatus.succeeded,
                Trial.counted.is_(False),
            )
            .order_by(Trial.finished_at, Trial.id)
        ).all()
        for trial in pending:
            record_fitness(session, campaign, trial)
        if not pending:
            advance(session, campaign, load_engine(session, campaign))
    return len(ids)


# -- helpers -----------------------------------------------------------------------------------


def _key(policy: Policy) -> PolicyKey:
    return (policy.run_id, policy.iteration, policy.index)


def _live_policy_keys(session: Session, campaign_id: int) -> set[PolicyKey]:
    """Policies with an open or succeeded trial."""
    live = (*OPEN_TRIAL_STATUSES, TrialStatus.succeeded)
    rows = session.execute(
        select(Trial.run_key, Trial.iteration, Trial.policy_index).where(
            Trial.campaign_id == campaign_id,
            Trial.purpose == TrialPurpose.policy,
            Trial.status.in_(live),
        )
    )
    return {(r, i, m) for r, i, m in rows}


def _queue_new_policies(session: Session, campaign: Campaign, policies: list[Policy]) -> None:
    """Queue each asked policy that has no trial at all yet (retries are proposed elsewhere)."""
    iterations = {(p.run_id, p.iteration) for p in policies}
    known: set[PolicyKey] = set()
    for run_key, iteration in iterations:
        rows = session.scalars(
            select(Trial.policy_index).where(
                Trial.campaign_id == campaign.id,
                Trial.purpose == TrialPurpose.policy,
                Trial.run_key == run_key,
                Trial.iteration == iteration,
            )
        )
        known.update((run_key, iteration, m) for m in rows)
    fresh = [p for p in policies if _key(p) not in known]
    per_iteration: dict[tuple[int, int], int] = defaultdict(int)
    for policy in fresh:
        per_iteration[(policy.run_id, policy.iteration)] += 1
        session.add(_new_trial(campaign, policy, proposal=0))
    for (run_key, iteration), count in per_iteration.items():
        _open_iteration(session, campaign, run_key, iteration, count)


def _propose(session: Session, campaign: Campaign, engine: Optimizer, key: PolicyKey) -> None:
    """A fresh trial of a policy that already has (failed or invalidated) trials."""
    run_key, iteration, policy_index = key
    policy = next(p for p in engine.ask() if _key(p) == key)
    proposals = session.scalars(
        select(Trial.proposal).where(
            Trial.campaign_id == campaign.id,
            Trial.purpose == TrialPurpose.policy,
            Trial.run_key == run_key,
            Trial.iteration == iteration,
            Trial.policy_index == policy_index,
        )
    ).all()
    session.add(_new_trial(campaign, policy, proposal=max(proposals, default=-1) + 1))


def _queue_rewalks(
    session: Session, campaign: Campaign, run_key: int, iteration: int, values: dict[str, float]
) -> None:
    """The campaign's re-walks of X^i (``values``) of run ``run_key``: no perturbation, held-out
    seeds."""
    for index in range(rewalk_count(campaign.spec, campaign.robot_kind)):
        seed = trial_seed(campaign.seed, run_key, iteration, index, TrialPurpose.rewalk)
        session.add(_rewalk_trial(campaign.id, (run_key, iteration, index), 0, values, seed))


def _propose_rewalk(session: Session, failed: Trial) -> None:
    """A fresh trial of a re-walk whose trials failed: the same X^i and seed."""
    key = (failed.run_key, failed.iteration, failed.policy_index)
    session.add(
        _rewalk_trial(failed.campaign_id, key, failed.proposal + 1, failed.values, failed.seed)
    )


def _rewalk_trial(
    campaign_id: int, key: PolicyKey, proposal: int, values: dict[str, float], seed: int
) -> Trial:
    run_key, iteration, index = key
    return Trial(
        campaign_id=campaign_id,
        run_key=run_key,
        iteration=iteration,
        purpose=TrialPurpose.rewalk,
        policy_index=index,
        proposal=proposal,
        status=TrialStatus.queued,
        values=dict(values),
        perturbation={},
        seed=seed,
        attempts=0,
        failures=0,
        counted=False,
    )


def _rewalks_without_live_trial(session: Session, campaign_id: int) -> list[Trial]:
    """The latest trial of each re-walk that has no open or succeeded trial."""
    rewalks = session.scalars(
        select(Trial)
        .where(Trial.campaign_id == campaign_id, Trial.purpose == TrialPurpose.rewalk)
        .order_by(Trial.proposal)
    )
    latest: dict[tuple[int, int, int], Trial] = {}
    for trial in rewalks:
        latest[(trial.run_key, trial.iteration, trial.policy_index)] = trial
    return [t for t in latest.values() if t.status in (TrialStatus.failed, TrialStatus.cancelled)]


def _record_rewalk(session: Session, campaign: Campaign, trial: Trial) -> None:
    """A counted re-walk: once all of X^i's are counted, store their mean and spread (on the run
    for X^0, on iteration i's row otherwise) and keep the campaign's best re-walked X^i."""
    done = session.scalars(
        select(Trial.fitness).where(
            Trial.campaign_id == campaign.id,
            Trial.purpose == TrialPurpose.rewalk,
            Trial.run_key == trial.run_key,
            Trial.iteration == trial.iteration,
            Trial.counted.is_(True),
        )
    ).all()
    fitness = [float(f) for f in done if f is not None]
    if len(fitness) < rewalk_count(campaign.spec, campaign.robot_kind):
        return
    mean, spread = fmean(fitness), pstdev(fitness)
    if trial.iteration == 0:
        run = session.scalar(
            select(Run).where(Run.campaign_id == campaign.id, Run.run_key == trial.run_key)
        )
        assert run is not None
        run.x0_fitness, run.x0_fitness_sd = mean, spread
    else:
        row = session.scalar(
            select(Iteration).where(
                Iteration.campaign_id == campaign.id,
                Iteration.run_key == trial.run_key,
                Iteration.iteration == trial.iteration,
            )
        )
        assert row is not None
        row.x_fitness, row.x_fitness_sd = mean, spread
    if campaign.best_x_fitness is None or mean > campaign.best_x_fitness:
        campaign.best_x_fitness = mean
        campaign.best_x_values = dict(trial.values)
        campaign.best_x_run, campaign.best_x_iteration = trial.run_key, trial.iteration
    change = RewalkChange(
        run=trial.run_key, iteration=trial.iteration, x_fitness=mean, x_fitness_sd=spread
    )
    emit(session, campaign.id, change)


def _new_trial(campaign: Campaign, policy: Policy, proposal: int) -> Trial:
    waiting = (
        TrialStatus.awaiting_operator
        if campaign.robot_kind == RobotKind.real
        else TrialStatus.queued
    )
    return Trial(
        campaign_id=campaign.id,
        run_key=policy.run_id,
        iteration=policy.iteration,
        policy_index=policy.index,
        proposal=proposal,
        status=waiting,
        values=dict(policy.values),
        perturbation=dict(policy.perturbation),
        seed=trial_seed(campaign.seed, policy.run_id, policy.iteration, policy.index),
        attempts=0,
        failures=0,
        counted=False,
    )


def _open_iteration(
    session: Session, campaign: Campaign, run_key: int, iteration: int, n_policies: int
) -> None:
    exists = session.scalar(
        select(Iteration.id).where(
            Iteration.campaign_id == campaign.id,
            Iteration.run_key == run_key,
            Iteration.iteration == iteration,
        )
    )
    if exists is None:
        row = Iteration(
            campaign_id=campaign.id,
            run_key=run_key,
            iteration=iteration,
            status=IterationStatus.open,
            n_policies=n_policies,
        )
        session.add(row)
        emit_iteration(session, row)


def _close_iteration(session: Session, campaign: Campaign, report: IterationReport) -> None:
    row = session.scalar(
        select(Iteration).where(
            Iteration.campaign_id == campaign.id,
            Iteration.run_key == report.run_id,
            Iteration.iteration == report.iteration,
        )
    )
    if row is None:
        row = Iteration(
            campaign_id=campaign.id,
            run_key=report.run_id,
            iteration=report.iteration,
            n_policies=report.n_policies,
        )
        session.add(row)
    row.status = IterationStatus.closed
    row.n_policies = report.n_policies
    row.mean_fitness = report.mean_fitness
    row.best_walk_fitness = report.best_fitness
    row.experiments = report.experiments
    row.report = report.to_json()
    row.closed_at = utcnow()
    campaign.iteration = max(campaign.iteration, report.iteration)
    run = session.scalar(
        select(Run).where(Run.campaign_id == campaign.id, Run.run_key == report.run_id)
    )
    assert run is not None
    run.best_walk_fitness = report.best_fitness
    run.best_walk_values = dict(report.best_values)
    emit_iteration(session, row)


def _sync_runs(session: Session, campaign: Campaign, engine: Optimizer) -> None:
    rows = {
        run.run_key: run
        for run in session.scalars(select(Run).where(Run.campaign_id == campaign.id))
    }
    for info in engine.runs:
        row = rows.get(info.run_id)
        if row is None:
            row = Run(campaign_id=campaign.id, run_key=info.run_id)
            session.add(row)
        row.parent_key = info.parent_id
        row.name = info.name
        row.forked_at_iteration = info.forked_at_iteration
        row.frozen = dict(info.frozen)
        row.iteration = info.iteration
        row.finished = info.finished
