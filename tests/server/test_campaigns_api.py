"""The campaign and queue routes in process: control, reads, exports, recordings, conflicts."""

from __future__ import annotations

import base64
from collections.abc import Callable
from typing import Any

from fastapi.testclient import TestClient
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import Role, TrialStatus
from backend.db.models import Campaign, Trial
from backend.db.session import session_scope
from backend.schemas.spec import DEFAULT_REWALKS
from server.support import SHORT_TASK, bearer, metrics
from sim_worker.simulation.tasks import Task
from sim_worker.simulation.trial import run_trial

SPEC = {
    "name": "api",
    "algorithm": "pg",
    "parameters": [{"name": "X_tot"}, {"name": "Z_sw"}],
    "n_iter": 1,
    "task": SHORT_TASK,
    "rewalks": 0,
}


def test_control_actions_follow_the_campaign_states(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    headers = bearer(make_token(Role.scientist))
    campaign = api.post("/api/campaigns", json=SPEC, headers=headers).json()
    path = f"/api/campaigns/{campaign['id']}"
    assert campaign["status"] == "draft"
    assert api.get(f"{path}/trials", headers=headers).json() == []
    assert api.post(f"{path}/pause", headers=headers).status_code == 409
    assert api.post(f"{path}/start", headers=headers).json()["status"] == "running"
    assert len(api.get(f"{path}/trials", headers=headers).json()) == 4
    assert api.post(f"{path}/start", headers=headers).status_code == 409
    assert api.post(f"{path}/pause", headers=headers).json()["status"] == "paused"
    assert api.post(f"{path}/resume", headers=headers).json()["status"] == "running"
    assert api.post(f"{path}/cancel", headers=headers).json()["status"] == "cancelled"
    statuses = {t["status"] for t in api.get(f"{path}/trials", headers=headers).json()}
    assert statuses == {"cancelled"}
    assert api.post(f"{path}/resume", headers=headers).status_code == 409
    assert api.post(f"{path}/explode", headers=headers).status_code == 422


def test_results_recordings_and_exports_over_http(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist, worker = bearer(make_token(Role.scientist)), bearer(make_token(Role.worker))
    made = api.post("/api/campaigns", params={"start": "true"}, json=SPEC, headers=scientist)
    campaign_id = made.json()["id"]
    worker_id = api.post("/api/workers", json={"name": "w"}, headers=worker).json()["id"]
    claimed: list[dict[str, Any]] = api.post(
        "/api/queue/claim", json={"worker_id": worker_id, "limit": 8}, headers=worker
    ).json()
    assert len(claimed) == 4 and claimed[0]["task"]["duration_s"] == SHORT_TASK["duration_s"]
    walk = run_trial(claimed[0]["values"], Task.model_validate(claimed[0]["task"]), seed=1)
    data = walk.recording.to_bytes()
    first = claimed[0]
    result_path = f"/api/queue/trials/{first['trial_id']}/result"
    bad = {"lease_id": first["lease_id"], "metrics": metrics(), "recording_b64": "@@"}
    assert api.post(result_path, json=bad, headers=worker).status_code == 422
    not_a_walk = {**bad, "recording_b64": base64.b64encode(b"junk").decode()}
    rejected = api.post(result_path, json=not_a_walk, headers=worker)
    assert (
        rejected.status_code == 422 and rejected.json()["detail"][0]["loc"][-1] == "recording_b64"
    )
    body = {
        "lease_id": first["lease_id"],
        "metrics": walk.metrics.model_dump(mode="json"),
        "recording_b64": base64.b64encode(data).decode(),
    }
    assert api.post(result_path, json=body, headers=worker).status_code == 200
    assert api.post(result_path, json=body, headers=worker).status_code == 409
    for other, fitness in zip(claimed[1:], (0.5, 0.25, 0.125), strict=True):
        answer = api.post(
            f"/api/queue/trials/{other['trial_id']}/result",
            json={"lease_id": other["lease_id"], "metrics": metrics(fitness)},
            headers=worker,
        )
        assert answer.status_code == 200
    campaign = api.get(f"/api/campaigns/{campaign_id}", headers=scientist).json()
    assert campaign["status"] == "finished" and campaign["experiments"] == 4
    assert campaign["fitness_name"] == "paper" and isinstance(campaign["best_on_bound"], dict)
    recording = api.get(f"/api/trials/{first['trial_id']}/recording", headers=scientist)
    assert recording.content == data
    exported = api.get(f"/api/campaigns/{campaign_id}/export.json", headers=scientist).json()
    assert len(exported["trials"]) == 4 and exported["iterations"][0]["report"]["n_policies"] == 4
    assert exported["runs"][0]["best_walk_fitness"] == campaign["best_walk_fitness"]
    # No re-walks: no best re-walked set; the outcome is the final X^i.
    final = exported["iterations"][-1]
    kept = api.get(f"/api/campaigns/{campaign_id}/outcome", headers=scientist).json()
    assert campaign["best_fitness"] is None and exported["outcome"] == kept
    assert (kept["rule"], kept["iteration"], kept["finished"]) == ("final", 1, True)
    assert kept["parameters"] == final["report"]["x_after"] and kept["fitness"] is None
    assert kept["policies_mean_fitness"] == final["mean_fitness"]
    assert exported["runs"][0]["best"] == {k: kept[k] for k in exported["runs"][0]["best"]}
    file = api.get(f"/api/campaigns/{campaign_id}/outcome.json", headers=scientist)
    assert "attachment" in file.headers["content-disposition"] and file.json() == kept
    csv_lines = api.get(f"/api/campaigns/{campaign_id}/export.csv", headers=scientist).text
    header, *rows = csv_lines.splitlines()
    assert header.startswith("trial_id,run_key,iteration") and "metric_d_re_m" in header
    assert "on_bound" in header.split(",") and "metric_fitness_name" in header.split(",")
    assert len(rows) == 4 and "X_tot" in header.split(",")


def test_campaigns_and_walks_stored_by_older_versions_are_still_served(
    api: TestClient, settings: Settings, make_token: Callable[[Role], str]
) -> None:
    """A spec stored before ``rewalks``, ``task.noise``, ``task.command_radius_m`` and
    ``real.stability_step`` existed, and a walk before ``mean_path_error_m`` was measured: both
    are served typed, the missing fields at the values the lab reads them as."""
    headers = bearer(make_token(Role.scientist))
    made = api.post("/api/campaigns", params={"start": "true"}, json=SPEC, headers=headers).json()
    old_metrics = {k: v for k, v in metrics(0.7).items() if k != "mean_path_error_m"}
    with session_scope(settings.database_url) as session:
        campaign = session.get_one(Campaign, made["id"])
        old_spec = {k: v for k, v in campaign.spec.items() if k != "rewalks"}
        old_spec["task"] = dict(SHORT_TASK)
        old_spec["real"] = {k: v for k, v in campaign.spec["real"].items() if k != "stability_step"}
        campaign.spec = old_spec
        trial = session.scalars(select(Trial).where(Trial.campaign_id == campaign.id)).first()
        assert trial is not None
        trial.status, trial.metrics, trial.fitness = TrialStatus.succeeded, old_metrics, 0.7
    served = api.get(f"/api/campaigns/{made['id']}", headers=headers)
    assert served.status_code == 200, served.text
    spec = served.json()["spec"]
    assert spec["task"]["noise"] == "sim" and spec["task"]["command_radius_m"] is None
    assert spec["rewalks"] is None and served.json()["rewalks"] == DEFAULT_REWALKS
    assert spec["real"]["stability_step"] is None
    assert spec["parameters"][0]["lower"] == made["spec"]["parameters"][0]["lower"]
    trials = api.get(f"/api/campaigns/{made['id']}/trials", headers=headers).json()
    walked = next(t for t in trials if t["status"] == "succeeded")
    assert walked["metrics"] == {**old_metrics, "mean_path_error_m": None}
