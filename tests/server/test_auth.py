"""Users, passwords, tokens and roles over the API."""

from __future__ import annotations

from collections.abc import Callable

import pytest
from fastapi.testclient import TestClient
from sqlalchemy import select

from backend.core.config import Settings
from backend.db.enums import Role
from backend.db.models import ApiToken, User
from backend.db.session import session_scope
from server.support import SHORT_TASK, bearer

SPEC = {"name": "c", "algorithm": "pg", "n_iter": 1, "task": SHORT_TASK}


def test_login_gives_a_token_and_passwords_are_hashed(
    api: TestClient, settings: Settings, make_token: Callable[[Role], str]
) -> None:
    make_token(Role.viewer)
    with session_scope(settings.database_url) as session:
        user = session.scalars(select(User)).one()
        assert user.password_hash is not None and user.password_hash.startswith("$argon2")
        assert "password-1" not in user.password_hash
        username = user.username
        assert all(len(t.token_sha256) == 64 for t in session.scalars(select(ApiToken)))
    wrong = api.post("/api/auth/login", json={"username": username, "password": "nope"})
    assert wrong.status_code == 401
    login = api.post("/api/auth/login", json={"username": username, "password": "password-1"})
    assert login.status_code == 200
    me = api.get("/api/auth/me", headers=bearer(login.json()["access_token"]))
    assert me.json()["username"] == username and me.json()["role"] == "viewer"


@pytest.mark.parametrize(
    ("role", "create", "read", "control_users"),
    [
        (Role.admin, 201, 200, 200),
        (Role.scientist, 201, 200, 403),
        (Role.operator, 403, 200, 403),
        (Role.viewer, 403, 200, 403),
        (Role.worker, 403, 403, 403),
    ],
)
def test_every_write_needs_the_right_role(
    api: TestClient,
    make_token: Callable[[Role], str],
    role: Role,
    create: int,
    read: int,
    control_users: int,
) -> None:
    headers = bearer(make_token(role))
    assert api.post("/api/campaigns", json=SPEC, headers=headers).status_code == create
    assert api.get("/api/campaigns", headers=headers).status_code == read
    assert api.get("/api/users", headers=headers).status_code == control_users
    robot = api.post("/api/robots", json={"name": f"Nao-{role}"}, headers=headers)
    assert robot.status_code == (201 if role in (Role.admin, Role.scientist) else 403)


def test_no_token_bad_token_and_revoked_token_are_refused(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    assert api.get("/api/campaigns").status_code == 401
    assert api.get("/api/campaigns", headers=bearer("sl_not-a-token")).status_code == 401
    token = make_token(Role.scientist)
    made = api.post("/api/tokens", json={"name": "script"}, headers=bearer(token))
    assert made.status_code == 201
    script = made.json()["token"]
    assert api.get("/api/campaigns", headers=bearer(script)).status_code == 200
    revoked = api.delete(f"/api/tokens/{made.json()['info']['id']}", headers=bearer(token))
    assert revoked.status_code == 200
    assert api.get("/api/campaigns", headers=bearer(script)).status_code == 401


def test_an_admin_makes_worker_tokens_that_only_reach_the_queue(
    api: TestClient, make_token: Callable[[Role], str]
) -> None:
    admin = bearer(make_token(Role.admin))
    body = {"name": "w", "for_new_user": "worker-7", "role": "worker"}
    made = api.post("/api/tokens", json=body, headers=admin)
    assert made.status_code == 201
    worker = bearer(made.json()["token"])
    assert api.post("/api/workers", json={"name": "w7"}, headers=worker).status_code == 201
    assert api.post("/api/campaigns", json=SPEC, headers=worker).status_code == 403
    scientist = bearer(make_token(Role.scientist))
    assert api.post("/api/tokens", json=body, headers=scientist).status_code == 403
    assert api.post("/api/workers", json={"name": "x"}, headers=scientist).status_code == 403
