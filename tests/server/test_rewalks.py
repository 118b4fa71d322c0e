"""Re-walks of X^i (SQLite and PostgreSQL): after each iteration, and for the start X^0, the set
itself walks on held-out seeds; the mean and spread are stored, counted apart from the
experiments, never told to the engine, and the campaign's best set is the best re-walked X^i."""

from __future__ import annotations

from collections.abc import Callable
from statistics import fmean, pstdev

import pytest
from pydantic import ValidationError
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import CampaignStatus, TrialPurpose, TrialStatus
from backend.db.models import Campaign, Iteration, Run, Trial
from backend.db.session import session_scope
from backend.queue import leases as queue
from backend.services import outcome
from server.support import small_spec, walked

REWALKS = 3
TARGET = {"X_tot": 0.06, "Z_sw": 0.03}


def fitness_of(trial: Trial) -> float:
    """A smooth bowl of the learned parameters, plus a small seed-borne scatter."""
    bowl = -sum((float(trial.values[n]) - v) ** 2 for n, v in TARGET.items()) * 100.0
    return 3.0 + bowl + (trial.seed % 997) * 1e-5


def work(url: str, policy: queue.QueuePolicy, worker_id: int, keep: int = 0) -> list[int]:
    """Claim and walk every queued trial until none is left but ``keep`` re-walks of the last
    X^i, which stay leased; their (trial id, lease) are returned."""
    held: list[tuple[int, str]] = []
    while True:
        with session_scope(url) as session:
            claimed = queue.claim(session, policy, worker_id, 50)
            leases = [(c.trial_id, c.lease_id, session.get_one(Trial, c.trial_id)) for c in claimed]
            if not leases:
                return [trial_id for trial_id, _ in held]
            for trial_id, lease_id, trial in leases:
                last = trial.purpose == TrialPurpose.rewalk and trial.iteration == 2
                if last and len(held) < keep:
                    held.append((trial_id, lease_id))
                    continue
                metrics = walked(fitness_of(trial))
                queue.submit_result(session, trial_id, lease_id, metrics, None, None)


def test_every_x_is_re_walked_apart_and_the_best_set_is_the_best_re_walked(
    settings: Settings,
    policy: queue.QueuePolicy,
    started_campaign: Callable[..., int],
    worker_id: int,
) -> None:
    url = settings.database_url
    campaign_id = started_campaign(rewalks=REWALKS)
    held = work(url, policy, worker_id, keep=1)
    with session_scope(url) as session:
        campaign = session.get_one(Campaign, campaign_id)
        assert campaign.status == CampaignStatus.running, "finished before its last re-walk"
        trial = session.get_one(Trial, held[0])
        lease = trial.lease_id
        assert lease is not None
        queue.submit_result(session, trial.id, lease, walked(fitness_of(trial)), None, None)
    with session_scope(url) as session:
        campaign = session.get_one(Campaign, campaign_id)
        assert campaign.status == CampaignStatus.finished
        trials = session.scalars(select(Trial).where(Trial.campaign_id == campaign_id)).all()
        iterations = session.scalars(
            select(Iteration).where(Iteration.campaign_id == campaign_id).order_by(Iteration.id)
        ).all()
        run = session.scalars(select(Run).where(Run.campaign_id == campaign_id)).one()
        policies = [t for t in trials if t.purpose == TrialPurpose.policy]
        rewalks = [t for t in trials if t.purpose == TrialPurpose.rewalk]
        assert len(policies) == 2 * 4 and campaign.experiments == 8  # re-walks counted apart
        assert len(rewalks) == 3 * REWALKS and all(t.counted for t in trials)
        assert all(t.status == TrialStatus.succeeded and t.perturbation == {} for t in rewalks)
        assert not {t.seed for t in rewalks} & {t.seed for t in policies}  # held-out seeds
        assert len({t.seed for t in rewalks}) == len(rewalks)
        start = {n: rewalks[0].values[n] for n in TARGET}
        assert start == {
            n: small_spec().complete_parameters()[i].initial for i, n in enumerate(TARGET)
        }
        rewalked: dict[int, tuple[float, float]] = {
            0: (run.x0_fitness or 0.0, run.x0_fitness_sd or 0.0)
        }
        for row in iterations:
            assert row.report is not None and row.x_fitness is not None
            rewalked[row.iteration] = (row.x_fitness, row.x_fitness_sd or 0.0)
        for i, (mean, sd) in rewalked.items():
            mine = [t for t in rewalks if t.iteration == i]
            assert sorted(t.policy_index for t in mine) == list(range(REWALKS))
            if i > 0:
                report = next(r.report for r in iterations if r.iteration == i)
                assert report is not None and all(t.values == report["x_after"] for t in mine)
            fitness = [t.fitness or 0.0 for t in mine]
            assert mean == pytest.approx(fmean(fitness)) and sd == pytest.approx(pstdev(fitness))
        best = max(rewalked, key=lambda i: rewalked[i][0])
        assert campaign.best_x_fitness == rewalked[best][0] and campaign.best_x_iteration == best
        assert campaign.best_x_values == next(t.values for t in rewalks if t.iteration == best)
        assert campaign.best_walk_fitness is not None and campaign.best_walk_fitness >= max(
            t.fitness or 0.0 for t in policies
        )
        kept = outcome.outcome_of(session, campaign)  # what to put on the robot: the best set
        assert (kept.rule, kept.iteration, kept.finished) == ("best_rewalked", best, True)
        assert kept.parameters == campaign.best_x_values
        assert (kept.fitness, kept.fitness_sd) == rewalked[best]


def test_a_failed_re_walk_is_walked_again_with_the_same_seed(
    settings: Settings, started_campaign: Callable[..., int], worker_id: int
) -> None:
    url = settings.database_url
    strict = queue.QueuePolicy(lease_s=settings.lease_s, max_attempts=1, max_proposals=3)
    campaign_id = started_campaign(rewalks=1)
    with session_scope(url) as session:
        claimed = queue.claim(session, strict, worker_id, 50)
        trials = [(session.get_one(Trial, c.trial_id), c.lease_id) for c in claimed]
        rewalk, lease_id = next((t, x) for t, x in trials if t.purpose == TrialPurpose.rewalk)
        seed, trial_id = rewalk.seed, rewalk.id
    with session_scope(url) as session:
        queue.report_failure(session, strict, trial_id, lease_id, "boom")
    with session_scope(url) as session:
        again = session.scalars(
            select(Trial).where(
                Trial.campaign_id == campaign_id,
                Trial.purpose == TrialPurpose.rewalk,
                Trial.status == TrialStatus.queued,
            )
        ).all()
        assert [(t.iteration, t.proposal, t.seed) for t in again] == [(0, 1, seed)]
        assert session.get_one(Trial, trial_id).status == TrialStatus.failed


def test_a_real_robot_campaign_re_walks_nothing() -> None:
    real = {"robot_kind": "real", "robot_name": "Nao-34"}
    assert small_spec(rewalks=None, **real).rewalk_count == 0
    assert small_spec(rewalks=None).rewalk_count == 4
    with pytest.raises(ValidationError) as refused:
        small_spec(rewalks=2, **real)
    [error] = refused.value.errors()
    assert error["loc"] == ("rewalks",) and "a real-robot campaign re-walks nothing" in error["msg"]
