"""No idle worker while work exists: a claim that finds the queue empty waits on the server and
is woken when trials are queued (in-process on SQLite, LISTEN/NOTIFY on PostgreSQL). One lab
serves the module's tests (``shared_lab``).

The claims wait far longer than any wake-up plausibly takes (WAIT_S): a claim that leases a trial
before its own wait is over was woken by the queueing, not by its timeout. How fast the wake-up
is (about 100 ms) is a figure, not a test: bench/wake_latency.py, docs/benchmarks.md."""

from __future__ import annotations

import threading
from datetime import UTC, datetime, timedelta
from typing import Any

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
# A claim's wait on the server (its timeout): hundreds of times the usual wake-up, and longer
# than a worker waits for the iteration's last walks (with --exit-when-idle, a worker whose
# claim waited that long in vain stops).
WAIT_S = 20.0
WAIT = timedelta(seconds=WAIT_S)


def test_a_waiting_claim_is_woken_when_a_campaign_starts(shared_lab: Any) -> None:
    with shared_lab.client() as api:
        campaign_id = api.post("/api/campaigns", json=SPEC).json()["id"]  # a draft: no trials
        worker = shared_lab.client()
        worker.headers.update(bearer(shared_lab.worker_token))
        worker_id = worker.post("/api/workers", json={"name": "w"}).json()["id"]
        answers: list[list[dict[str, Any]]] = []
        claim = {"worker_id": worker_id, "wait_s": WAIT_S}
        waiting = threading.Thread(
            target=lambda: answers.append(worker.post("/api/queue/claim", json=claim).json())
        )
        sent_at = datetime.now(UTC)
        waiting.start()
        assert worker.post("/api/queue/claim", json={"worker_id": worker_id}).json() == []
        assert api.post(f"/api/campaigns/{campaign_id}/start").status_code == 200
        waiting.join(timeout=2 * WAIT_S)
        worker.close()
    assert len(answers) == 1 and len(answers[0]) == 1, answers
    claimed = answers[0][0]
    assert claimed["campaign_id"] == campaign_id and claimed["task"]["kind"] == "circle"
    queued_at, leased_at = queued_and_leased(shared_lab.settings.database_url, claimed["trial_id"])
    assert sent_at < queued_at < leased_at < sent_at + WAIT, "the claim timed out, not woken"


def test_a_waiting_worker_starts_a_new_iterations_trial_when_it_is_queued(shared_lab: Any) -> None:
    with shared_lab.client() as api:
        campaign_id = api.post("/api/campaigns", json=SPEC).json()["id"]
        idle = ("--exit-when-idle", "--idle-s", str(WAIT_S))  # also each claim's wait
        registered = len(api.get("/api/workers").json())
        workers = [shared_lab.start_worker(*idle) for _ in range(2)]
        # Both registered (and so claiming) before the first trial is queued.
        wait_for(lambda: len(api.get("/api/workers").json()) == registered + 2, 60, "workers")
        assert api.post(f"/api/campaigns/{campaign_id}/start").status_code == 200

        def finished() -> bool:
            return bool(api.get(f"/api/campaigns/{campaign_id}").json()["status"] == "finished")

        wait_for(finished, 180, f"the campaign to finish\n{shared_lab.logs()}")
    for worker in workers:
        assert worker.wait(timeout=3 * WAIT_S) == 0, shared_lab.logs()
    rows = attempts(shared_lab.settings.database_url, campaign_id)
    assert sorted({row.iteration for row in rows}) == [1, 2, 3]
    started_at = min(row.queued_at for row in rows)
    for iteration in (2, 3):
        earlier = [r for r in rows if r.iteration < iteration]
        closing = max(earlier, key=lambda r: r.ended_at)  # its result queued this iteration
        # The other worker found nothing to claim after its last result (or the start) and
        # waited WAIT_S on the server: it leases one of this iteration's trials as they are
        # queued, long before that wait ends (within its first half: a result's request
        # begins a little before its ended_at).
        waited_from = max(
            (r.ended_at for r in earlier if r.worker_id != closing.worker_id), default=started_at
        )
        now = [r for r in rows if r.iteration == iteration]
        assert closing.ended_at <= min(r.started_at for r in now), (iteration, rows)
        woken = [r.started_at for r in now if r.worker_id != closing.worker_id]
        assert woken and min(woken) < waited_from + WAIT / 2, (iteration, rows)


def attempts(url: str, campaign_id: int) -> list[Any]:
    """Each attempt of the campaign: its trial's iteration and queueing, its worker, its lease."""
    query = (
        select(
            Trial.iteration,
            Trial.created_at.label("queued_at"),
            TrialAttempt.worker_id,
            TrialAttempt.started_at,
            TrialAttempt.ended_at,
        )
        .join(TrialAttempt, TrialAttempt.trial_id == Trial.id)
        .where(Trial.campaign_id == campaign_id)
    )
    with session_scope(url) as session:
        return list(session.execute(query).all())


def queued_and_leased(url: str, trial_id: int) -> tuple[datetime, datetime]:
    with session_scope(url) as session:
        trial = session.get_one(Trial, trial_id)
        attempt = session.scalars(
            select(TrialAttempt).where(TrialAttempt.trial_id == trial_id)
        ).one()
        return trial.created_at, attempt.started_at
