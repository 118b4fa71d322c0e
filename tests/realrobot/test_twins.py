"""Robot twins over the REST API, on SQLite and PostgreSQL: registering one (the server draws the
profile), the robot's answer a flag, the profile for operators only, bad input named, and no
campaign, trial or queue answer that shows the profile."""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

import pytest
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.models import Robot
from backend.db.session import session_scope
from backend.services import campaigns
from realrobot.support import Person, next_trial, real_spec
from sim_worker.simulation.twin import TwinProfile, draw_twin

PROFILE_KEYS = ("servo_time_constant_s", "joint_offset_rad", "link_mass_scale", "sole_friction")


def register(api: TestClient, who: Person, body: dict[str, Any]) -> Any:
    return api.post("/api/robots", json=body, headers=who.headers)


def test_a_twin_is_registered_with_a_drawn_profile_that_only_operators_read(
    api: TestClient, settings: Settings, person: Callable[[Role], Person]
) -> None:
    scientist, operator, viewer = (person(r) for r in (Role.scientist, Role.operator, Role.viewer))
    answer = register(api, scientist, {"name": "Nao-34", "twin": {"seed": 34, "asymmetric": True}})
    assert answer.status_code == 201, answer.text
    robot = answer.json()
    assert robot["twin"] is True and robot["name"] == "Nao-34"
    assert not set(PROFILE_KEYS) & set(robot)
    real = register(api, scientist, {"name": "Nao-40"}).json()
    assert real["twin"] is False

    profile = api.get(f"/api/robots/{robot['id']}/twin", headers=operator.headers)
    assert profile.status_code == 200, profile.text
    assert TwinProfile.model_validate(profile.json()) == draw_twin(34, asymmetric=True)
    # the row holds exactly that profile (JSON round trip on this database)
    with session_scope(settings.database_url) as session:
        row = session.get_one(Robot, robot["id"])
        assert TwinProfile.model_validate(row.twin) == draw_twin(34, asymmetric=True)
    # a scientist may operate too; a viewer may not; a real robot has no profile
    assert api.get(f"/api/robots/{robot['id']}/twin", headers=scientist.headers).status_code == 200
    refused = api.get(f"/api/robots/{robot['id']}/twin", headers=viewer.headers)
    assert refused.status_code == 403 and "operator role" in refused.json()["detail"]
    missing = api.get(f"/api/robots/{real['id']}/twin", headers=operator.headers)
    assert missing.status_code == 404 and "real robot" in missing.json()["detail"]
    assert api.get("/api/robots/999/twin", headers=operator.headers).status_code == 404
    listed = api.get("/api/robots", headers=viewer.headers).json()
    assert [(r["name"], r["twin"]) for r in listed] == [("Nao-34", True), ("Nao-40", False)]
    assert api.get(f"/api/robots/{robot['id']}", headers=viewer.headers).json()["twin"] is True


@pytest.mark.parametrize(
    ("twin", "field"),
    [
        ({"seed": -1, "asymmetric": True}, "seed"),
        ({"seed": "many", "asymmetric": True}, "seed"),
        ({"seed": 3}, "asymmetric"),
        ({"asymmetric": False}, "seed"),
        ({"seed": 3, "asymmetric": True, "sole_friction": 0.1}, "sole_friction"),
        ("yes", None),
    ],
)
def test_a_bad_twin_is_refused_naming_the_field(
    api: TestClient, person: Callable[[Role], Person], twin: Any, field: str | None
) -> None:
    scientist = person(Role.scientist)
    answer = register(api, scientist, {"name": "Nao-bad", "twin": twin})
    assert answer.status_code == 422, answer.text
    locations = [tuple(error["loc"]) for error in answer.json()["detail"]]
    expected = ("body", "twin") if field is None else ("body", "twin", field)
    assert any(loc[: len(expected)] == expected for loc in locations), locations
    assert api.get("/api/robots", headers=scientist.headers).json() == []


def test_a_twin_name_is_unique_like_any_robots(
    api: TestClient, person: Callable[[Role], Person]
) -> None:
    scientist = person(Role.scientist)
    assert register(api, scientist, {"name": "Nao-34"}).status_code == 201
    again = register(api, scientist, {"name": "Nao-34", "twin": {"seed": 1, "asymmetric": False}})
    assert again.status_code == 409 and "Nao-34" in again.json()["detail"]


def test_no_campaign_trial_or_queue_answer_shows_a_twins_profile(
    api: TestClient, settings: Settings, person: Callable[[Role], Person]
) -> None:
    scientist, operator = person(Role.scientist), person(Role.operator)
    robot = register(
        api, scientist, {"name": "Nao-34", "twin": {"seed": 34, "asymmetric": True}}
    ).json()
    with session_scope(settings.database_url) as session:
        campaign = campaigns.create_from_spec(session, real_spec("Nao-34"), scientist.user_id)
        campaigns.start(session, campaign)
        campaign_id = campaign.id
    head = next_trial(api, operator, robot["id"])
    assert head is not None
    queue = api.get(f"/api/operator/robots/{robot['id']}/next", headers=operator.headers).json()
    assert queue["robot"]["twin"] is True  # the operator page marks its results simulated
    answers = [
        queue,
        api.get("/api/operator/robots", headers=operator.headers).json(),
        api.get(f"/api/campaigns/{campaign_id}", headers=scientist.headers).json(),
        api.get(f"/api/campaigns/{campaign_id}/trials", headers=scientist.headers).json(),
        api.get(f"/api/campaigns/{campaign_id}/export.json", headers=scientist.headers).json(),
        api.get(f"/api/campaigns/{campaign_id}/iterations", headers=scientist.headers).json(),
    ]
    for answer in answers:
        text = json.dumps(answer)
        assert not any(key in text for key in PROFILE_KEYS), text[:300]
