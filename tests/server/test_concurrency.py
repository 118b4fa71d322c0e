"""Many more concurrent requests than the server has threads and pooled connections: every one
is answered 200 (the deadlock of a sync session dependency, threads waiting for connections held
by requests that wait for a thread to commit, ends in the pool's timeout: an error answer)."""

from __future__ import annotations

import asyncio
from typing import Any

import httpx

from server.support import bearer

CONCURRENT_REQUESTS = 120  # > 40 worker threads > 30 pooled connections


async def claim_all(url: str, token: str, worker_ids: list[int]) -> list[int]:
    limits = httpx.Limits(max_connections=CONCURRENT_REQUESTS)
    async with httpx.AsyncClient(
        base_url=url, headers=bearer(token), limits=limits, timeout=60
    ) as api:
        claims = [
            api.post("/api/queue/claim", json={"worker_id": worker_id, "limit": 1})
            for worker_id in worker_ids
        ]
        answers = await asyncio.gather(*claims)
    return [answer.status_code for answer in answers]


def test_more_concurrent_requests_than_threads_and_connections_are_all_answered(
    live_lab: Any,
) -> None:
    with httpx.Client(base_url=live_lab.url, headers=bearer(live_lab.worker_token)) as api:
        worker_ids = [
            api.post("/api/workers", json={"name": f"w{i}"}).json()["id"]
            for i in range(CONCURRENT_REQUESTS)
        ]
    statuses = asyncio.run(claim_all(live_lab.url, live_lab.worker_token, worker_ids))
    assert statuses == [200] * CONCURRENT_REQUESTS, (statuses, live_lab.logs())
