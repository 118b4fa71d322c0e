"""Helpers of the real-robot tests: a tiny real campaign spec, entries, API calls."""

from __future__ import annotations

import uuid
from dataclasses import dataclass
from typing import Any

from fastapi.testclient import TestClient
from httpx import Response

from backend.schemas.spec import CampaignSpec

LINE_TASK = {"kind": "line", "duration_s": 20.0}


@dataclass(frozen=True)
class Person:
    user_id: int
    username: str
    token: str

    @property
    def headers(self) -> dict[str, str]:
        return {"Authorization": f"Bearer {self.token}"}


def real_spec(robot_name: str, **overrides: Any) -> CampaignSpec:
    """PG on one learned parameter with Lambda 2: p = 2 trials per iteration, 2 iterations."""
    fields: dict[str, Any] = {
        "name": f"real on {robot_name}",
        "algorithm": "pg",
        "parameters": [{"name": "X_tot"}],
        "Lambda": 2,
        "n_iter": 2,
        "task": LINE_TASK,
        "seed": 3,
        "robot_kind": "real",
        "robot_name": robot_name,
    }
    return CampaignSpec.model_validate({**fields, **overrides})


def entry(distance_m: Any = 1.5, stability: Any = 7.0, **more: Any) -> dict[str, Any]:
    return {
        "idempotency_key": uuid.uuid4().hex,
        "distance_m": distance_m,
        "stability": stability,
        **more,
    }


def next_trial(api: TestClient, who: Person, robot_id: int) -> dict[str, Any] | None:
    answer = api.get(f"/api/operator/robots/{robot_id}/next", headers=who.headers)
    assert answer.status_code == 200, answer.text
    head: dict[str, Any] | None = answer.json()["next_trial"]
    return head


def post(
    api: TestClient, who: Person, robot_id: int, trial_id: int, action: str, body: Any
) -> Response:
    """POST an entry (``score``, ``invalidate`` or ``correct``); a str body is sent as is."""
    url = f"/api/operator/robots/{robot_id}/trials/{trial_id}/{action}"
    if isinstance(body, str):
        headers = {**who.headers, "Content-Type": "application/json"}
        answer: Response = api.post(url, content=body, headers=headers)
    else:
        answer = api.post(url, json=body, headers=who.headers)
    return answer
