"""How big a campaign is and how long it takes: trial counts, and an ETA.

The rule (docs/server.md, "Size and time"):

* **Trials** of a spec: each run's N_iter iterations of p policies (p = Lambda k for PG and
  PGPR's first iteration; PGPR's p^i = Lambda |J^i| only shrinks, so its count is an upper
  bound) and (N_iter + 1) x R re-walks of X^i (R: the spec's re-walks). Splits add runs: the
  count is of the first run.
* **Time of a trial**: a campaign's own measured trials, the mean wall time of its last
  ``SAMPLE`` succeeded attempts (lease to result, the walk and its upload); for a campaign not
  yet begun, the lab's recent simulated trials, scaled by walk length: their wall seconds per
  simulated second times the spec's duration.
* **Workers**: those seen (a claim or a result) within the last lease; a campaign runs at most
  p + R of its trials at once (one iteration's), so min(workers, p + R) walk in parallel.
* **Repeats**: the campaigns with the same set-up (the spec but its name and seed) and the
  same seed; a new one would walk their very trials again, so the form warns.
* **ETA** = remaining trials x time of a trial / parallel workers, for a running simulated
  campaign; none without a measured trial or a connected worker (a real campaign's pace is its
  operator's). Remaining = the open trials, plus, per unfinished run, the
  iterations still to open x (its latest p + R), plus R for an open iteration's re-walks.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from datetime import datetime, timedelta

from sqlalchemy import func, select
from sqlalchemy.orm import Session

from backend.db.enums import (
    OPEN_TRIAL_STATUSES,
    AttemptOutcome,
    CampaignStatus,
    IterationStatus,
    RobotKind,
)
from backend.db.models import Campaign, Iteration, Run, Trial, TrialAttempt, Worker
from backend.db.types import utcnow
from backend.schemas.spec import CampaignSpec, rewalk_count

SAMPLE = 50  # the latest attempts whose times are averaged


@dataclass(frozen=True)
class Size:
    policies: int
    rewalks: int
    trials: int
    exact: bool  # PG: exact; PGPR: at most
    seconds_per_trial: float | None
    workers: int
    parallel: int
    estimated_s: float | None
    repeats: list[int]


def size_of(session: Session, spec: CampaignSpec, within: timedelta) -> Size:
    """The trials of ``spec`` and about how long they take (the module's rule)."""
    per_iteration = spec.Lambda * sum(1 for p in spec.complete_parameters() if p.learned)
    policies, rewalks = spec.n_iter * per_iteration, (spec.n_iter + 1) * spec.rewalk_count
    per_trial = seconds_per_trial(session, spec)
    workers = connected_workers(session, within)
    parallel = min(workers, per_iteration + spec.rewalk_count)
    estimated = None
    if per_trial is not None and parallel:
        estimated = (policies + rewalks) * per_trial / parallel
    return Size(
        policies=policies,
        rewalks=rewalks,
        trials=policies + rewalks,
        exact=spec.algorithm == "pg" and not spec.split,
        seconds_per_trial=per_trial,
        workers=workers,
        parallel=parallel,
        estimated_s=estimated,
        repeats=repeats_of(session, spec),
    )


def _setup(spec: CampaignSpec) -> dict[str, object]:
    """A spec's set-up: everything but its name and seed (what repeated runs share), with each
    parameter as the engine resolves it (a spec that lists some parameters, or leaves a bound
    to its default, has the same set-up as one that spells everything out)."""
    data = spec.model_dump(mode="json", exclude={"name", "seed", "parameters", "rewalks"})
    data["parameters"] = sorted(
        (asdict(p) for p in spec.engine_spec().parameters), key=lambda p: str(p["name"])
    )
    data["rewalks"] = spec.rewalk_count
    return {key: _rounded(value) for key, value in data.items()}


def _rounded(value: object) -> object:
    """Numbers to 10 significant digits: a form shows a computed default (eps = 5 % of the box,
    0.005000000000000001) as typed ("0.005"), the same set-up."""
    if isinstance(value, float):
        return float(f"{value:.10g}")
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value


def repeats_of(session: Session, spec: CampaignSpec) -> list[int]:
    """The campaigns of the same set-up and seed as ``spec``: it would walk their trials again,
    the same walks (a repeat needs another seed)."""
    same_seed = session.execute(
        select(Campaign.id, Campaign.spec).where(Campaign.seed == spec.seed)
    )
    mine, out = _setup(spec), []
    for campaign_id, stored in same_seed:
        try:
            theirs = _setup(CampaignSpec.model_validate(stored))
        except ValueError:  # stored before a rule was tightened: not today's set-up
            continue
        if theirs == mine:
            out.append(int(campaign_id))
    return sorted(out)


def connected_workers(session: Session, within: timedelta) -> int:
    since = utcnow() - within
    return session.scalar(select(func.count(Worker.id)).where(Worker.last_seen_at >= since)) or 0


def _attempt_times(session: Session, campaign_id: int | None) -> list[tuple[float, float]]:
    """(wall seconds of the attempt, simulated seconds walked) of the latest succeeded attempts
    (of one campaign, or of the lab's simulated campaigns)."""
    query = (
        select(TrialAttempt.started_at, TrialAttempt.ended_at, Trial.metrics)
        .join(Trial, Trial.id == TrialAttempt.trial_id)
        .where(TrialAttempt.outcome == AttemptOutcome.succeeded, TrialAttempt.ended_at.is_not(None))
        .order_by(TrialAttempt.id.desc())
        .limit(SAMPLE)
    )
    if campaign_id is not None:
        query = query.where(Trial.campaign_id == campaign_id)
    else:
        query = query.join(Campaign, Campaign.id == Trial.campaign_id).where(
            Campaign.robot_kind == RobotKind.simulated
        )
    out = []
    for started, ended, metrics in session.execute(query):
        assert ended is not None
        walked = float((metrics or {}).get("sim_time_s") or 0.0)
        out.append((_seconds(ended - started), walked))
    return out


def _seconds(delta: timedelta) -> float:
    return max(delta.total_seconds(), 0.0)


def seconds_per_trial(session: Session, spec: CampaignSpec) -> float | None:
    """A new campaign's time of a trial: the lab's recent wall seconds per simulated second,
    times the spec's walk duration; None before the lab has walked anything."""
    times = [(wall, walked) for wall, walked in _attempt_times(session, None) if walked > 0]
    if not times:
        return None
    rate = sum(wall for wall, _ in times) / sum(walked for _, walked in times)
    return rate * spec.task.duration_s


@dataclass(frozen=True)
class Eta:
    remaining_trials: int
    seconds_per_trial: float | None
    workers: int
    parallel: int
    eta_s: float | None
    finishes_at: datetime | None


def campaign_eta(session: Session, campaign: Campaign, within: timedelta) -> Eta:
    """The campaign's ETA by the module's rule."""
    rewalks = rewalk_count(campaign.spec, campaign.robot_kind)
    open_trials = (
        session.scalar(
            select(func.count(Trial.id)).where(
                Trial.campaign_id == campaign.id, Trial.status.in_(OPEN_TRIAL_STATUSES)
            )
        )
        or 0
    )
    remaining, width = open_trials, rewalks
    runs = session.scalars(
        select(Run).where(Run.campaign_id == campaign.id, Run.finished.is_(False))
    ).all()
    for run in runs:
        latest = session.scalars(
            select(Iteration)
            .where(Iteration.campaign_id == campaign.id, Iteration.run_key == run.run_key)
            .order_by(Iteration.iteration.desc())
            .limit(1)
        ).first()
        if latest is None:
            continue
        width = max(width, latest.n_policies + rewalks)
        remaining += (campaign.n_iter - latest.iteration) * (latest.n_policies + rewalks)
        if latest.status == IterationStatus.open:
            remaining += rewalks
    times = [wall for wall, _ in _attempt_times(session, campaign.id)]
    per_trial = sum(times) / len(times) if times else None
    workers = connected_workers(session, within)
    parallel = min(workers, max(width, 1))
    eta_s = None
    running = campaign.status == CampaignStatus.running
    if (
        running
        and campaign.robot_kind == RobotKind.simulated
        and per_trial is not None
        and parallel
    ):
        eta_s = remaining * per_trial / parallel
    finishes = utcnow() + timedelta(seconds=eta_s) if eta_s is not None else None
    return Eta(remaining, per_trial, workers, parallel, eta_s, finishes)
