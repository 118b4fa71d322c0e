"""The all-campaigns event stream skips nothing: several campaigns advanced at once by workers
in threads (real `stridelab serve`, made-up fitness), and a follower of /api/events from the
start receives every row of the events table exactly once, in id order."""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterator
from pathlib import Path

import httpx
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.models import Event
from backend.db.session import session_scope
from server.support import SHORT_TASK, bearer, lab_tokens, metrics, wait_for
from server.test_limits import serve

CAMPAIGNS = 4
WORKERS = 6
SPEC = {
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}, {"name": "K_R"}],
    "n_iter": 4,
    "task": SHORT_TASK,
}


def follow(url: str, token: str, ids: list[int], stop: threading.Event) -> None:
    """Append every event id of /api/events (from the first event) to ``ids``."""
    headers = {**bearer(token), "Accept": "text/event-stream"}
    with (
        httpx.Client(base_url=url, timeout=httpx.Timeout(30, read=5)) as client,
        client.stream("GET", "/api/events", params={"after": 0}, headers=headers) as stream,
    ):
        lines: Iterator[str] = stream.iter_lines()
        while not stop.is_set():
            try:
                line = next(lines)
            except (httpx.ReadTimeout, StopIteration):
                return
            if line.startswith("id: "):
                ids.append(int(line[4:]))


def work(url: str, token: str, name: str, stop: threading.Event, errors: list[str]) -> None:
    """Claim and report trials (fitness from the trial id) until ``stop``."""
    with httpx.Client(base_url=url, headers=bearer(token), timeout=60) as client:
        worker_id = client.post("/api/workers", json={"name": name}).json()["id"]
        while not stop.is_set():
            claim = {"worker_id": worker_id, "limit": 1, "wait_s": 0.5}
            for trial in client.post("/api/queue/claim", json=claim).json():
                fitness = 1.0 + (trial["trial_id"] * 7919 % 101) / 100
                body = {"lease_id": trial["lease_id"], "metrics": metrics(fitness)}
                answer = client.post(f"/api/queue/trials/{trial['trial_id']}/result", json=body)
                if answer.status_code != 200:
                    errors.append(answer.text)


def test_a_follower_of_all_campaigns_gets_every_event_exactly_once(
    settings: Settings, tmp_path: Path
) -> None:
    admin, worker = lab_tokens(settings.database_url, "admin-password")
    delivered: list[int] = []
    errors: list[str] = []
    stop = threading.Event()
    with serve(settings, tmp_path / "server.log", STRIDELAB_EVENTS_POLL_S="0.05") as (url, _):
        follower = threading.Thread(target=follow, args=(url, admin, delivered, stop))
        follower.start()
        workers = [
            threading.Thread(target=work, args=(url, worker, f"w{i}", stop, errors))
            for i in range(WORKERS)
        ]
        for thread in workers:
            thread.start()
        try:
            with httpx.Client(base_url=url, headers=bearer(admin), timeout=60) as api:
                ids = [
                    api.post(
                        "/api/campaigns", params={"start": "true"}, json={**SPEC, "name": f"c{i}"}
                    ).json()["id"]
                    for i in range(CAMPAIGNS)
                ]
                wait_for(
                    lambda: all(
                        api.get(f"/api/campaigns/{i}").json()["status"] == "finished" for i in ids
                    ),
                    "every campaign to finish",
                )
            with session_scope(settings.database_url) as session:
                table = list(session.scalars(select(Event.id).order_by(Event.id)))
            with contextlib.suppress(TimeoutError):  # a skipped event never comes: see below
                wait_for(lambda: len(delivered) >= len(table), "the follower to catch up")
        finally:
            stop.set()
            for thread in [*workers, follower]:
                thread.join(timeout=60)
    assert not errors, errors[:3]
    assert len(table) > 200  # many events, from every campaign at once
    missed = sorted(set(table) - set(delivered))
    assert delivered == table, f"{len(missed)} of {len(table)} never delivered: {missed[:20]}"
