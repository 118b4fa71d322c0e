"""The trial queue against a real database (SQLite and PostgreSQL): atomic claims, leases,
attempts, exactly-once results, re-proposal, and the one-transaction advance."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

import pytest
from sqlalchemy import event, func, select

from backend.core.config import Settings
from backend.db.enums import AttemptOutcome, CampaignStatus, Role, TrialStatus
from backend.db.models import Campaign, Iteration, Robot, Trial, TrialAttempt
from backend.db.session import engine_for, session_scope
from backend.queue import leases as queue
from backend.services import auth, campaigns
from server.support import small_spec, walked

Lease = tuple[int, str]


def claim(url: str, policy: queue.QueuePolicy, worker_id: int, limit: int = 1) -> list[Lease]:
    with session_scope(url) as session:
        return [(c.trial_id, c.lease_id) for c in queue.claim(session, policy, worker_id, limit)]


def submit(url: str, lease: Lease, fitness: float) -> None:
    with session_scope(url) as session:
        queue.submit_result(session, lease[0], lease[1], walked(fitness), None, None)


def campaign_row(url: str, campaign_id: int) -> Campaign:
    with session_scope(url) as session:
        return session.get_one(Campaign, campaign_id)


def test_two_concurrent_claimers_never_get_the_same_trial(
    settings: Settings, policy: queue.QueuePolicy, started_campaign: Callable[..., int]
) -> None:
    url = settings.database_url
    for _ in range(2):  # 8 learned parameters, Lambda 4: 32 trials each
        started_campaign(parameters=None, Lambda=4)
    with session_scope(url) as session:
        user = auth.create_user(session, "w", Role.worker, None)
        ids = [queue.register_worker(session, user.id, f"w{i}", "h").id for i in range(4)]
    got: dict[int, list[int]] = {i: [] for i in ids}
    start = threading.Barrier(len(ids))
    rounds = 64 // (len(ids) * 3) + 2  # one more round than needed: the last finds the queue empty

    def claimer(worker_id: int) -> None:
        for _ in range(rounds):  # every round, all claimers claim at once
            start.wait()
            got[worker_id].extend(trial_id for trial_id, _ in claim(url, policy, worker_id, 3))

    threads = [threading.Thread(target=claimer, args=(i,)) for i in ids]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    claimed = [t for trials in got.values() for t in trials]
    assert len(claimed) == 64
    assert len(set(claimed)) == 64, "a trial was claimed twice"
    assert all(got.values()), "a claimer got nothing although all claimed together"
    with session_scope(url) as session:
        assert session.scalar(select(func.count()).select_from(TrialAttempt)) == 64
        assert set(session.scalars(select(Trial.attempts))) == {1}
        assert set(session.scalars(select(Trial.status))) == {TrialStatus.leased}


def test_expired_lease_requeues_counts_the_attempt_and_refuses_the_late_result(
    settings: Settings, started_campaign: Callable[..., int], worker_id: int
) -> None:
    url = settings.database_url
    short = queue.QueuePolicy(lease_s=0.3, max_attempts=3, max_proposals=2)
    campaign_id = started_campaign()
    (late,) = claim(url, short, worker_id)
    time.sleep(0.5)
    with pytest.raises(queue.LeaseConflict, match="expired"):
        submit(url, late, 1.0)  # expired but not yet swept: refused all the same
    with session_scope(url) as session:
        assert queue.expire_leases(session, short) == 1
        trial = session.get_one(Trial, late[0])
        assert (trial.status, trial.failures, trial.counted) == (TrialStatus.queued, 1, False)
    with pytest.raises(queue.LeaseConflict):
        submit(url, late, 1.0)
    (again,) = claim(url, short, worker_id)
    assert again[0] == late[0] and again[1] != late[1]
    submit(url, again, 2.0)
    with session_scope(url) as session:
        outcomes = session.scalars(
            select(TrialAttempt.outcome)
            .where(TrialAttempt.trial_id == late[0])
            .order_by(TrialAttempt.attempt)
        ).all()
        assert outcomes == [AttemptOutcome.expired, AttemptOutcome.succeeded]
        trial = session.get_one(Trial, late[0])
        assert (trial.fitness, trial.attempts, trial.counted) == (2.0, 2, True)
    assert campaign_row(url, campaign_id).experiments == 1


def test_a_result_is_taken_once(
    settings: Settings,
    policy: queue.QueuePolicy,
    started_campaign: Callable[..., int],
    worker_id: int,
) -> None:
    url = settings.database_url
    campaign_id = started_campaign()
    (lease,) = claim(url, policy, worker_id)
    submit(url, lease, 1.5)
    with pytest.raises(queue.LeaseConflict, match="succeeded"):
        submit(url, lease, 1.5)
    with pytest.raises(queue.LeaseConflict), session_scope(url) as session:
        queue.heartbeat(session, policy, *lease)
    assert campaign_row(url, campaign_id).experiments == 1


def test_a_failing_policy_is_failed_proposed_again_then_pauses_its_campaign(
    settings: Settings, started_campaign: Callable[..., int], worker_id: int
) -> None:
    url = settings.database_url
    strict = queue.QueuePolicy(lease_s=30, max_attempts=2, max_proposals=2)
    campaign_id = started_campaign()

    def fail_once(trial_id: int) -> None:
        """Claim everything queued; fail ``trial_id``, hand the others back."""
        for lease in claim(url, strict, worker_id, limit=10):
            with session_scope(url) as session:
                if lease[0] == trial_id:
                    queue.report_failure(session, strict, *lease, "RuntimeError('boom')")
                else:
                    queue.release(session, *lease)

    (first_id, _), *_ = claim(url, strict, worker_id, limit=10)
    with session_scope(url) as session:
        for trial in session.scalars(select(Trial).where(Trial.status == TrialStatus.leased)):
            queue.release(session, trial.id, str(trial.lease_id))
    fail_once(first_id)
    fail_once(first_id)
    with session_scope(url) as session:
        failed = session.get_one(Trial, first_id)
        assert (failed.status, failed.failures) == (TrialStatus.failed, 2)
        fresh = session.scalars(select(Trial).where(Trial.proposal == 1)).one()
        assert fresh.status == TrialStatus.queued
        assert (fresh.policy_index, fresh.seed) == (failed.policy_index, failed.seed)
        assert fresh.values == failed.values
        fresh_id = fresh.id
        handed_back = session.scalars(select(Trial.failures).where(Trial.id != first_id))
        assert set(handed_back) == {0}, "a release must not count as a failure"
    assert campaign_row(url, campaign_id).status == CampaignStatus.running
    fail_once(fresh_id)
    fail_once(fresh_id)
    campaign = campaign_row(url, campaign_id)
    assert campaign.status == CampaignStatus.paused
    assert campaign.status_reason is not None and "failed 2 times" in campaign.status_reason
    assert claim(url, strict, worker_id) == [], "a paused campaign's trials are not claimed"
    with session_scope(url) as session:
        campaigns.resume(session, campaigns.lock_campaign(session, campaign_id))
        retry = session.scalars(select(Trial).where(Trial.proposal == 2)).one()
        assert retry.status == TrialStatus.queued
    assert campaign_row(url, campaign_id).experiments == 0


def test_a_result_that_closes_nothing_neither_syncs_runs_nor_queues(
    settings: Settings,
    policy: queue.QueuePolicy,
    started_campaign: Callable[..., int],
    worker_id: int,
) -> None:
    url = settings.database_url
    started_campaign()
    first, *_ = claim(url, policy, worker_id, limit=4)
    statements: list[str] = []

    def record(*args: object) -> None:
        statements.append(str(args[2]))

    event.listen(engine_for(url), "before_cursor_execute", record)
    try:
        submit(url, first, 1.0)
    finally:
        event.remove(engine_for(url), "before_cursor_execute", record)
    assert any(s.startswith("UPDATE trials") for s in statements)
    assert not [s for s in statements if "FROM runs" in s or "FROM iterations" in s]
    assert not [s for s in statements if s.startswith("INSERT INTO trials")]


def test_the_last_result_closes_the_iteration_and_queues_the_next_in_one_transaction(
    settings: Settings,
    policy: queue.QueuePolicy,
    started_campaign: Callable[..., int],
    worker_id: int,
) -> None:
    url = settings.database_url
    campaign_id = started_campaign()
    leases = claim(url, policy, worker_id, limit=10)
    assert len(leases) == 4  # p = Lambda k = 2 * 2
    for index, lease in enumerate(leases[:3]):
        submit(url, lease, float(index))

    class Crash(Exception):
        pass

    with pytest.raises(Crash), session_scope(url) as session:  # dies before commit
        queue.submit_result(session, *leases[3], walked(3.0), None, None)
        raise Crash
    with session_scope(url) as session:
        assert session.get_one(Trial, leases[3][0]).status == TrialStatus.leased
        assert session.scalar(select(func.count()).where(Trial.iteration == 2)) == 0
        assert session.get_one(Campaign, campaign_id).experiments == 3
    submit(url, leases[3], 3.0)
    with session_scope(url) as session:
        closed = session.scalars(select(Iteration).where(Iteration.iteration == 1)).one()
        assert closed.status == "closed" and closed.report is not None
        assert closed.mean_fitness == pytest.approx(1.5)
        assert session.scalar(select(func.count()).where(Trial.iteration == 2)) == 4
        campaigns.recover(session)
    with session_scope(url) as session:
        assert session.scalar(select(func.count()).where(Trial.iteration == 2)) == 4


def test_real_robot_trials_wait_for_an_operator_and_are_never_claimed(
    settings: Settings, policy: queue.QueuePolicy, worker_id: int
) -> None:
    url = settings.database_url
    with session_scope(url) as session:
        session.add(Robot(name="Nao-34", notes=""))
        user = auth.create_user(session, "sci", Role.scientist, None)
        spec = small_spec(robot_kind="real", robot_name="Nao-34")
        campaigns.start(session, campaigns.create_from_spec(session, spec, user.id))
    assert claim(url, policy, worker_id, limit=10) == []
    with session_scope(url) as session:
        assert set(session.scalars(select(Trial.status))) == {TrialStatus.awaiting_operator}
