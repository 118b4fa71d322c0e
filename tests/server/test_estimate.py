"""Size and time: the trials a spec makes, and a running campaign's ETA from its own measured
trials and the workers connected (the rule: backend/services/estimate.py)."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import AttemptOutcome, Role, TrialStatus
from backend.db.models import Trial, TrialAttempt
from backend.db.session import session_scope
from backend.queue import leases as queue
from server.support import SHORT_TASK, bearer, walked

SPEC = {
    "name": "sized",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
    "Lambda": 2,
    "n_iter": 3,
    "rewalks": 2,
    "task": SHORT_TASK,
}


def test_the_size_of_a_spec(api: TestClient, make_token: Callable[[Role], str]) -> None:
    viewer = bearer(make_token(Role.viewer))
    size = api.post("/api/campaigns/estimate", json=SPEC, headers=viewer).json()
    # 3 iterations of Lambda k = 4 policies; X^0 .. X^3 re-walked twice each
    assert (size["policies"], size["rewalks"], size["trials"], size["exact"]) == (12, 8, 20, True)
    assert size["seconds_per_trial"] is None and size["estimated_s"] is None  # nothing walked yet
    pgpr = api.post("/api/campaigns/estimate", json={**SPEC, "algorithm": "pgpr"}, headers=viewer)
    assert pgpr.json()["policies"] == 12 and pgpr.json()["exact"] is False  # at most
    bad = api.post("/api/campaigns/estimate", json={**SPEC, "n_iter": 0}, headers=viewer)
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"][-1] == "n_iter"


def test_a_running_campaigns_eta_counts_what_is_left_at_its_own_pace(
    api: TestClient, settings: Settings, make_token: Callable[[Role], str]
) -> None:
    scientist = bearer(make_token(Role.scientist))
    campaign_id = api.post("/api/campaigns?start=true", json=SPEC, headers=scientist).json()["id"]
    eta = api.get(f"/api/campaigns/{campaign_id}/eta", headers=scientist).json()
    assert eta["remaining_trials"] == 20 and eta["eta_s"] is None  # nothing measured yet
    worker = bearer(make_token(Role.worker))
    worker_id = api.post("/api/workers", json={"name": "w"}, headers=worker).json()["id"]
    policy = queue.QueuePolicy(settings.lease_s, settings.max_attempts, settings.max_proposals)
    done = 0
    with session_scope(settings.database_url) as session:
        for claimed in queue.claim(session, policy, worker_id, 5):
            queue.submit_result(
                session, claimed.trial_id, claimed.lease_id, walked(1.0), None, None
            )
            done += 1
    with session_scope(settings.database_url) as session:
        walks = session.execute(
            select(TrialAttempt.started_at, TrialAttempt.ended_at).where(
                TrialAttempt.outcome == AttemptOutcome.succeeded
            )
        ).all()
        succeeded = session.scalars(select(Trial.id).where(Trial.status == TrialStatus.succeeded))
        assert len(list(succeeded)) == done == 5
    per_trial = sum((end - start).total_seconds() for start, end in walks if end) / len(walks)
    eta = api.get(f"/api/campaigns/{campaign_id}/eta", headers=scientist).json()
    assert eta["remaining_trials"] == 20 - done
    assert eta["seconds_per_trial"] == pytest.approx(per_trial)
    assert (eta["workers"], eta["parallel"]) == (1, 1)  # seen at its claim, within the lease
    assert eta["eta_s"] == pytest.approx(eta["remaining_trials"] * per_trial)
    listed = api.get("/api/campaigns/eta", headers=scientist).json()
    assert [e["campaign_id"] for e in listed] == [campaign_id]
    api.post(f"/api/campaigns/{campaign_id}/pause", headers=scientist)
    assert api.get(f"/api/campaigns/{campaign_id}/eta", headers=scientist).json()["eta_s"] is None
    size = api.post("/api/campaigns/estimate", json=SPEC, headers=scientist).json()
    assert size["seconds_per_trial"] is not None and size["estimated_s"] is not None


def test_a_fresh_seed_by_default_and_repeats_of_a_set_up_and_seed(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist = bearer(make_token(Role.scientist))
    seeds = {api.get("/api/campaigns/defaults", headers=scientist).json()["seed"] for _ in range(3)}
    assert len(seeds) == 3 and 1 not in seeds  # fresh each time (not the old fixed seed 1)
    first = api.post("/api/campaigns", json={**SPEC, "seed": 11}, headers=scientist).json()["id"]
    again = {**SPEC, "name": "another name", "seed": 11}
    assert api.post("/api/campaigns/estimate", json=again, headers=scientist).json()["repeats"] == [
        first
    ]
    other_seed = api.post("/api/campaigns/estimate", json={**again, "seed": 12}, headers=scientist)
    assert other_seed.json()["repeats"] == []
    other_setup = {**again, "n_iter": 4}
    assert (
        api.post("/api/campaigns/estimate", json=other_setup, headers=scientist).json()["repeats"]
        == []
    )
