"""No idle worker while work exists: a claim that finds the queue empty waits on the server and
is woken when trials are queued (in-process on SQLite, LISTEN/NOTIFY on PostgreSQL)."""

from __future__ import annotations

import threading
from datetime import datetime
from typing import Any

import pytest
from sqlalchemy import select

from backend.db.models import Trial, TrialAttempt
from backend.db.session import session_scope
from server.support import SHORT_TASK, bearer, wait_for

# Two workers on p = 4 policies: every new iteration finds one worker waiting on the server.
SPEC = {
    "name": "long poll",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
    "n_iter": 3,
    "task": SHORT_TASK,
    "rewalks": 0,
}
WOKEN_WITHIN_S = 0.1
pytestmark = pytest.mark.alone  # beside other tests, their load would be what it measures


def test_a_waiting_claim_is_woken_when_a_campaign_starts(live_lab: Any) -> None:
    with live_lab.client() as api:
        campaign_id = api.post("/api/campaigns", json=SPEC).json()["id"]  # a draft: no trials
        worker = live_lab.client()
        worker.headers.update(bearer(live_lab.worker_token))
        worker_id = worker.post("/api/workers", json={"name": "w"}).json()["id"]
        answers: list[list[dict[str, Any]]] = []
        waiting = threading.Thread(
            target=lambda: answers.append(
                worker.post("/api/queue/claim", json={"worker_id": worker_id, "wait_s": 20}).json()
            )
        )
        waiting.start()
        assert worker.post("/api/queue/claim", json={"worker_id": worker_id}).json() == []
        assert api.post(f"/api/campaigns/{campaign_id}/start").status_code == 200
        waiting.join(timeout=20)
        worker.close()
    assert len(answers) == 1 and len(answers[0]) == 1, answers
    claimed = answers[0][0]
    assert claimed["campaign_id"] == campaign_id and claimed["task"]["kind"] == "circle"
    assert queued_to_leased_s(live_lab.settings.database_url, claimed["trial_id"]) < WOKEN_WITHIN_S


def test_a_worker_starts_a_new_iterations_trial_within_100_ms(live_lab: Any) -> None:
    with live_lab.client() as api:
        campaign_id = api.post("/api/campaigns", params={"start": "true"}, json=SPEC).json()["id"]
        workers = [live_lab.start_worker("--exit-when-idle", "--idle-s", "5") for _ in range(2)]

        def finished() -> bool:
            return bool(api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished")

        wait_for(finished, 180, f"the campaign to finish\n{live_lab.logs()}")
    for worker in workers:
        assert worker.wait(timeout=30) == 0, live_lab.logs()
    first_leases = (
        select(Trial.iteration, Trial.created_at, TrialAttempt.started_at)
        .join(TrialAttempt, TrialAttempt.trial_id == Trial.id)
        .where(Trial.campaign_id == campaign_id, TrialAttempt.attempt == 1)
    )
    by_iteration: dict[int, list[float]] = {}
    with session_scope(live_lab.settings.database_url) as session:
        for iteration, queued_at, leased_at in session.execute(first_leases):
            by_iteration.setdefault(iteration, []).append(seconds(leased_at, queued_at))
    assert sorted(by_iteration) == [1, 2, 3]
    for iteration in (2, 3):  # the result's own claim, and the waiting worker's
        two_first = sorted(by_iteration[iteration])[:2]
        assert max(two_first) < WOKEN_WITHIN_S, (iteration, by_iteration, live_lab.logs())


def queued_to_leased_s(url: str, trial_id: int) -> float:
    with session_scope(url) as session:
        trial = session.get_one(Trial, trial_id)
        attempt = session.scalars(
            select(TrialAttempt).where(TrialAttempt.trial_id == trial_id)
        ).one()
        return seconds(attempt.started_at, trial.created_at)


def seconds(later: datetime, earlier: datetime) -> float:
    return (later - earlier).total_seconds()
