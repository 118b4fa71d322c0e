"""No idle worker while work exists: a claim that finds the queue empty waits on the server and
is woken when trials are queued (in-process on SQLite, LISTEN/NOTIFY on PostgreSQL). One lab
serves the module's tests (``shared_lab``).

Each waiting claim waits far longer than any wake-up plausibly takes (WAIT_S), and is seen
waiting (its first, empty claim marked its worker seen) before the trials are queued: a claim
that leases a trial before its own wait is over was woken by the queueing, not by its timeout.
How fast the wake-up is (tens of ms) is a figure, not a test: bench/wake_latency.py and
docs/benchmarks.md."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from datetime import UTC, datetime, timedelta
from typing import Any

import httpx
from sqlalchemy import select

from backend.db.models import Trial, TrialAttempt
from backend.db.session import session_scope
from server.support import SHORT_TASK, bearer, metrics, wait_for

SPEC = {
    "name": "long poll",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],  # p = 4 trials an iteration
    "n_iter": 2,
    "task": SHORT_TASK,
    "rewalks": 0,
}
WAIT_S = 20.0  # a claim's wait on the server (its timeout): hundreds of times a wake-up
WAIT = timedelta(seconds=WAIT_S)


def test_a_waiting_claim_is_woken_when_a_campaign_starts(shared_lab: Any) -> None:
    with (
        shared_lab.client() as api,
        worker_client(shared_lab) as worker,
        campaign(api) as campaign_id,  # a draft: no trials
    ):
        waiter = worker.post("/api/workers", json={"name": "waiter"}).json()["id"]
        assert worker.post("/api/queue/claim", json={"worker_id": waiter}).json() == []
        sent_at, answers = waiting_claim(api, worker, waiter)
        assert api.post(f"/api/campaigns/{campaign_id}/start").status_code == 200
        (woken,) = answers()
    assert woken["campaign_id"] == campaign_id and woken["task"]["kind"] == "circle"
    queued_at, leased_at = queued_and_leased(shared_lab.settings.database_url, woken["trial_id"])
    assert sent_at < queued_at < leased_at < sent_at + WAIT, "the claim timed out, not woken"


def test_the_result_that_queues_an_iteration_wakes_a_waiting_claim(shared_lab: Any) -> None:
    """Two workers at an iteration's end: the one whose result queues the next iteration claims
    one of its trials with that result, the other, waiting on the server, is woken for another."""
    with (
        shared_lab.client() as api,
        worker_client(shared_lab) as worker,
        campaign(api, start=True) as campaign_id,
    ):
        closer, waiter = (
            worker.post("/api/workers", json={"name": name}).json()["id"]
            for name in ("closer", "waiter")
        )
        first = worker.post("/api/queue/claim", json={"worker_id": closer, "limit": 4}).json()
        assert [t["campaign_id"] for t in first] == [campaign_id] * 4, first  # nothing queued
        for trial in first[:-1]:
            assert result(worker, trial).status_code == 200
        sent_at, answers = waiting_claim(api, worker, waiter)
        closing = result(worker, first[-1], claim={"worker_id": closer})
        assert closing.status_code == 200, closing.text
        (own,) = closing.json()["claimed"]
        (woken,) = answers()
    assert own["trial_id"] != woken["trial_id"]
    url = shared_lab.settings.database_url
    for claimed in (own, woken):
        with session_scope(url) as session:
            trial = session.get_one(Trial, claimed["trial_id"])
            assert (trial.campaign_id, trial.iteration) == (campaign_id, 2)
    queued_at, leased_at = queued_and_leased(url, woken["trial_id"])
    assert sent_at < queued_at < leased_at < sent_at + WAIT, "the claim timed out, not woken"


@contextmanager
def campaign(api: httpx.Client, start: bool = False) -> Iterator[int]:
    """A new campaign of SPEC, cancelled at the end: the module's next test finds no trial of
    it queued."""
    made = api.post("/api/campaigns", params={"start": start}, json=SPEC)
    assert made.status_code == 201, made.text
    campaign_id: int = made.json()["id"]
    try:
        yield campaign_id
    finally:
        api.post(f"/api/campaigns/{campaign_id}/cancel")


def worker_client(lab: Any) -> httpx.Client:
    client: httpx.Client = lab.client()
    client.headers.update(bearer(lab.worker_token))
    return client


def waiting_claim(
    api: httpx.Client, worker: httpx.Client, worker_id: int
) -> tuple[datetime, Callable[[], list[dict[str, Any]]]]:
    """A claim of ``worker_id`` waiting WAIT_S on the server (in a thread), once the server has
    run its first, empty claim; when it was sent, and its answer (waited for)."""

    def seen() -> datetime:
        (row,) = [w for w in api.get("/api/workers").json() if w["id"] == worker_id]
        return datetime.fromisoformat(row["last_seen_at"])

    before = seen()
    answers: list[list[dict[str, Any]]] = []
    claim = {"worker_id": worker_id, "wait_s": WAIT_S}
    thread = threading.Thread(
        target=lambda: answers.append(worker.post("/api/queue/claim", json=claim).json())
    )
    sent_at = datetime.now(UTC)
    thread.start()
    wait_for(lambda: seen() > before, "the waiting claim's first, empty claim", WAIT_S)

    def answer() -> list[dict[str, Any]]:
        thread.join(timeout=2 * WAIT_S)
        assert len(answers) == 1, answers
        return answers[0]

    return sent_at, answer


def result(worker: httpx.Client, trial: dict[str, Any], **extra: Any) -> httpx.Response:
    body = {"lease_id": trial["lease_id"], "metrics": metrics(), **extra}
    return worker.post(f"/api/queue/trials/{trial['trial_id']}/result", json=body)


def queued_and_leased(url: str, trial_id: int) -> tuple[datetime, datetime]:
    with session_scope(url) as session:
        trial = session.get_one(Trial, trial_id)
        attempt = session.scalars(
            select(TrialAttempt).where(TrialAttempt.trial_id == trial_id)
        ).one()
        return trial.created_at, attempt.started_at
