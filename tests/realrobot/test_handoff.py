"""Sim-to-real hand-off, end to end: a tiny simulated PGPR campaign run with real MuJoCo walks
through the queue, then a real campaign made from it over the REST API."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import CampaignStatus, Role
from backend.db.models import Campaign, Iteration
from backend.db.session import session_scope
from backend.engine.spec import DEFAULT_RELEVANCE, DEFAULT_T_R
from backend.queue import leases as queue
from backend.schemas.spec import CampaignSpec
from backend.services import auth, campaigns
from realrobot.support import Person, next_trial
from sim_worker.simulation.gait import resolve_parameters
from sim_worker.worker.contract import run_claimed

LEARNED = ("X_tot", "Z_sw", "K_R", "Y_ss")
SIM_SPEC = {
    "name": "sim",
    "algorithm": "pgpr",
    "parameters": [{"name": n} for n in LEARNED],
    "Lambda": 1,
    "n_iter": 2,
    "PR_start": 1,
    "relevance": "fixed",  # in the simulated fitness's units
    "T_r": 0.05,
    "task": {"kind": "line", "duration_s": 1.5},
    "seed": 5,
}
POLICY = queue.QueuePolicy(lease_s=3600.0, max_attempts=3, max_proposals=2)


def run_simulated_campaign(url: str) -> int:
    """A finished simulated campaign: every trial claimed, walked in MuJoCo and submitted."""
    with session_scope(url) as session:
        user = auth.create_user(session, "sim-scientist", Role.scientist, None)
        campaign = campaigns.create_from_spec(
            session, CampaignSpec.model_validate(SIM_SPEC), user.id
        )
        campaigns.start(session, campaign)
        campaign_id = campaign.id
        worker_id = queue.register_worker(session, user.id, "w", "test").id
    while True:
        with session_scope(url) as session:
            claimed = queue.claim(session, POLICY, worker_id, 10)
        if not claimed:
            break
        for job in claimed:
            outcome = run_claimed(job)
            with session_scope(url) as session:
                queue.submit_result(
                    session, job.trial_id, job.lease_id, outcome.metrics, None, None
                )
    with session_scope(url) as session:
        assert session.get_one(Campaign, campaign_id).status == CampaignStatus.finished
    return campaign_id


def best_run(url: str, campaign_id: int) -> tuple[dict[str, float], list[str]]:
    """The campaign's best set (its best re-walked X^i) and the parameters its run's last
    iteration kept relevant."""
    with session_scope(url) as session:
        campaign = session.get_one(Campaign, campaign_id)
        assert campaign.best_x_values is not None and campaign.best_x_run is not None
        report = session.scalars(
            select(Iteration.report)
            .where(Iteration.campaign_id == campaign_id, Iteration.run_key == campaign.best_x_run)
            .order_by(Iteration.iteration.desc())
        ).first()
        assert report is not None
        return dict(campaign.best_x_values), list(report["relevant"])


@pytest.fixture
def handed(
    settings: Settings, person: Callable[[Role], Person], robot: Callable[[str], int]
) -> tuple[int, int, Person]:
    return run_simulated_campaign(settings.database_url), robot("Nao-34"), person(Role.scientist)


def hand_off(api: TestClient, who: Person, robot_id: int, body: dict[str, Any]) -> Any:
    return api.post(f"/api/robots/{robot_id}/handoff", json=body, headers=who.headers)


def test_a_real_campaign_learns_the_relevant_parameters_with_the_chosen_split(
    api: TestClient, settings: Settings, handed: tuple[int, int, Person]
) -> None:
    source_id, robot_id, scientist = handed
    best, relevant = best_run(settings.database_url, source_id)
    assert 0 < len(relevant) < len(LEARNED)  # the run froze some parameters
    fixed_one = next(n for n in LEARNED if n not in relevant)
    split = [relevant[0], fixed_one]
    body = {"source_campaign_id": source_id, "split": split, "start": True}
    answer = hand_off(api, scientist, robot_id, body)
    assert answer.status_code == 201, answer.text
    real = answer.json()
    assert (real["robot_kind"], real["robot_id"], real["status"]) == ("real", robot_id, "running")
    assert real["parent_id"] == source_id
    lineage = api.get(f"/api/campaigns/{source_id}/lineage", headers=scientist.headers).json()
    assert lineage["children"] == [{"id": real["id"], "name": real["name"], "kind": "handoff"}]
    params = {p["name"]: p for p in real["spec"]["parameters"]}
    sides = {f"{n}_{side}" for n in split for side in ("left", "right")}
    expected_learned = (set(relevant) - set(split)) | {
        f"{relevant[0]}_{s}" for s in ("left", "right")
    }
    assert {n for n, p in params.items() if p["learned"]} == expected_learned
    assert sides <= set(params) and not set(split) & set(params)
    for name, p in params.items():
        base = name.removesuffix("_left").removesuffix("_right")
        assert p["initial"] == pytest.approx(best[base]), name

    head = next_trial(api, scientist, robot_id)  # a scientist may operate too
    assert head is not None and head["n_policies"] == 2 * len(expected_learned)
    values = head["parameters"]
    assert sides <= set(values) and not set(split) & set(values)
    resolved = resolve_parameters(values)  # the simulator takes the mean of a pair
    for name in split:
        mean = (values[f"{name}_left"] + values[f"{name}_right"]) / 2
        assert resolved[name] == pytest.approx(mean)
    assert (
        values[f"{fixed_one}_left"]
        == values[f"{fixed_one}_right"]
        == pytest.approx(best[fixed_one])
    )


def test_a_chosen_subset_is_learned_instead(
    api: TestClient, settings: Settings, handed: tuple[int, int, Person]
) -> None:
    source_id, robot_id, scientist = handed
    _, relevant = best_run(settings.database_url, source_id)
    chosen = next(n for n in LEARNED if n not in relevant)
    answer = hand_off(
        api, scientist, robot_id, {"source_campaign_id": source_id, "learn": [chosen]}
    )
    assert answer.status_code == 201, answer.text
    learned = [p["name"] for p in answer.json()["spec"]["parameters"] if p["learned"]]
    assert learned == [chosen] and answer.json()["status"] == "draft"


def test_a_bad_hand_off_is_refused(
    api: TestClient, settings: Settings, handed: tuple[int, int, Person]
) -> None:
    source_id, robot_id, scientist = handed
    cases: list[tuple[dict[str, Any], int, str]] = [
        ({"split": ["Q_x"]}, 422, "not a parameter of the source campaign"),
        ({"learn": ["X_tot", "X_tot"]}, 422, "names a parameter twice"),
        ({"learn": []}, 422, "at least 1 item"),
        ({"run_key": 9}, 422, "has no run 9 with a best set"),
    ]
    for change, code, words in cases:
        answer = hand_off(api, scientist, robot_id, {"source_campaign_id": source_id, **change})
        assert answer.status_code == code and words in answer.text, (change, answer.text)
    real = hand_off(api, scientist, robot_id, {"source_campaign_id": source_id}).json()
    answer = hand_off(api, scientist, robot_id, {"source_campaign_id": real["id"]})
    assert answer.status_code == 409 and "not a simulated campaign" in answer.text
    with session_scope(settings.database_url) as session:
        assert len(session.scalars(select(Campaign.id)).all()) == 2


def test_the_preview_is_the_spec_the_hand_off_makes_and_stores_nothing(
    api: TestClient, settings: Settings, handed: tuple[int, int, Person]
) -> None:
    source_id, robot_id, scientist = handed
    body = {"source_campaign_id": source_id, "split": ["X_tot"], "algorithm": "pg"}
    url = f"/api/robots/{robot_id}/handoff/preview"
    preview = api.post(url, json=body, headers=scientist.headers)
    assert preview.status_code == 200, preview.text
    spec = preview.json()
    # Named from what it runs (PG on the robot) though its source ran PGPR, then the source.
    assert spec["name"] == f"PG on Nao-34, from campaign #{source_id} (sim)"
    assert {"X_tot_left", "X_tot_right"} <= {p["name"] for p in spec["parameters"]}
    # the lab's relevance rule, not the source's fixed T_r (in the simulated fitness's units)
    assert (spec["relevance"], spec["T_r"]) == (DEFAULT_RELEVANCE, DEFAULT_T_R) != ("fixed", 0.05)
    chosen = {**body, "relevance": "fixed", "T_r": 2.0, "null_quantile": 0.25}
    fixed = api.post(url, json=chosen, headers=scientist.headers).json()
    assert (fixed["relevance"], fixed["T_r"], fixed["null_quantile"]) == ("fixed", 2.0, 0.25)
    with session_scope(settings.database_url) as session:
        assert len(session.scalars(select(Campaign.id)).all()) == 1
    made = hand_off(api, scientist, robot_id, body).json()
    assert made["name"] == spec["name"] and made["spec"]["parameters"] == spec["parameters"]

    retire = api.patch(f"/api/robots/{robot_id}", json={"retired": True}, headers=scientist.headers)
    assert retire.status_code == 200 and retire.json()["retired_at"] is not None
    refused = hand_off(api, scientist, robot_id, body)
    assert refused.status_code == 409 and "retired" in refused.text
