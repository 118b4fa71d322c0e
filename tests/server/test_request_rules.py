"""The small rules of the request schemas: control characters refused in every name and free
text, the shortest campaign walk, a wrong method answered 405 with Allow (with the dashboard
mounted or not), and the API's liveness and readiness."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest
from fastapi.testclient import TestClient

from backend.core.config import Settings
from backend.db.enums import Role
from backend.main import create_app
from backend.schemas.spec import MIN_WALK_S
from server.support import SHORT_TASK, bearer


def located(answer: object, loc: list[object]) -> bool:
    assert hasattr(answer, "status_code") and hasattr(answer, "json")
    return answer.status_code == 422 and any(e["loc"] == loc for e in answer.json()["detail"])


@pytest.mark.parametrize("bad", ["\x00", "\x1b[2J", "\x7f", "\x08"])
def test_control_characters_are_refused_in_names_descriptions_and_notes(
    api: TestClient, make_token: Callable[[Role], str], bad: str
) -> None:
    scientist = bearer(make_token(Role.scientist))
    study = api.post("/api/studies", json={"name": f"s{bad}"}, headers=scientist)
    assert located(study, ["body", "name"]), study.text
    study = api.post("/api/studies", json={"name": "s", "description": bad}, headers=scientist)
    assert located(study, ["body", "description"]), study.text
    robot = api.post("/api/robots", json={"name": "nao-1"}, headers=scientist)
    assert robot.status_code == 201, robot.text
    notes = api.patch(f"/api/robots/{robot.json()['id']}", json={"notes": bad}, headers=scientist)
    assert located(notes, ["body", "notes"]), notes.text
    # Free text keeps its tabs and line breaks.
    fine = {"name": "s", "description": "one\n\ttwo\r\n"}
    assert api.post("/api/studies", json=fine, headers=scientist).status_code == 201


def test_a_campaign_walk_shorter_than_the_gaits_ramp_is_a_422(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    scientist = bearer(make_token(Role.scientist))
    spec = {"name": "short", "algorithm": "pg", "n_iter": 1}
    for duration_s in (0.001, MIN_WALK_S - 0.01):
        task = {**SHORT_TASK, "duration_s": duration_s}
        short = api.post("/api/campaigns", json={**spec, "task": task}, headers=scientist)
        assert located(short, ["body", "task", "duration_s"]), short.text
        assert f"{MIN_WALK_S:g}" in short.text
    task = {**SHORT_TASK, "duration_s": MIN_WALK_S}
    assert api.post("/api/campaigns", json={**spec, "task": task}, headers=scientist).is_success


@pytest.mark.parametrize("dashboard", [False, True])
def test_a_wrong_method_is_a_405_with_allow(
    settings: Settings, tmp_path: Path, dashboard: bool
) -> None:
    static = tmp_path / "static"
    static.mkdir()
    (static / "index.html").write_text("<!doctype html><title>dashboard</title>")
    app_settings = settings.model_copy(update={"static_dir": static}) if dashboard else settings
    with TestClient(create_app(app_settings)) as client:
        for method, path, allow in (
            ("DELETE", "/api/health", {"GET"}),
            ("PUT", "/api/campaigns", {"GET", "POST"}),
            ("PATCH", "/api/queue/claim", {"POST"}),
        ):
            answer = client.request(method, path)
            assert answer.status_code == 405, (method, path, answer.text)
            assert set(answer.headers["Allow"].replace(" ", "").split(",")) >= allow
        assert client.get("/api/none").status_code == 404
        if dashboard:
            assert "dashboard" in client.get("/campaigns/1").text  # client-side routes still


def test_liveness_and_readiness(api: TestClient) -> None:
    assert api.get("/api/health").json() == {"status": "ok"}
    assert api.get("/api/health/ready").json() == {"status": "ready"}
    assert api.get("/api/health/ready").json() == {"status": "ready"}  # the row is updated
