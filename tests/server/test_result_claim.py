"""A result that also claims the worker's next trial: one request, refused as a whole."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from fastapi.testclient import TestClient

from backend.db.enums import Role
from server.support import bearer, metrics, small_spec


def _result(api: TestClient, headers: dict[str, str], trial: dict[str, Any], **extra: Any) -> Any:
    body = {"lease_id": trial["lease_id"], "metrics": metrics(), **extra}
    return api.post(f"/api/queue/trials/{trial['trial_id']}/result", json=body, headers=headers)


def test_a_result_claims_the_next_trial_once_and_a_refused_one_claims_nothing(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    admin, worker = bearer(make_token(Role.admin)), bearer(make_token(Role.worker))
    spec = small_spec().model_dump(mode="json")
    made = api.post("/api/campaigns", params={"start": "true"}, json=spec, headers=admin)
    worker_id = api.post("/api/workers", json={"name": "w"}, headers=worker).json()["id"]
    claim = {"worker_id": worker_id, "limit": 1}
    (first,) = api.post("/api/queue/claim", json=claim, headers=worker).json()

    answer = _result(api, worker, first, claim=claim)
    assert answer.status_code == 200, answer.text
    assert answer.json()["status"] == "succeeded"
    (second,) = answer.json()["claimed"]
    assert second["trial_id"] != first["trial_id"] and second["lease_id"] != first["lease_id"]

    repeated = _result(api, worker, first, claim=claim)  # taken once: 409, and nothing leased
    assert repeated.status_code == 409
    unknown_worker = _result(api, worker, second, claim={"worker_id": worker_id + 99, "limit": 1})
    assert unknown_worker.status_code == 404  # rolled back with its claim: not taken either
    trials = api.get(f"/api/campaigns/{made.json()['id']}/trials", headers=admin).json()
    leased = sorted(t["id"] for t in trials if t["status"] == "leased")
    assert leased == [second["trial_id"]]
    assert sum(t["status"] == "succeeded" for t in trials) == 1

    plain = _result(api, worker, second)  # without ``claim``: nothing claimed
    assert plain.status_code == 200 and plain.json()["claimed"] == []
