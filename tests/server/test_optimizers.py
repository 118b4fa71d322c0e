"""The campaign services drive any optimiser behind backend.engine's `Optimizer` protocol, and a
result enters its campaign one way (SQLite and PostgreSQL): a second optimiser, seeded random
search, runs a whole campaign through the services and the queue; recovery after a crash between
a result's commit and its tell leaves exactly the campaign of no crash."""

from __future__ import annotations

import json
import secrets
from collections.abc import Callable
from typing import Any

import pytest
from sqlalchemy import select

from backend.db.enums import CampaignStatus, IterationStatus, RobotKind, Role, TrialPurpose
from backend.db.models import Campaign, Event, Iteration, Run, Trial
from backend.db.session import session_scope
from backend.engine import DEFAULT_OPTIMIZER, OPTIMIZERS, Engine, EngineError, Optimizer, restore
from backend.queue import leases as queue
from backend.services import auth, campaigns
from server.random_search import RandomSearch
from server.support import small_spec, walked

TARGET = {"X_tot": 0.06, "Z_sw": 0.03}


def bowl(values: dict[str, float]) -> float:
    """An analytic fitness of the learned parameters, best at TARGET (no simulation)."""
    return 3.0 - sum(((values[n] - v) / 0.01) ** 2 for n, v in TARGET.items())


@pytest.mark.parametrize("optimizer", [Engine, RandomSearch])
def test_an_optimizer_resumes_from_its_stored_state_after_any_tell(
    optimizer: type[Optimizer], monkeypatch: pytest.MonkeyPatch
) -> None:
    """What the services rely on, for either optimiser: a state that goes through JSON after
    every tell resumes as if it never stopped; a repeated tell is a no-op, a changed one fails."""
    monkeypatch.setitem(OPTIMIZERS, RandomSearch.name, RandomSearch)
    spec = small_spec(n_iter=3).engine_spec()

    def learn(stored: bool) -> list[dict[str, Any]]:
        reports, current = [], optimizer.create(spec, 5)
        while not current.finished:
            for p in current.ask():
                current.tell(p.run_id, p.iteration, p.index, bowl(p.values))
                if stored:
                    current = restore(json.loads(json.dumps(current.state())))
                    current.tell(p.run_id, p.iteration, p.index, bowl(p.values))
                    with pytest.raises(EngineError, match="already told"):
                        current.tell(p.run_id, p.iteration, p.index, bowl(p.values) + 1.0)
            reports += [r.to_json() for r in current.step()]
        return reports

    reports = learn(stored=False)
    assert len(reports) == 3 and learn(stored=True) == reports


def new_campaign(url: str, optimizer: str, **overrides: Any) -> int:
    with session_scope(url) as session:
        user = auth.create_user(session, f"sci-{secrets.token_hex(3)}", Role.scientist, None)
        spec = small_spec(**overrides)
        campaign = campaigns.create_campaign(
            session,
            name=spec.name,
            spec_json=spec.model_dump(mode="json"),
            engine_spec=spec.engine_spec(),
            seed=spec.seed,
            robot_kind=RobotKind(spec.robot_kind),
            robot_id=None,
            owner_id=user.id,
            optimizer=optimizer,
        )
        campaigns.start(session, campaign)
        return campaign.id


def walk_one(url: str, policy: queue.QueuePolicy, worker_id: int, campaign_id: int) -> Trial | None:
    """Claim the campaign's next queued trial and submit its analytic fitness."""
    with session_scope(url) as session:
        claimed = queue.claim(session, policy, worker_id, 1, campaign_ids=[campaign_id])
        if not claimed:
            return None
        (lease,) = claimed
        metrics = walked(bowl(lease.values))
        return queue.submit_result(session, lease.trial_id, lease.lease_id, metrics, None, None)


def walk_all(
    url: str,
    policy: queue.QueuePolicy,
    worker_id: int,
    campaign_id: int,
    between: Callable[[int], None] = lambda _: None,
) -> None:
    """Walk the campaign's trials one by one until none is queued; ``between(n)`` runs before
    the n-th walk."""
    n = 0
    while True:
        between(n)
        if walk_one(url, policy, worker_id, campaign_id) is None:
            return
        n += 1


def test_another_optimizer_runs_a_whole_campaign_through_the_services(
    settings: Any, policy: queue.QueuePolicy, worker_id: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setitem(OPTIMIZERS, RandomSearch.name, RandomSearch)
    url = settings.database_url
    campaign_id = new_campaign(url, RandomSearch.name, n_iter=3, rewalks=2)
    walk_all(url, policy, worker_id, campaign_id)
    with session_scope(url) as session:
        campaign = session.get_one(Campaign, campaign_id)
        assert campaign.status == CampaignStatus.finished
        assert campaign.engine_state is not None
        assert campaign.engine_state["optimizer"] == RandomSearch.name
        trials = list(session.scalars(select(Trial).where(Trial.campaign_id == campaign_id)))
        walks = [t for t in trials if t.purpose == TrialPurpose.policy]
        assert all(t.counted for t in trials) and len(walks) == 3 * 4  # p = Lambda k = 4
        assert campaign.experiments == len(walks) and campaign.iteration == 3
        assert campaign.best_walk_fitness == max(bowl(t.values) for t in walks)
        rows = list(session.scalars(select(Iteration).order_by(Iteration.iteration)))
        assert [r.status for r in rows] == [IterationStatus.closed] * 3
        assert all(r.x_fitness is not None for r in rows), "every X^i was re-walked"
        first, final = rows[0].report, rows[-1].report
        assert first is not None and final is not None
        assert final["best_fitness"] == campaign.best_walk_fitness == bowl(final["x_after"])
        assert campaign.best_walk_fitness > bowl(first["x_before"]), "it learned"
        (run,) = session.scalars(select(Run).where(Run.campaign_id == campaign_id))
        assert (run.name, run.iteration, run.finished) == ("random", 3, True)
        assert run.x0_fitness is not None


def campaign_picture(url: str, campaign_id: int) -> dict[str, Any]:
    """Everything the campaign's learning left: its row, runs, iterations, trials, events (trial
    ids replaced by each trial's policy key)."""
    with session_scope(url) as session:
        c = session.get_one(Campaign, campaign_id)
        trials = list(
            session.scalars(
                select(Trial).where(Trial.campaign_id == campaign_id).order_by(Trial.id)
            )
        )
        key = {
            t.id: (t.purpose, t.run_key, t.iteration, t.policy_index, t.proposal) for t in trials
        }
        events = session.scalars(
            select(Event).where(Event.campaign_id == campaign_id).order_by(Event.id)
        )
        return {
            "campaign": (
                c.status,
                c.experiments,
                c.iteration,
                c.best_walk_fitness,
                c.best_x_fitness,
                c.best_x_values,
                c.best_x_run,
                c.best_x_iteration,
                c.engine_state,
            ),
            "runs": [
                (
                    r.run_key,
                    r.iteration,
                    r.finished,
                    r.best_walk_fitness,
                    r.x0_fitness,
                    r.x0_fitness_sd,
                )
                for r in session.scalars(
                    select(Run).where(Run.campaign_id == campaign_id).order_by(Run.run_key)
                )
            ],
            "iterations": [
                (i.run_key, i.iteration, i.status, i.report, i.x_fitness, i.x_fitness_sd)
                for i in session.scalars(
                    select(Iteration)
                    .where(Iteration.campaign_id == campaign_id)
                    .order_by(Iteration.run_key, Iteration.iteration)
                )
            ],
            "trials": [(key[t.id], t.status, t.fitness, t.counted) for t in trials],
            "events": [(e.kind, timeless(e.payload, key)) for e in events],
        }


def timeless(payload: dict[str, Any], key: dict[int, Any]) -> dict[str, Any]:
    """An event's payload with its trial named by ``key`` and without the trial's finishing
    time (the walk's clock, not the campaign's state)."""
    named = {**payload, "trial_id": key.get(payload.get("trial_id", -1))}
    return {name: value for name, value in named.items() if name != "finished_at"}


def test_recovery_after_a_crash_between_a_result_and_its_tell_leaves_the_campaign_of_no_crash(
    settings: Any, policy: queue.QueuePolicy, worker_id: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    url = settings.database_url
    steady = new_campaign(url, DEFAULT_OPTIMIZER, rewalks=2)
    walk_all(url, policy, worker_id, steady)
    crashed = new_campaign(url, DEFAULT_OPTIMIZER, rewalks=2)
    untold: list[Trial] = []

    def crash_then_recover(n: int) -> None:
        """Now and then two results are committed without their tells (the server dies after
        them); the restarted server's recovery takes them in before the next walk."""
        if n % 3 != 2:
            return
        with monkeypatch.context() as crash:
            crash.setattr(campaigns, "record_fitness", lambda *_: None)
            walked = [walk_one(url, policy, worker_id, crashed) for _ in range(2)]
        with session_scope(url) as session:
            for trial in filter(None, walked):
                assert not session.get_one(Trial, trial.id).counted
                untold.append(trial)
            campaigns.recover(session)

    walk_all(url, policy, worker_id, crashed, between=crash_then_recover)
    assert {t.purpose for t in untold} == {TrialPurpose.policy, TrialPurpose.rewalk}
    assert campaign_picture(url, crashed) == campaign_picture(url, steady)
    with session_scope(url) as session:
        assert session.get_one(Campaign, crashed).status == CampaignStatus.finished
